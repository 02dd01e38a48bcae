#include "optimizers/optimize.hpp"

#include "optimizers/registry.hpp"

namespace hexshape::optimizers {

template <int K>
OptimizeResult optimize(mesh::CellMesh<K>& mesh, const OptimizeRequest& request) {
  OptimizeResult result;
  result.before = metrics::summarize(mesh);
  std::unique_ptr<Optimizer> optimizer = make_optimizer(request.optimizer);
  std::unique_ptr<Problem> problem = make_problem(mesh, request.metric, request.problem);
  result.active_cells = problem->num_active_cells();
  result.free_nodes = problem->num_free_nodes();
  Eigen::VectorXd x = problem->initial_point();
  result.summary = optimizer->minimize(*problem, x, request.options);
  mesh.points = problem->points_at(x.data());
  result.after = metrics::summarize(mesh);
  return result;
}

template OptimizeResult optimize(mesh::CellMesh<8>&, const OptimizeRequest&);
template OptimizeResult optimize(mesh::CellMesh<4>&, const OptimizeRequest&);

nlohmann::json to_json(const OptimizeResult& r, bool with_trace) {
  return {{"status", to_string(r.summary.status)},
          {"reason", r.summary.reason},
          {"optimizer", r.summary.optimizer},
          {"iterations", r.summary.iterations},
          {"evaluations", r.summary.evaluations},
          {"gradient_evaluations", r.summary.gradient_evaluations},
          {"seconds", r.summary.wall_seconds},
          {"cpu_seconds", r.summary.cpu_seconds},
          {"active_cells", r.active_cells},
          {"free_nodes", r.free_nodes},
          {"before", metrics::to_json(r.before)},
          {"after", metrics::to_json(r.after)},
          {"summary", to_json(r.summary, with_trace)}};
}

}  // namespace hexshape::optimizers
