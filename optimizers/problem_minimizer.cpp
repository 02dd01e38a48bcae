#include "optimizers/problem_minimizer.hpp"

#include "optimizers/iteration_monitor.hpp"

namespace hexshape::optimizers {
namespace {

class MonitorCallback final : public MinimizerCallback {
 public:
  explicit MonitorCallback(IterationMonitor& monitor) : monitor_(monitor) {}
  std::optional<Status> operator()(const IterationState& s) override {
    return monitor_.record(s.iteration, s.x.data(), s.value, s.gradient.data());
  }
  std::optional<Status> check_limits() override { return monitor_.check_limits(); }

 private:
  IterationMonitor& monitor_;
};

}  // namespace

Summary minimize_problem(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options,
                         const MinimizerOptions& minimizer, const std::string& optimizer) {
  ProblemObjective objective(problem);
  return minimize_problem(problem, objective, x, options, minimizer, optimizer);
}

Summary minimize_problem(Problem& problem, Objective& objective, Eigen::VectorXd& x, const OptimizerOptions& options,
                         const MinimizerOptions& minimizer, const std::string& optimizer) {
  IterationMonitor monitor(problem, options, optimizer);
  if (problem.total_variables() == 0) {
    Eigen::VectorXd g(0);
    const double f = objective.value_and_gradient(x.data(), g.data());
    return *monitor.start(x.data(), f, g.data());
  }
  MonitorCallback callback(monitor);
  MinimizerSummary summary;
  Solve(minimizer, objective, x, &callback, &summary);
  // The monitor words the statuses the callback gave; the minimizer its own.
  return monitor.finish(summary.status, summary.stopped_by_callback ? "" : summary.message, x.data(),
                        summary.final_value);
}

}  // namespace hexshape::optimizers
