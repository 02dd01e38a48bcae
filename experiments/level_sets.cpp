#include "experiments/level_sets.hpp"

#include "experiments/file_name.hpp"
#include "experiments/spec_fields.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "metrics/registry.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace hexshape::experiments {
namespace {

constexpr int kMaxGrid = 2001;

struct NamedConfiguration {
  const char* name;
  const char* note;
  double xy[9][2];  // id i + 3 j; the centre entry is the start of the search for the minimum
};

// fig2: mildly irregular, every boundary node off the grid by up to ~0.3, outline convex.
// fig3: strongly irregular, the bottom edge node pushed in (re-entrant outline), a short right
// side and a stretched top-right corner.
constexpr NamedConfiguration kConfigurations[] = {
    {"regular", "the regular 3x3 patch of unit squares: minimum F = 0 at the centre",
     {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {0, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}}},
    {"fig2",
     "approximate: a plausible irregular boundary configuration in the spirit of the paper's Fig. 2, "
     "not digitized from it (the figure is not legible in our copy)",
     {{-1.0, -1.0}, {0.2, -1.1}, {1.3, -0.8}, {-1.1, 0.1}, {0.0, 0.0}, {1.0, 0.3}, {-0.8, 1.0}, {0.4, 1.2}, {1.4, 1.3}}},
    {"fig3",
     "approximate: a second, strongly irregular boundary configuration (re-entrant bottom edge) in the "
     "spirit of the paper's Fig. 3, not digitized from it (the figure is not legible in our copy)",
     {{-1.0, -1.0}, {0.0, -0.4}, {1.0, -1.0}, {-1.4, 0.2}, {0.0, 0.2}, {0.7, 0.0}, {-0.9, 1.1}, {0.5, 1.0}, {1.2, 1.4}}},
};

const NamedConfiguration* find_configuration(const std::string& name) {
  for (const auto& c : kConfigurations)
    if (name == c.name) return &c;
  return nullptr;
}

NodePatch patch_from_nodes(const double (*xy)[2]) {
  NodePatch patch = regular_patch(PatchKind::Quad1);
  for (int v = 0; v < 9; ++v) patch.points.col(v) << xy[v][0], xy[v][1], 0.0;
  return patch;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

}  // namespace

std::vector<std::string> level_set_configuration_names() {
  std::vector<std::string> names;
  for (const auto& c : kConfigurations) names.push_back(c.name);
  return names;
}

NodePatch level_set_configuration(const std::string& name) {
  const NamedConfiguration* c = find_configuration(name);
  if (!c) throw InputError("unknown level-set configuration '" + name + "' (known: regular, fig2, fig3)");
  return patch_from_nodes(c->xy);
}

LevelSetSpec parse_level_set_spec(const nlohmann::json& json) {
  SpecObject spec(json, "");
  LevelSetSpec s;
  if (spec.string("type", "level-set") != "level-set") spec_error("type", "expected \"level-set\"");
  s.configuration = "fig2";
  if (const nlohmann::json* c = spec.find("configuration")) {
    const std::string path = spec.path_of("configuration");
    if (c->is_string()) {
      s.configuration = c->get<std::string>();
      if (!find_configuration(s.configuration))
        spec_error(path, "unknown configuration '" + s.configuration + "' (known: regular, fig2, fig3)");
    } else if (c->is_object()) {
      SpecObject custom(*c, path);
      const nlohmann::json& nodes = custom.require("nodes");
      const std::string nodes_path = custom.path_of("nodes");
      if (!nodes.is_array() || nodes.size() != 9) spec_error(nodes_path, "expected 9 nodes [[x, y], ...] (id i + 3 j)");
      double xy[9][2];
      for (std::size_t v = 0; v < 9; ++v) {
        const std::vector<double> p = spec_numbers(nodes[v], index_path(nodes_path, v), 2, "[x, y]");
        xy[v][0] = p[0];
        xy[v][1] = p[1];
      }
      custom.finish();
      s.configuration = "custom";
      s.patch = patch_from_nodes(xy);
    } else {
      spec_error(path, "expected \"regular\", \"fig2\", \"fig3\" or {\"nodes\": [[x, y] x 9]}");
    }
  }
  if (s.configuration != "custom") s.patch = level_set_configuration(s.configuration);
  s.metric = spec.string("metric", "condition");
  if (!metrics::has_metric(s.metric)) {
    std::string known;
    for (const auto& n : metrics::metric_names()) known += (known.empty() ? "" : ", ") + n;
    spec_error("metric", "unknown metric '" + s.metric + "' (known: " + known + ")");
  }
  s.grid = spec.positive_int("grid", 201);
  if (s.grid < 2 || s.grid > kMaxGrid) spec_error("grid", "expected an integer from 2 to " + std::to_string(kMaxGrid));
  if (const nlohmann::json* r = spec.find("range")) {
    const std::vector<double> v = spec_numbers(*r, "range", 4, "[xmin, xmax, ymin, ymax]");
    if (!(v[0] < v[1] && v[2] < v[3])) spec_error("range", "expected xmin < xmax and ymin < ymax");
    s.range = {v[0], v[1], v[2], v[3]};
  } else {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int v : s.patch.fixed_nodes()) {
      lo = lo.cwiseMin(s.patch.points.col(v).head<2>());
      hi = hi.cwiseMax(s.patch.points.col(v).head<2>());
    }
    const Eigen::Vector2d pad = 0.05 * (hi - lo);
    s.range = {lo.x() - pad.x(), hi.x() + pad.x(), lo.y() - pad.y(), hi.y() + pad.y()};
  }
  s.name = spec.string("name", "levelset-" + s.configuration + "-" + s.metric);
  spec.string("description", "");  // free text for people; `hexshape run` shows it
  check_plain_name(s.name, "name");
  spec.finish();
  return s;
}

