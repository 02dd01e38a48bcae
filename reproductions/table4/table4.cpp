// Table IV: CPU time against mesh size on a perturbed brick, the timing fit CPU = c N^a and its
// extrapolation to a million nodes; continued past the paper with the fast configuration.
// Measures; the checks are checks.cpp, the prose report.md beside this file.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"
#include "reproductions/table4/table4.hpp"
#include "reproductions/table4_fit.hpp"

#include <cmath>
#include <map>
#include <set>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;
using Points = std::vector<std::pair<double, double>>;

const json* paper_row_for(const json& paper, int hexes) {
  for (const auto& r : paper["rows"])
    if (r[1].get<int>() == hexes) return &r;
  return nullptr;
}

// The amplitude study: which perturbation makes culling keep and free as many as the paper's brick.
double measure_amplitudes(Experiments& ex, json& v) {
  const experiments::ExperimentResult amplitudes = ex.run("amplitudes");
  std::map<double, std::map<int, CullCounts>> cells;  // amplitude -> hexes -> counts
  for (const RunRecord& r : amplitudes.runs) cells[r.run.mesh.amplitude][r.result.before.cells] = {r.result.active_cells, r.result.free_nodes};
  std::map<int, CullCounts> paper_counts;
  for (const auto& r : v["paper"]["rows"]) paper_counts[r[1].get<int>()] = {r[2].get<int>(), r[3].get<int>()};
  const std::vector<AmplitudeScore> scores = score_amplitudes(cells, paper_counts);
  const int best = best_amplitude(scores);
  if (best < 0) throw std::logic_error("experiments/table4-amplitudes.json: sweep: no amplitude was run");
  const AmplitudeScore &chosen = scores[best];
  const AmplitudeScore *best_kept = &scores[0], *best_free = &scores[0], *best_sum = &scores[0];
  for (const auto& sc : scores) {
    if (sc.kept_error < best_kept->kept_error) best_kept = &sc;
    if (sc.free_error < best_free->free_error) best_free = &sc;
    if (sc.total() < best_sum->total()) best_sum = &sc;
  }
  json& study = v["study"];
  for (const auto& [h, _] : cells.begin()->second) {
    const json* pr = paper_row_for(v["paper"], h);
    study["sizes"].push_back({{"hexes", h}, {"paper", pr ? json{{"kept", (*pr)[2]}, {"free", (*pr)[3]}} : json(nullptr)}});
  }
  for (const auto& sc : scores) {
    json row = {{"amplitude", sc.amplitude}, {"chosen", &sc == &chosen}, {"kept_error", sc.kept_error},
                {"free_error", sc.free_error}, {"total", sc.total()}, {"worst_relative", sc.worst_relative}};
    for (const auto& [h, c] : cells.at(sc.amplitude)) row["counts"].push_back({{"kept", c.kept}, {"free", c.free}});
    study["rows"].push_back(row);
    v["data"]["amplitude_study"].push_back({{"amplitude", sc.amplitude}, {"kept_error", sc.kept_error},
                                            {"free_error", sc.free_error}, {"worst_relative", sc.worst_relative}});
  }
  study["chosen"] = {{"amplitude", chosen.amplitude}, {"worst_relative", chosen.worst_relative},
                     {"kept_error", chosen.kept_error}, {"free_error", chosen.free_error}};
  study["sum_pick"] = best_sum != &chosen ? json{{"amplitude", best_sum->amplitude}, {"worst_relative", best_sum->worst_relative}} : json(nullptr);
  study["best_kept"] = {{"amplitude", best_kept->amplitude}, {"error", best_kept->kept_error}};
  study["best_free"] = {{"amplitude", best_free->amplitude}, {"error", best_free->free_error}};
  v["data"]["amplitude"] = chosen.amplitude;
  return chosen.amplitude;
}

json target_run(const RunRecord& r) {
  return {{"hexes", r.result.before.cells}, {"status", optimizers::to_string(r.result.summary.status)},
          {"worst_before", worst_before(r)}, {"worst_after", worst_after(r)}, {"tangled", r.result.after.tangled}};
}

json timing(const RunRecord& r) {
  const auto& s = r.result.summary;
  return {{"free_nodes", r.result.free_nodes}, {"cpu_seconds", s.cpu_seconds}, {"wall_seconds", s.wall_seconds},
          {"iterations", s.iterations}, {"evaluations", s.evaluations}, {"status", optimizers::to_string(s.status)},
          {"worst_after", worst_after(r)}};
}

// NaN (null in report.json) for a fit that could not be made.
json fit_value(const Fit& f, double n_big) {
  const double nan = std::nan("");
  return {{"valid", f.valid}, {"c", f.valid ? f.c : nan}, {"a", f.valid ? f.a : nan}, {"seconds_at", f.at(n_big)}, {"points", f.points}};
}

