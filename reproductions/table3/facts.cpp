// Table III's figures of one run or mesh: counts over the initial mesh, the floored objective,
// the agreement of two traces.
#include "reproductions/table3/table3.hpp"

#include "mesh/topology.hpp"
#include "metrics/quality.hpp"
#include "optimizers/problem.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

double relative(double a, double b) {
  if (a == b) return 0.0;
  return std::abs(a - b) / std::max(std::abs(a), std::abs(b));
}

// Non-boundary nodes of the culled list: what "every node of a kept element moves" would free.
int nodes_of_kept(const RunRecord& r, const mesh::HexMesh& m, const mesh::FreeNodes& all) {
  optimizers::ProblemOptions options = r.run.request.problem;
  options.gradient = optimizers::GradientMode::kAnalytic;
  const auto problem = optimizers::make_problem(m, r.run.request.metric, options);
  std::set<int> nodes;
  for (int c : problem->active_cells())
    for (int v : m.cells[c])
      if (all.index[v] >= 0) nodes.insert(v);
  return static_cast<int>(nodes.size());
}

}  // namespace

json mesh_facts(const RunRecord& r, double cutoff) {
  json f = {{"hexes", 0}, {"free_nodes", 0}, {"above_worst", 0}, {"above_rms", 0}, {"nodes_of_kept", 0}, {"structured", false},
            {"mean_worst", 0.0}, {"mean_rms", 0.0}, {"max_worst", 0.0}, {"max_rms", 0.0}};
  if (!r.initial_mesh) return f;
  f["mean_worst"] = r.result.before.condition.mean;
  f["mean_rms"] = r.result.before.rms_condition.mean;
  f["max_worst"] = r.result.before.condition.max;
  f["max_rms"] = r.result.before.rms_condition.max;
  const auto& m = std::get<mesh::HexMesh>(r.initial_mesh->mesh);
  const mesh::HexTopology topology = mesh::build_topology(m);
  const mesh::FreeNodes all = mesh::free_nodes(m, topology);
  // Every interior node in exactly 8 hexes and 6 edge neighbours: a structured grid, on which
  // Laplacian smoothing with the boundary fixed is itself a good smoother.
  bool structured = true;
  for (int v = 0; v < m.num_points(); ++v)
    if (!topology.boundary_node[v] && topology.node_offsets[v + 1] > topology.node_offsets[v])
      structured = structured && topology.node_offsets[v + 1] - topology.node_offsets[v] == 8 &&
                   topology.edge_offsets[v + 1] - topology.edge_offsets[v] == 6;
  int above_worst = 0, above_rms = 0;
  for (const auto& q : metrics::cell_qualities(m)) {
    above_worst += q.worst_condition >= cutoff;
    above_rms += q.rms_condition >= cutoff;
  }
  f["hexes"] = m.num_cells();
  f["free_nodes"] = all.size();
  f["structured"] = structured;
  f["above_worst"] = above_worst;
  f["above_rms"] = above_rms;
  if (r.run.request.problem.cull) f["nodes_of_kept"] = nodes_of_kept(r, m, all);
  return f;
}

json run_value(const RunRecord& r) {
  const auto& s = r.result.summary;
  return {{"label", r.run.label}, {"optimizer", r.run.request.optimizer}, {"status", optimizers::to_string(s.status)},
          {"reason", s.reason}, {"iterations", s.iterations}, {"evaluations", s.evaluations},
          {"worst_before", r.result.before.condition.max}, {"worst_after", r.result.after.condition.max},
          {"rms_after", r.result.after.rms_condition.max}, {"mean_after", r.result.after.condition.mean},
          {"tangled", r.result.after.tangled}, {"sj_before", r.result.before.scaled_jacobian.min},
          {"sj_after", r.result.after.scaled_jacobian.min}, {"wall_seconds", s.wall_seconds}, {"cpu_seconds", s.cpu_seconds},
          {"initial_objective", s.initial_objective}, {"final_objective", s.final_objective},
          {"active_cells", r.result.active_cells}, {"free_nodes", r.result.free_nodes}};
}

double driving_mean(const RunRecord& r, bool first) {
  const auto& t = r.result.summary.trace;
  if (t.empty()) return std::nan("");
  return first ? t.front().mean_condition : t.back().mean_condition;
}

double relative_change(double before, double after) { return std::abs(after - before) / std::abs(before); }

std::string mesh_id(const std::string& label) {
  std::string id;
  for (char c : label) id += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  return id;
}

const RunRecord* by_label(const experiments::ExperimentResult& r, const std::string& label) {
  for (const RunRecord& run : r.runs)
    if (run.run.label == label) return &run;
  return nullptr;
}

TraceAgreement trace_agreement(const std::vector<optimizers::TraceRow>& a, const std::vector<optimizers::TraceRow>& b,
                               int max_rows) {
  TraceAgreement t;
  t.rows = static_cast<int>(std::min({a.size(), b.size(), static_cast<std::size_t>(std::max(max_rows, 0))}));
  for (int i = 0; i < t.rows; ++i) {
    t.objective = std::max(t.objective, relative(a[i].objective, b[i].objective));
    t.max_condition = std::max(t.max_condition, relative(a[i].max_condition, b[i].max_condition));
  }
  return t;
}

double floored_objective(const mesh::HexMesh& mesh, double p) {
  optimizers::ProblemOptions options;
  options.p = p;
  options.floor = p * p;
  options.cull = false;
  options.measure = optimizers::ElementMeasure::kWorstCorner;
  const auto problem = optimizers::make_problem(mesh, "condition", options);
  return problem->value(problem->initial_point().data());
}

}  // namespace hexshape::reproductions
