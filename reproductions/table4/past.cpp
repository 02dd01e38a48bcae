// Table IV continued past the paper: the fast configuration on larger bricks, what a node and
// iteration costs at each size, Mesquite's timings beside ours, and a million nodes.
#include "reproductions/embedded.hpp"
#include "reproductions/table4/table4.hpp"

#include <cmath>
#include <map>
#include <set>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

json large_run(const RunRecord& r) {
  const auto& s = r.result.summary;
  return {{"hexes", r.result.before.cells}, {"free_nodes", r.result.free_nodes}, {"status", optimizers::to_string(s.status)},
          {"iterations", s.iterations}, {"evaluations", s.evaluations}, {"wall_seconds", s.wall_seconds},
          {"cpu_seconds", s.cpu_seconds}, {"worst_before", worst_before(r)}, {"worst_after", worst_after(r)},
          {"tangled", r.result.after.tangled}};
}

// What a node-iteration costs at each size shows the fixed costs of the small runs.
void measure_costs(const experiments::ExperimentResult& fast_all, json& v) {
  v["costs"] = json::array();
  for (const RunRecord& r : fast_all.runs) {
    const auto& s = r.result.summary;
    const double us = s.iterations > 0 && r.result.free_nodes > 0
                          ? 1e6 * s.wall_seconds / (static_cast<double>(s.iterations) * r.result.free_nodes)
                          : std::nan("");
    v["costs"].push_back({{"hexes", r.result.before.cells}, {"free_nodes", r.result.free_nodes},
                          {"iterations", s.iterations}, {"wall_seconds", s.wall_seconds}, {"us", us}});
  }
  v["small_cost"] = v["costs"].empty() ? std::nan("") : v["costs"].front()["us"].get<double>();
  v["large_cost"] = v["costs"].empty() ? std::nan("") : v["costs"].back()["us"].get<double>();
}

// Mesquite's timings (reproductions/paper/peers.json) by cells per direction, beside our fast runs.
// Mesquite runs to convergence on 0.35-perturbed unit-cube grids; ours stop at the target, so the
// columns compare the time to a usable mesh, not the same stopping point.
void measure_peers(const experiments::ExperimentResult& fast_all, json& v) {
  const json cg = peer_run("mesquite-condition-cg-grids"), shape = peer_run("mesquite-shape-improver-grids"),
             lap = peer_run("mesquite-laplace-wrapper-grids");
  v["peers"] = {{"source", cg["source"]}, {"method", cg["method"]}, {"mesh", cg["mesh"]}, {"rows", json::array()}};
  std::map<int, json> by_n;  // cells per direction -> {cg, shape, laplace}
  for (const auto& [key, p] : std::map<std::string, const json*>{{"cg", &cg}, {"shape", &shape}, {"laplace", &lap}})
    for (const auto& s : (*p)["seconds_by_cells"]) by_n[s[0].get<int>()][key] = s[1];
  for (auto& [n, cols] : by_n) {
    const RunRecord* ours = nullptr;
    for (const RunRecord& r : fast_all.runs)
      if (r.result.before.cells == n * n * n) ours = &r;
    for (const char* key : {"cg", "shape", "laplace"})
      if (!cols.contains(key)) cols[key] = nullptr;
    cols["n"] = n;
    cols["ours"] = ours ? json{{"wall_seconds", ours->result.summary.wall_seconds}, {"cpu_seconds", ours->result.summary.cpu_seconds}}
                        : json(nullptr);
    v["peers"]["rows"].push_back(cols);
    v["data"]["peers"].push_back({{"cells_per_direction", n},
                                  {"ours_wall_seconds", ours ? json(ours->result.summary.wall_seconds) : json(nullptr)},
                                  {"mesquite_condition_cg", cols["cg"]}});
  }
}

}  // namespace

void measure_past_the_paper(const experiments::ExperimentResult& fast_all, const std::vector<const RunRecord*>& large,
                            const json& expected_large, json& v) {
  measure_costs(fast_all, v);
  v["large"] = json::array();
  std::set<int> missing;
  for (const auto& h : expected_large) missing.insert(h.get<int>());
  for (const RunRecord* r : large) {
    const json run = large_run(*r);
    v["large"].push_back(run);
    v["data"]["large"].push_back({{"hexes", run["hexes"]}, {"free_nodes", run["free_nodes"]}, {"wall_seconds", run["wall_seconds"]},
                                  {"cpu_seconds", run["cpu_seconds"]}, {"iterations", run["iterations"]},
                                  {"status", run["status"]}, {"worst_after", run["worst_after"]}});
    missing.erase(r->result.before.cells);
  }
  v["missing_large"] = missing.empty() ? json(nullptr) : json(*missing.begin());
  measure_peers(fast_all, v);
}

void measure_million_nodes(const RunRecord* biggest, json& v) {
  const double n = v["n_big"].get<double>();
  json data = {{"paper_hours", v["fits"]["paper_stated"]["seconds_at"].get<double>() / 3600},
               {"faithful_hours", v["fits"]["faithful"]["seconds_at"].get<double>() / 3600},
               {"fast_wall_seconds_fit", v["fits"]["fast_wall_extended"]["seconds_at"]}};
  if (biggest)
    data["fast_measured"] = {{"hexes", biggest->result.before.cells}, {"free_nodes", biggest->result.free_nodes},
                             {"wall_seconds", biggest->result.summary.wall_seconds},
                             {"cpu_seconds", biggest->result.summary.cpu_seconds}};
  v["biggest"] = biggest ? large_run(*biggest) : json(nullptr);
  v["findings"]["table4.million-nodes"] = {{"data", data}, {"nodes", n}};
}

}  // namespace hexshape::reproductions