// The fits time = c N^a of the paper's rows, ours paper-faithful and fast, and past the paper.
void measure_fits(const Points& faithful, const Points& fast_cpu, const Points& fast_wall,
                  const std::vector<const RunRecord*>& large, json& v) {
  Points paper_points, cpu_all = fast_cpu, wall_all = fast_wall, large_wall;
  for (const auto& r : v["paper"]["rows"]) paper_points.emplace_back(r[3].get<double>(), r[4].get<double>());
  for (const RunRecord* r : large) {
    wall_all.emplace_back(r->result.free_nodes, r->result.summary.wall_seconds);
    cpu_all.emplace_back(r->result.free_nodes, r->result.summary.cpu_seconds);
    large_wall.emplace_back(r->result.free_nodes, r->result.summary.wall_seconds);
  }
  Fit stated;
  stated.c = v["paper"]["fit"]["c"].get<double>();
  stated.a = v["paper"]["fit"]["a"].get<double>();
  stated.valid = true;
  const double n = v["n_big"].get<double>();
  const std::vector<std::pair<std::string, Fit>> fits = {
      {"paper_stated", stated}, {"paper_rows", fit_power_law(paper_points)}, {"faithful", fit_power_law(faithful)},
      {"fast_cpu", fit_power_law(fast_cpu)}, {"fast_wall", fit_power_law(fast_wall)},
      {"fast_cpu_extended", fit_power_law(cpu_all)}, {"fast_wall_extended", fit_power_law(wall_all)},
      {"fast_wall_large_only", fit_power_law(large_wall)}};
  for (const auto& [name, f] : fits) {
    v["fits"][name] = fit_value(f, n);
    v["data"]["fit"][name] = fit_value(f, n);
    v["data"]["fit"][name].erase("valid");
  }
  v["data"]["fit"]["nodes"] = n;
  v["large_fit_shown"] = v["fits"]["fast_wall_large_only"]["points"].get<int>() >= 2;
}

// The paper-faithful and the fast configuration on the same meshes, and the fast one past them.
void measure_configurations(Experiments& ex, double amplitude, json& v) {
  json faithful = ex.spec("paper"), fast = ex.spec("fast");
  for (json* s : {&faithful, &fast}) (*s)["mesh"]["perturb"]["amplitude"] = amplitude;
  v["faithful"] = {{"optimizer", faithful["optimizer"]}, {"gradient", faithful["problem"]["gradient"]}};
  const json& config = fast["sweep"]["product"][0]["patches"][0];  // the one patch of the first axis
  const json& p = config["problem"];
  const json& o = config["optimizer"];
  v["configuration"] = {{"optimizer", o.is_string() ? o.get<std::string>() : o.is_object() ? o.value("name", std::string("?")) : o.dump()},
                        {"floor", p.contains("floor") ? p["floor"] : json(nullptr)}, {"cull", p.value("cull", true)},
                        {"gradient", p.value("gradient", std::string("analytic"))}, {"threads", p.value("threads", 0)}};
  v["configuration"]["all_threads"] = v["configuration"]["threads"] == 0;
  const experiments::ExperimentResult paper_runs = ex.run("paper", faithful), fast_all = ex.run("fast", fast);
  std::set<int> paper_hexes;
  for (const auto& r : v["paper"]["rows"]) paper_hexes.insert(r[1].get<int>());
  std::vector<const RunRecord*> fast_paper, fast_large;
  for (const RunRecord& r : fast_all.runs) (paper_hexes.count(r.result.before.cells) ? fast_paper : fast_large).push_back(&r);

  Points faithful_points, fast_cpu, fast_wall;
  v["rows"] = json::array();
  v["target_paper"] = json::array();
  for (std::size_t i = 0; i < paper_runs.runs.size(); ++i) {
    const RunRecord& r = paper_runs.runs[i];
    const RunRecord* f = i < fast_paper.size() ? fast_paper[i] : nullptr;
    const json* pr = paper_row_for(v["paper"], r.result.before.cells);
    json row = {{"label", r.run.label}, {"hexes", r.result.before.cells}, {"kept", r.result.active_cells},
                {"free_nodes", r.result.free_nodes}, {"run", timing(r)}, {"fast", f ? timing(*f) : json(nullptr)},
                {"paper", pr ? json{{"size", (*pr)[0]}, {"hexes", (*pr)[1]}, {"kept", (*pr)[2]}, {"nodes", (*pr)[3]}, {"cpu", (*pr)[4]}} : json(nullptr)}};
    v["rows"].push_back(row);
    if (pr) v["matched"].push_back(row);
    v["target_paper"].push_back(target_run(r));
    json paper_config = row["run"];
    paper_config.erase("free_nodes");
    v["data"]["rows"].push_back({{"hexes", row["hexes"]}, {"kept", row["kept"]}, {"free_nodes", row["free_nodes"]},
                                 {"paper", paper_config}, {"fast", row["fast"]}});
    faithful_points.emplace_back(r.result.free_nodes, r.result.summary.cpu_seconds);
    if (f) {
      fast_cpu.emplace_back(f->result.free_nodes, f->result.summary.cpu_seconds);
      fast_wall.emplace_back(f->result.free_nodes, f->result.summary.wall_seconds);
    }
  }
  if (!v.contains("matched")) v["matched"] = json::array();
  v["target_fast"] = json::array();
  for (const RunRecord* r : fast_paper) v["target_fast"].push_back(target_run(*r));
  measure_fits(faithful_points, fast_cpu, fast_wall, fast_large, v);
  measure_past_the_paper(fast_all, fast_large, ex.settings()["large_hexes"], v);
  measure_million_nodes(fast_large.empty() ? nullptr : fast_large.back(), v);
}

}  // namespace

json measure_table4(Experiments& ex) {
  json v = {{"paper", paper_data("table4")}};
  v["target"] = v["paper"]["target"];
  v["target_squared"] = v["target"].get<double>() * v["target"].get<double>();
  v["n_big"] = v["paper"]["extrapolation"]["nodes"].get<double>();
  for (const auto& r : v["paper"]["rows"]) v["cube_roots"].push_back(std::lround(std::cbrt(r[1].get<double>())));
  measure_configurations(ex, measure_amplitudes(ex, v), v);
  return v;
}

}  // namespace hexshape::reproductions
