#include "experiments/convexity.hpp"

#include "experiments/file_name.hpp"
#include "experiments/spec_fields.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "metrics/registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <sstream>

namespace hexshape::experiments {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  mesh::SplitMix64 r(a ^ (b * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull));
  r.next();
  return r.next();
}

int uniform_index(mesh::SplitMix64& rng, int n) { return static_cast<int>(rng.uniform() * n) % n; }

Eigen::VectorXd random_direction(mesh::SplitMix64& rng, int n) {
  Eigen::VectorXd u(n);
  double length = 0.0;
  do {
    length = 0.0;
    for (int i = 0; i < n; ++i) {
      // Box-Muller: independent normals give a direction uniform on the sphere.
      const double r = std::sqrt(-2.0 * std::log(1.0 - rng.uniform()));
      u[i] = r * std::cos(2.0 * M_PI * rng.uniform());
      length += u[i] * u[i];
    }
  } while (length < 1e-24);
  return u / std::sqrt(length);
}

struct Tester {
  const ScalarField& f;
  const ConvexityOptions& options;
  double minimum;  // the smallest F seen (for relative violations)

  bool violates(double value, double level) const {
    return value - level > options.absolute_tolerance + options.relative_tolerance * std::abs(level);
  }
  double relative(double value, double level) const {
    if (!(value < kInf)) return kInf;
    return (value - level) / std::max(level - minimum, 1e-300);
  }

  // The largest F on the open segment a -> b, against `level`.
  Violation segment(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double level) const {
    const Eigen::VectorXd d = b - a;
    auto at = [&](double t) { return f(a + t * d); };
    const int m = options.segment_samples;
    double best_t = 0.5, best = -kInf;
    for (int i = 1; i <= m; ++i) {
      const double t = static_cast<double>(i) / (m + 1);
      const double v = at(t);
      if (v > best) best = v, best_t = t;
      if (!(v < kInf)) break;
    }
    if (best < kInf) {
      // Golden-section search for the largest value in the bracket around the best sample.
      const double h = 1.0 / (m + 1), g = (std::sqrt(5.0) - 1.0) / 2.0;
      double lo = std::max(0.0, best_t - h), hi = std::min(1.0, best_t + h);
      double t1 = hi - g * (hi - lo), t2 = lo + g * (hi - lo), v1 = at(t1), v2 = at(t2);
      for (int it = 0; it < 40 && v1 < kInf && v2 < kInf; ++it) {
        if (v1 > v2) {
          hi = t2, t2 = t1, v2 = v1, t1 = hi - g * (hi - lo), v1 = at(t1);
        } else {
          lo = t1, t1 = t2, v1 = v2, t2 = lo + g * (hi - lo), v2 = at(t2);
        }
      }
      for (auto [t, v] : {std::pair{t1, v1}, std::pair{t2, v2}})
        if (v > best) best = v, best_t = t;
    }
    Violation out;
    out.a = a, out.b = b, out.t = best_t, out.level = level, out.value = best;
    out.violation = best < kInf ? best - level : kInf;
    out.relative = relative(best, level);
    return out;
  }
};

void keep_worst(std::optional<Violation>& worst, const Violation& v) {
  if (v.value < kInf && (!worst || v.relative > worst->relative)) worst = v;
}

// Books one tested segment into the report; returns whether it is a violation.
bool record(ConvexityReport& report, const Tester& tester, std::optional<Violation>& worst, const Violation& v) {
  keep_worst(worst, v);
  if (!tester.violates(v.value, v.level)) return false;
  if (!(v.value < kInf)) ++report.left_domain;
  if (!report.lowest || v.level < report.lowest->level) report.lowest = v;
  return true;
}

}  // namespace