nlohmann::json run_level_set(const LevelSetSpec& s) {
  const auto metric = metrics::make_metric(s.metric);
  const PatchObjective objective(s.patch, *metric);
  const int n = s.grid;
  std::vector<double> xs(n), ys(n);
  for (int i = 0; i < n; ++i) {
    xs[i] = s.range[0] + (s.range[1] - s.range[0]) * i / (n - 1);
    ys[i] = s.range[2] + (s.range[3] - s.range[2]) * i / (n - 1);
  }
  std::vector<double> F(static_cast<std::size_t>(n) * n);
#pragma omp parallel for schedule(static)
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd x(2);
      x << xs[i], ys[j];
      const double f = objective.value(x);
      F[static_cast<std::size_t>(j) * n + i] = f < std::numeric_limits<double>::infinity() ? f : std::nan("");
    }

  int feasible = 0, best = -1;
  for (std::size_t k = 0; k < F.size(); ++k) {
    if (std::isnan(F[k])) continue;
    ++feasible;
    if (best < 0 || F[k] < F[best]) best = static_cast<int>(k);
  }
  // The minimum: start from the given centre when it is feasible, else from the best grid point.
  nlohmann::json minimum = nullptr;
  Eigen::Vector3d centre = s.patch.points.col(4);
  Eigen::VectorXd start(2);
  start << centre.x(), centre.y();
  if (!(objective.value(start) < std::numeric_limits<double>::infinity()) && best >= 0)
    start << xs[best % n], ys[best / n];
  if (objective.value(start) < std::numeric_limits<double>::infinity()) {
    const Minimum m = minimize(objective, start);
    minimum = {{"x", m.x[0]}, {"y", m.x[1]}, {"F", m.value}, {"gradient_norm", m.gradient_norm}};
    centre.x() = m.x[0];
    centre.y() = m.x[1];
  }

  nlohmann::json rows = nlohmann::json::array();
  for (int j = 0; j < n; ++j) {
    nlohmann::json row = nlohmann::json::array();
    for (int i = 0; i < n; ++i) row.push_back(number_or_null(F[static_cast<std::size_t>(j) * n + i]));
    rows.push_back(std::move(row));
  }
  nlohmann::json nodes = nlohmann::json::array(), boundary = nlohmann::json::array(), cells = nlohmann::json::array();
  for (int v = 0; v < 9; ++v) {
    const Eigen::Vector3d p = v == 4 ? centre : Eigen::Vector3d(s.patch.points.col(v));
    nodes.push_back({p.x(), p.y()});
    if (v != 4) boundary.push_back({p.x(), p.y()});
  }
  for (const auto& q : s.patch.quads) cells.push_back(q);
  const NamedConfiguration* named = find_configuration(s.configuration);
  return {{"type", "level-set"},
          {"name", s.name},
          {"configuration", s.configuration},
          {"note", named ? named->note : "user-supplied boundary configuration"},
          {"metric", s.metric},
          {"formula", std::string(metric->formula())},
          {"objective", "F = 1/(4N) sum_n sum_k mu(T_nk) - 1, N = 4 quads, one free node"},
          {"infeasible", "null: some corner determinant <= 0 (the paper drew F = 0 there)"},
          {"grid", n},
          {"range", s.range},
          {"x", xs},
          {"y", ys},
          {"F", std::move(rows)},
          {"nodes", std::move(nodes)},
          {"cells", std::move(cells)},
          {"free_node", 4},
          {"boundary_nodes", std::move(boundary)},
          {"minimum", std::move(minimum)},
          {"feasible_fraction", static_cast<double>(feasible) / static_cast<double>(F.size())}};
}

nlohmann::json run_level_set(const nlohmann::json& spec) { return run_level_set(parse_level_set_spec(spec)); }

std::vector<std::filesystem::path> write_level_set(const nlohmann::json& result, const std::filesystem::path& dir) {
  const std::string name = result.at("name").get<std::string>();
  const auto json_path = file_in(dir, name + ".json", "name"), csv_path = file_in(dir, name + ".csv", "name");
  mesh::write_file_atomically(json_path, result.dump() + "\n");
  std::ostringstream csv;
  csv << "x,y,F,feasible\n";
  const auto& xs = result.at("x");
  const auto& ys = result.at("y");
  const auto& F = result.at("F");
  for (std::size_t j = 0; j < ys.size(); ++j)
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const auto& f = F[j][i];
      csv << csv_number(xs[i].get<double>()) << ',' << csv_number(ys[j].get<double>()) << ','
          << (f.is_null() ? std::string("nan") : csv_number(f.get<double>())) << ',' << (f.is_null() ? 0 : 1) << '\n';
    }
  mesh::write_file_atomically(csv_path, csv.str());
  return {json_path, csv_path};
}

}  // namespace hexshape::experiments
