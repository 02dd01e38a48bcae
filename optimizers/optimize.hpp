#pragma once
// One call from a mesh to an optimized mesh: builds the Problem, runs the optimizer by name,
// writes the result back into the mesh, and measures the mesh before and after. The CLI's
// `optimize` command and the experiment runner both go through here.
#include "metrics/quality.hpp"
#include "optimizers/optimizer.hpp"

#include <string>

namespace hexshape::optimizers {

struct OptimizeRequest {
  std::string metric = "condition";
  std::string optimizer = "paper-cg";
  ProblemOptions problem;
  OptimizerOptions options;
};

struct OptimizeResult {
  Summary summary;
  metrics::QualitySummary before, after;
  int active_cells = 0;  // elements in the objective after culling
  int free_nodes = 0;    // nodes that could move after culling
};

template <int K>
OptimizeResult optimize(mesh::CellMesh<K>& mesh, const OptimizeRequest& request);

// {status, reason, iterations, evaluations, gradient_evaluations, seconds, cpu_seconds, before,
//  after, active_cells, free_nodes, summary}; before/after as `hexshape quality --json`.
nlohmann::json to_json(const OptimizeResult& result, bool with_trace = false);

}  // namespace hexshape::optimizers