ConvexityReport check_sublevel_convexity(const ScalarField& f, const Eigen::VectorXd& minimizer, double scale,
                                         const ConvexityOptions& options, mesh::SplitMix64& rng) {
  const int n = static_cast<int>(minimizer.size());
  ConvexityReport report;
  const double f_star = f(minimizer);
  if (!(f_star < kInf)) throw std::invalid_argument("check_sublevel_convexity: the minimizer is outside the domain");

  // The pool: an equal share of points from each sampling box.
  struct Point {
    double value;
    Eigen::VectorXd x;
  };
  std::vector<Point> pool{{f_star, minimizer}};
  const int quota = std::max(1, options.pool / options.scales);
  std::vector<int> accepted(options.scales, 0);
  for (int c = 0, s = 0; c < options.candidate_budget && static_cast<int>(pool.size()) < options.pool; ++c) {
    for (int tries = 0; tries < options.scales && accepted[s] >= quota; ++tries) s = (s + 1) % options.scales;
    Eigen::VectorXd x(n);
    const double h = scale * std::ldexp(1.0, -s);
    for (int i = 0; i < n; ++i) x[i] = minimizer[i] + h * rng.uniform(-1.0, 1.0);
    const double v = f(x);
    if (v < kInf) {
      pool.push_back({v, std::move(x)});
      ++accepted[s];
    }
    s = (s + 1) % options.scales;
  }
  std::sort(pool.begin(), pool.end(), [](const Point& p, const Point& q) { return p.value < q.value; });
  report.points = static_cast<int>(pool.size());
  const Tester tester{f, options, std::min(f_star, pool.front().value)};
  report.minimum = tester.minimum;
  const int P = report.points;

  // Sublevel pairs, level by level.
  int previous = -1;
  for (int l = 0; l < options.levels && P >= 2; ++l) {
    const int top = std::max(1, static_cast<int>(std::ceil((l + 1.0) / options.levels * P)) - 1);
    const int band_lo = std::max(previous + 1, 1), band_n = top - band_lo + 1;
    previous = top;
    if (band_n <= 0) continue;
    for (int p = 0; p < options.pairs_per_level; ++p) {
      const int ia = band_lo + uniform_index(rng, band_n);
      int ib = uniform_index(rng, top);  // in [0, top), so ib != ia when ia == top
      if (ib >= ia) ++ib;
      Violation v = tester.segment(pool[ia].x, pool[ib].x, std::max(pool[ia].value, pool[ib].value));
      v.test = "sublevel-pair";
      ++report.pairs;
      report.pair_violations += record(report, tester, report.worst_pair, v);
    }
  }

  // Random lines through pool points.
  for (int l = 0; l < options.lines && P >= 1; ++l) {
    const Eigen::VectorXd p = pool[uniform_index(rng, P)].x;
    const Eigen::VectorXd u = random_direction(rng, n);
    // The feasible interval around p: grow the step until F is infinite, then bisect.
    auto exit_at = [&](double sign) {
      double inside = 0.0, step = 1e-3 * scale, outside = kInf;
      while (inside < 4.0 * scale) {
        const double t = inside + step;
        if (f(p + sign * t * u) < kInf) inside = t, step *= 2.0;
        else {
          outside = t;
          break;
        }
      }
      if (outside == kInf) return sign * inside;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (inside + outside);
        (f(p + sign * mid * u) < kInf ? inside : outside) = mid;
      }
      return sign * inside;
    };
    const double t_lo = exit_at(-1.0), t_hi = exit_at(1.0);
    // Half the samples uniform over the interval, half clustered near p (where F varies on
    // smaller scales near the minimum).
    std::vector<double> ts{0.0};
    const int half = std::max(2, options.line_samples / 2);
    for (int i = 0; i <= half; ++i) ts.push_back(t_lo + (t_hi - t_lo) * i / half);
    for (int i = 1; i <= half / 2; ++i) {
      const double r = std::pow(static_cast<double>(i) / (half / 2 + 1), 3.0);
      ts.push_back(r * t_lo);
      ts.push_back(r * t_hi);
    }
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    const int m = static_cast<int>(ts.size());
    std::vector<double> F(m);
    for (int i = 0; i < m; ++i) F[i] = f(p + ts[i] * u);
    // prefix[i] = argmin F[0..i], suffix[i] = argmin F[i..m-1].
    std::vector<int> prefix(m), suffix(m);
    for (int i = 0; i < m; ++i) prefix[i] = (i > 0 && F[prefix[i - 1]] <= F[i]) ? prefix[i - 1] : i;
    for (int i = m - 1; i >= 0; --i) suffix[i] = (i < m - 1 && F[suffix[i + 1]] <= F[i]) ? suffix[i + 1] : i;
    // Per line, only its largest violation is booked.
    std::optional<Violation> line_worst, line_violation;
    for (int i = 1; i + 1 < m; ++i) {
      const int ia = prefix[i - 1], ib = suffix[i + 1];
      const double level = std::max(F[ia], F[ib]);
      if (!(level < kInf)) continue;
      Violation v;
      v.test = "line";
      v.a = p + ts[ia] * u, v.b = p + ts[ib] * u;
      v.t = (ts[i] - ts[ia]) / (ts[ib] - ts[ia]);
      v.level = level, v.value = F[i];
      v.violation = F[i] < kInf ? F[i] - level : kInf;
      v.relative = tester.relative(F[i], level);
      keep_worst(line_worst, v);
      if (tester.violates(v.value, v.level) && (!line_violation || v.relative > line_violation->relative))
        line_violation = v;
    }
    ++report.lines;
    if (line_violation) report.line_violations += record(report, tester, report.worst_line, *line_violation);
    else if (line_worst) keep_worst(report.worst_line, *line_worst);
  }
  return report;
}

