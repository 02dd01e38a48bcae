// The untangling stage under optimizer names, so that it is listed and chosen like any
// optimizer: "untangle" (the request's method), "untangle-knupp", "untangle-regularized".
// optimize() sees an UntangleOptimizer and runs the untangling stage alone on the mesh.
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/untangle.hpp"

namespace hexshape::optimizers {

Summary UntangleOptimizer::minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) {
  IterationMonitor monitor(problem, options, name_);
  const double f = problem.value(x.data());
  monitor.record(0, x.data(), f, nullptr);
  return monitor.finish(Status::kConverged, "the mesh is untangled: nothing to untangle", x.data(), f);
}

// The registry's factory for the three names; each name stands for its method.
std::unique_ptr<Optimizer> make_untangle(const std::string& name) {
  std::optional<UntangleMethod> method;
  if (name != "untangle") method = parse_untangle_method(name.substr(std::string("untangle-").size()));
  return std::make_unique<UntangleOptimizer>(name, method);
}

}  // namespace hexshape::optimizers