// ---- the study on random patches -------------------------------------------------------------

namespace {

ConvexityOptions parse_options(const nlohmann::json& json, const std::string& path) {
  SpecObject o(json, path);
  ConvexityOptions opt;
  opt.pool = o.positive_int("pool", opt.pool);
  opt.candidate_budget = o.positive_int("candidate_budget", opt.candidate_budget);
  opt.scales = o.positive_int("scales", opt.scales);
  opt.levels = o.positive_int("levels", opt.levels);
  opt.pairs_per_level = o.positive_int("pairs_per_level", opt.pairs_per_level);
  opt.segment_samples = o.positive_int("segment_samples", opt.segment_samples);
  opt.lines = o.positive_int("lines", opt.lines);
  opt.line_samples = o.positive_int("line_samples", opt.line_samples);
  opt.relative_tolerance = o.number("relative_tolerance", opt.relative_tolerance);
  opt.absolute_tolerance = o.number("absolute_tolerance", opt.absolute_tolerance);
  if (opt.relative_tolerance < 0) spec_error(o.path_of("relative_tolerance"), "expected a number >= 0");
  if (opt.absolute_tolerance < 0) spec_error(o.path_of("absolute_tolerance"), "expected a number >= 0");
  if (opt.scales > 30) spec_error(o.path_of("scales"), "expected at most 30");
  o.finish();
  return opt;
}

std::string check_metric(const std::string& name, const std::string& path) {
  if (!metrics::has_metric(name)) {
    std::string known;
    for (const auto& n : metrics::metric_names()) known += (known.empty() ? "" : ", ") + n;
    spec_error(path, "unknown metric '" + name + "' (known: " + known + ")");
  }
  return name;
}

nlohmann::json vector_json(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json points_json(const NodePatch& patch) {
  nlohmann::json nodes = nlohmann::json::array();
  for (int v = 0; v < patch.points.cols(); ++v) {
    nlohmann::json p = nlohmann::json::array();
    for (int d = 0; d < patch.dim; ++d) p.push_back(patch.points(d, v));
    nodes.push_back(std::move(p));
  }
  return nodes;
}

nlohmann::json violation_json(const Violation& v) {
  return {{"test", v.test},
          {"relative", number_or_null(v.relative)},
          {"violation", number_or_null(v.violation)},
          {"level", v.level},
          {"value", number_or_null(v.value)},
          {"t", v.t},
          {"left_feasible_set", !(v.value < kInf)},
          {"a", vector_json(v.a)},
          {"b", vector_json(v.b)}};
}

struct MetricOutcome {
  Eigen::VectorXd minimizer;
  ConvexityReport report;
  std::vector<Minimum> minima;  // distinct local minima found by the multistart, lowest first
};

double max_difference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// Distinct local minima reached from `starts` (plus the first one). A run counts only when it
// converged (gradient below 1e-7); two minima are distinct when more than 1e-4 apart.
std::vector<Minimum> local_minima(const PatchObjective& objective, const Minimum& first,
                                  const std::vector<Eigen::VectorXd>& starts) {
  std::vector<Minimum> minima{first};
  for (const auto& x0 : starts) {
    if (!(objective.value(x0) < kInf)) continue;
    const Minimum m = minimize(objective, x0);
    if (!(m.gradient_norm < 1e-7)) continue;
    bool seen = false;
    for (const auto& q : minima) seen = seen || max_difference(q.x, m.x) < 1e-4;
    if (!seen) minima.push_back(m);
  }
  std::sort(minima.begin(), minima.end(), [](const Minimum& a, const Minimum& b) { return a.value < b.value; });
  return minima;
}

struct TrialOutcome {
  NodePatch patch;
  int draws = 0;
  std::vector<MetricOutcome> metrics;
};

// The largest finite relative violation of a report over both tests.
const Violation* worst_of(const ConvexityReport& r) {
  const Violation* w = r.worst_pair ? &*r.worst_pair : nullptr;
  if (r.worst_line && (!w || r.worst_line->relative > w->relative)) w = &*r.worst_line;
  return w;
}

// One found violation (or closest approach) as JSON, with a segment spec that re-runs it.
nlohmann::json found_json(const ConvexitySpec& s, const std::string& case_name, const std::string& metric,
                          const std::string& label, int trial, const TrialOutcome& o, int mi, const Violation& v) {
  const ConvexityReport& r = o.metrics[mi].report;
  nlohmann::json j = violation_json(v);
  j["trial"] = trial;
  j["minimum"] = r.minimum;
  j["level_above_minimum"] = v.level - r.minimum;
  const bool is_violation = v.value - v.level > s.options.absolute_tolerance + s.options.relative_tolerance * std::abs(v.level);
  j["is_violation"] = is_violation;
  if (!is_violation) return j;
  j["spec"] = {{"type", "segment"},
               {"name", s.name + "-recheck-" + label + "-" + case_name + "-" + metric},
               {"case", case_name},
               {"metric", metric},
               {"nodes", points_json(o.patch)},
               {"a", vector_json(v.a)},
               {"b", vector_json(v.b)},
               {"samples", 201},
               {"found",
                {{"by", s.name},
                 {"seed", s.seed},
                 {"trial", trial},
                 {"amplitude", s.amplitude},
                 {"test", v.test},
                 {"free_nodes", o.patch.free_nodes},
                 {"minimizer", vector_json(o.metrics[mi].minimizer)},
                 {"local_minima", o.metrics[mi].minima.size()},
                 {"minimum", r.minimum},
                 {"level", v.level},
                 {"t", v.t},
                 {"value", number_or_null(v.value)},
                 {"violation", number_or_null(v.violation)},
                 {"relative", number_or_null(v.relative)}}}};
  return j;
}

}  // namespace

ConvexitySpec parse_convexity_spec(const nlohmann::json& json) {
  SpecObject spec(json, "");
  ConvexitySpec s;
  if (spec.string("type", "convexity") != "convexity") spec_error("type", "expected \"convexity\"");
  s.trials = spec.positive_int("trials", s.trials);
  s.seed = spec.seed("seed", s.seed);
  if (const nlohmann::json* m = spec.find("metrics")) {
    s.metrics = spec_strings(*m, "metrics");
    for (std::size_t i = 0; i < s.metrics.size(); ++i) check_metric(s.metrics[i], index_path("metrics", i));
  } else {
    s.metrics = metrics::metric_names();
  }
  if (const nlohmann::json* c = spec.find("cases")) {
    const std::vector<std::string> names = spec_strings(*c, "cases");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto kind = parse_patch_kind(names[i]);
      if (!kind) spec_error(index_path("cases", i), "unknown case '" + names[i] + "' (known: quad-1, hex-1, quad-2, hex-2)");
      s.cases.push_back(*kind);
    }
  } else {
    s.cases.assign(std::begin(kAllPatchKinds), std::end(kAllPatchKinds));
  }
  s.amplitude = spec.number("amplitude", s.amplitude);
  if (const nlohmann::json* m = spec.find("multistart")) {
    if (!(m->is_number_integer() && m->get<std::int64_t>() >= 0 && m->get<std::int64_t>() <= 1000))
      spec_error("multistart", "expected an integer from 0 to 1000");
    s.multistart = m->get<int>();
  }
  if (!(s.amplitude >= 0.0 && s.amplitude < 0.5)) spec_error("amplitude", "expected a number in [0, 0.5)");
  if (const nlohmann::json* o = spec.find("options")) s.options = parse_options(*o, "options");
  s.name = check_plain_name(spec.string("name", s.name), "name");
  // The names built from it (written by write_convexity, re-read as segment specs) are checked
  // now, so a long name is refused before the study runs rather than when its files are written.
  for (PatchKind kind : s.cases)
    for (const auto& metric : s.metrics)
      for (const char* label : {"counterexample", "lowest"}) {
        const std::string suffix = std::string(label) + "-" + std::string(patch_kind_name(kind)) + "-" + metric;
        check_plain_name(s.name + "-recheck-" + suffix, "name");
        check_plain_name(s.name + "-" + suffix + ".json", "name", kMaxFileNameLength);
      }
  spec.string("description", "");  // free text for people; `hexshape run` shows it
  spec.finish();
  return s;
}

nlohmann::json run_convexity(const ConvexitySpec& s) {
  std::vector<std::unique_ptr<metrics::ShapeMetric>> metric_objects;
  for (const auto& name : s.metrics) metric_objects.push_back(metrics::make_metric(name));
  const int M = static_cast<int>(s.metrics.size());

  nlohmann::json summary = nlohmann::json::array(), trials_json = nlohmann::json::array();
  for (std::size_t ci = 0; ci < s.cases.size(); ++ci) {
    const PatchKind kind = s.cases[ci];
    const std::string case_name(patch_kind_name(kind));
    std::vector<TrialOutcome> outcomes(s.trials);
    // Exceptions must not leave the parallel region: keep the first trial's message, rethrow after.
    std::vector<std::string> errors(s.trials);
#pragma omp parallel for schedule(dynamic, 1)
    for (int t = 0; t < s.trials; ++t) try {
      const std::uint64_t config_seed = mix(mix(s.seed, static_cast<std::uint64_t>(kind)), static_cast<std::uint64_t>(t));
      mesh::SplitMix64 config_rng(config_seed);
      TrialOutcome& out = outcomes[t];
      out.patch = random_patch(kind, s.amplitude, config_rng, 1000, &out.draws);
      for (int mi = 0; mi < M; ++mi) {
        const PatchObjective objective(out.patch, *metric_objects[mi]);
        const Minimum minimum = minimize(objective, objective.reference());
        mesh::SplitMix64 sample_rng(mix(config_seed, 0x51ab1e));
        MetricOutcome mo;
        mo.minimizer = minimum.x;
        mo.report = check_sublevel_convexity([&](const Eigen::VectorXd& x) { return objective.value(x); }, minimum.x,
                                             1.25, s.options, sample_rng);
        // Multistart: from the ends of the lowest violation and from random feasible points.
        std::vector<Eigen::VectorXd> starts;
        if (mo.report.lowest) starts = {mo.report.lowest->a, mo.report.lowest->b};
        mesh::SplitMix64 start_rng(mix(config_seed, 0x57a27));
        for (int k = 0, tries = 0; k < s.multistart && tries < 100 * s.multistart; ++tries) {
          Eigen::VectorXd x = minimum.x;
          for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += start_rng.uniform(-1.0, 1.0);
          if (objective.value(x) < kInf) starts.push_back(std::move(x)), ++k;
        }
        mo.minima = local_minima(objective, minimum, starts);
        out.metrics.push_back(std::move(mo));
      }
    } catch (const std::exception& e) {
      errors[t] = e.what();
    }
    for (int t = 0; t < s.trials; ++t)
      if (!errors[t].empty()) throw InputError(case_name + " trial " + std::to_string(t) + ": " + errors[t]);

    for (int mi = 0; mi < M; ++mi) {
      int sublevel = 0, lines = 0, both = 0, both_first = 0, pairs = 0, pair_violations = 0, line_count = 0,
          line_violations = 0, left_domain = 0, several_minima = 0, several_minima_nonconvex = 0;
      int worst_trial = -1, lowest_trial = -1, several_example = -1;
      const Violation *worst = nullptr, *lowest = nullptr;
      for (int t = 0; t < s.trials; ++t) {
        const ConvexityReport& r = outcomes[t].metrics[mi].report;
        sublevel += r.sublevel_convex();
        lines += r.line_quasiconvex();
        const bool convex = r.sublevel_convex() && r.line_quasiconvex();
        both += convex;
        if (t < 12) both_first += convex;
        pairs += r.pairs, pair_violations += r.pair_violations;
        line_count += r.lines, line_violations += r.line_violations;
        left_domain += r.left_domain;
        if (outcomes[t].metrics[mi].minima.size() > 1) {
          ++several_minima;
          several_minima_nonconvex += !convex;
          if (several_example < 0) several_example = t;
        }
        const Violation* w = worst_of(r);
        if (w && (!worst || w->relative > worst->relative)) worst = w, worst_trial = t;
        const double above = r.lowest ? r.lowest->level - r.minimum : 0.0;
        if (r.lowest && (!lowest || above < lowest->level - outcomes[lowest_trial].metrics[mi].report.minimum))
          lowest = &*r.lowest, lowest_trial = t;
      }
      nlohmann::json row = {{"case", case_name},
                            {"metric", s.metrics[mi]},
                            {"trials", s.trials},
                            {"sublevel_convex", sublevel},
                            {"line_quasiconvex", lines},
                            {"convex", both},
                            {"fraction_convex", static_cast<double>(both) / s.trials},
                            {"fraction_convex_first_12", static_cast<double>(both_first) / std::min(12, s.trials)},
                            {"pairs", pairs},
                            {"pair_violations", pair_violations},
                            {"lines", line_count},
                            {"line_violations", line_violations},
                            {"left_feasible_set", left_domain},
                            {"several_local_minima", several_minima},
                            {"several_local_minima_and_not_convex", several_minima_nonconvex}};
      if (several_example >= 0) {
        nlohmann::json minima = nlohmann::json::array();
        for (const auto& m : outcomes[several_example].metrics[mi].minima)
          minima.push_back({{"F", m.value}, {"x", vector_json(m.x)}});
        row["several_local_minima_example"] = {{"trial", several_example},
                                               {"nodes", points_json(outcomes[several_example].patch)},
                                               {"minima", minima}};
      }
      if (worst)
        row["worst"] = found_json(s, case_name, s.metrics[mi], "worst", worst_trial, outcomes[worst_trial], mi, *worst);
      if (lowest)
        row["lowest"] = found_json(s, case_name, s.metrics[mi], "lowest", lowest_trial, outcomes[lowest_trial], mi, *lowest);
      summary.push_back(std::move(row));
    }
    for (int t = 0; t < s.trials; ++t) {
      nlohmann::json per_metric = nlohmann::json::object();
      for (int mi = 0; mi < M; ++mi) {
        const ConvexityReport& r = outcomes[t].metrics[mi].report;
        const Violation* w = worst_of(r);
        per_metric[s.metrics[mi]] = {
            {"minimum", r.minimum},
            {"sublevel_convex", r.sublevel_convex()},
            {"line_quasiconvex", r.line_quasiconvex()},
            {"points", r.points},
            {"pair_violations", r.pair_violations},
            {"line_violations", r.line_violations},
            {"left_feasible_set", r.left_domain},
            {"local_minima", outcomes[t].metrics[mi].minima.size()},
            {"worst_relative", w ? number_or_null(w->relative) : nlohmann::json(nullptr)},
            {"lowest_violation_level_above_minimum",
             r.lowest ? nlohmann::json(r.lowest->level - r.minimum) : nlohmann::json(nullptr)}};
      }
      trials_json.push_back({{"case", case_name}, {"trial", t}, {"draws", outcomes[t].draws}, {"metrics", per_metric}});
    }
  }

  nlohmann::json cases = nlohmann::json::array();
  for (PatchKind k : s.cases) cases.push_back(std::string(patch_kind_name(k)));
  const ConvexityOptions& o = s.options;
  return {{"type", "convexity"},
          {"name", s.name},
          {"trials", s.trials},
          {"seed", s.seed},
          {"amplitude", s.amplitude},
          {"multistart", s.multistart},
          {"metrics", s.metrics},
          {"cases", cases},
          {"options",
           {{"pool", o.pool}, {"candidate_budget", o.candidate_budget}, {"scales", o.scales}, {"levels", o.levels},
            {"pairs_per_level", o.pairs_per_level}, {"segment_samples", o.segment_samples}, {"lines", o.lines},
            {"line_samples", o.line_samples}, {"relative_tolerance", o.relative_tolerance},
            {"absolute_tolerance", o.absolute_tolerance}}},
          {"note",
           "Numerical evidence, not proof: a configuration counts as convex when no sampled segment between two "
           "points of a sublevel set rises above the level and no sampled line has an interior local maximum "
           "(within tolerance). In 2D, mean-ratio, inverse-condition and modified-winslow are the same function "
           "mu = kappa/2, so their quad rows coincide."},
          {"summary", summary},
          {"per_trial", trials_json}};
}

nlohmann::json run_convexity(const nlohmann::json& spec) { return run_convexity(parse_convexity_spec(spec)); }

std::vector<std::filesystem::path> write_convexity(const nlohmann::json& result, const std::filesystem::path& dir) {
  const std::string name = result.at("name").get<std::string>();
  std::vector<std::filesystem::path> written{file_in(dir, name + ".json", "name"), file_in(dir, name + ".csv", "name")};
  mesh::write_file_atomically(written[0], result.dump(1) + "\n");
  std::ostringstream csv;
  csv << "case,metric,trials,sublevel_convex,line_quasiconvex,convex,fraction_convex,fraction_convex_first_12,"
         "pairs,pair_violations,lines,line_violations,left_feasible_set,worst_relative,lowest_level_above_minimum\n";
  for (const auto& row : result.at("summary")) {
    std::string worst, lowest;
    if (row.contains("worst") && !row["worst"]["relative"].is_null()) worst = row["worst"]["relative"].dump();
    if (row.contains("lowest")) lowest = row["lowest"]["level_above_minimum"].dump();
    csv << row["case"].get<std::string>() << ',' << row["metric"].get<std::string>() << ',' << row["trials"] << ','
        << row["sublevel_convex"] << ',' << row["line_quasiconvex"] << ',' << row["convex"] << ','
        << row["fraction_convex"] << ',' << row["fraction_convex_first_12"] << ',' << row["pairs"] << ','
        << row["pair_violations"] << ',' << row["lines"] << ',' << row["line_violations"] << ','
        << row["left_feasible_set"] << ',' << worst << ',' << lowest << '\n';
    for (const auto& [key, label] : {std::pair{"worst", "counterexample"}, std::pair{"lowest", "lowest"}}) {
      if (!row.contains(key) || !row[key].contains("spec")) continue;
      const auto path = file_in(dir, name + "-" + label + "-" + row["case"].get<std::string>() + "-" +
                                         row["metric"].get<std::string>() + ".json", "name");
      mesh::write_file_atomically(path, row[key]["spec"].dump(2) + "\n");
      written.push_back(path);
    }
  }
  mesh::write_file_atomically(written[1], csv.str());
  return written;
}

// ---- re-running one segment ------------------------------------------------------------------

SegmentSpec parse_segment_spec(const nlohmann::json& json) {
  SpecObject spec(json, "");
  SegmentSpec s;
  if (spec.string("type", "segment") != "segment") spec_error("type", "expected \"segment\"");
  const std::string case_name = spec_string(spec.require("case"), "case");
  const auto kind = parse_patch_kind(case_name);
  if (!kind) spec_error("case", "unknown case '" + case_name + "' (known: quad-1, hex-1, quad-2, hex-2)");
  s.kind = *kind;
  s.metric = check_metric(spec.string("metric", s.metric), "metric");
  s.patch = regular_patch(s.kind);
  const nlohmann::json& nodes = spec.require("nodes");
  const int count = static_cast<int>(s.patch.points.cols()), dim = s.patch.dim;
  const std::string shape = dim == 2 ? "[x, y]" : "[x, y, z]";
  if (!nodes.is_array() || static_cast<int>(nodes.size()) != count)
    spec_error("nodes", "expected " + std::to_string(count) + " nodes " + shape + " for " + case_name);
  for (int v = 0; v < count; ++v) {
    const std::vector<double> p = spec_numbers(nodes[v], index_path("nodes", v), dim, shape);
    for (int d = 0; d < dim; ++d) s.patch.points(d, v) = p[d];
  }
  const int n = s.patch.dimension();
  const std::string point_shape = std::to_string(n) + " free-node coordinates";
  const std::vector<double> a = spec_numbers(spec.require("a"), "a", n, point_shape);
  const std::vector<double> b = spec_numbers(spec.require("b"), "b", n, point_shape);
  s.a = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
  s.b = Eigen::Map<const Eigen::VectorXd>(b.data(), n);
  s.samples = spec.positive_int("samples", s.samples);
  if (s.samples < 3 || s.samples > 100001) spec_error("samples", "expected an integer from 3 to 100001");
  s.name = check_plain_name(spec.string("name", s.name), "name");
  spec.string("description", "");  // free text for people; `hexshape run` shows it
  spec.allow("found");
  spec.finish();
  return s;
}

nlohmann::json run_segment(const SegmentSpec& s) {
  const auto metric = metrics::make_metric(s.metric);
  const PatchObjective objective(s.patch, *metric);
  const double fa = objective.value(s.a), fb = objective.value(s.b);
  const double level = std::max(fa, fb);
  std::vector<double> ts(s.samples);
  nlohmann::json values = nlohmann::json::array();
  double best = -kInf, best_t = 0;
  for (int i = 0; i < s.samples; ++i) {
    ts[i] = static_cast<double>(i) / (s.samples - 1);
    const double v = objective.value(s.a + ts[i] * (s.b - s.a));
    values.push_back(number_or_null(v));
    if (i > 0 && i + 1 < s.samples && v > best) best = v, best_t = ts[i];
  }
  nlohmann::json minimum = nullptr;
  double f_star = std::min(fa, fb);
  if (f_star < kInf) {
    const Minimum m = minimize(objective, fa <= fb ? s.a : s.b);
    f_star = m.value;
    minimum = {{"F", m.value}, {"x", vector_json(m.x)}};
  }
  const bool finite = best < kInf && level < kInf;
  return {{"type", "segment"},
          {"name", s.name},
          {"case", std::string(patch_kind_name(s.kind))},
          {"metric", s.metric},
          {"F_a", number_or_null(fa)},
          {"F_b", number_or_null(fb)},
          {"level", number_or_null(level)},
          {"t", ts},
          {"F", values},
          {"max", {{"t", best_t}, {"F", number_or_null(best)}}},
          {"violation", finite ? nlohmann::json(best - level) : nlohmann::json(nullptr)},
          {"relative", finite ? nlohmann::json((best - level) / std::max(level - f_star, 1e-300)) : nlohmann::json(nullptr)},
          {"left_feasible_set", !(best < kInf)},
          {"minimum", minimum}};
}

nlohmann::json run_segment(const nlohmann::json& spec) { return run_segment(parse_segment_spec(spec)); }

std::vector<std::filesystem::path> write_segment(const nlohmann::json& result, const std::filesystem::path& dir) {
  const std::string name = result.at("name").get<std::string>();
  const auto json_path = file_in(dir, name + ".json", "name"), csv_path = file_in(dir, name + ".csv", "name");
  mesh::write_file_atomically(json_path, result.dump(1) + "\n");
  std::ostringstream csv;
  csv << "t,F\n";
  char buffer[64];
  for (std::size_t i = 0; i < result["t"].size(); ++i) {
    const auto& f = result["F"][i];
    std::snprintf(buffer, sizeof buffer, "%.17g,", result["t"][i].get<double>());
    csv << buffer;
    if (f.is_null()) csv << "nan\n";
    else {
      std::snprintf(buffer, sizeof buffer, "%.17g\n", f.get<double>());
      csv << buffer;
    }
  }
  mesh::write_file_atomically(csv_path, csv.str());
  return {json_path, csv_path};
}

}  // namespace hexshape::experiments
