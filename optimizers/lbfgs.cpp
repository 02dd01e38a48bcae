// lbfgs: limited-memory BFGS (Nocedal and Wright, Algorithm 7.4, two-loop recursion) on the
// Problem, as a configuration of the minimizer (minimizer.hpp) with a line search that keeps
// every iterate untangled. Cheap iterations: the unit step is tried first and, when it is
// accepted (the usual case), the gradient computed with the trial is reused, so a typical
// iteration costs one evaluation with gradient.
//   - Trial points with a tangled element (F = +infinity) are rejected and the step shortened;
//   - Armijo sufficient decrease F(x + a d) <= F(x) + c1 a g.d; backtracking by safeguarded
//     quadratic interpolation, no extrapolation; the time and evaluation limits are checked
//     between trials;
//   - a curvature pair (s, y) is stored only when s.y > 0, so the inverse Hessian estimate stays
//     positive definite without a Wolfe line search;
//   - no descent step: drop the memory and retry along steepest descent; none there either:
//     stop at a local minimum (as the paper's procedure does).
#include "optimizers/problem_minimizer.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

namespace hexshape::optimizers {
namespace {

class Lbfgs final : public Optimizer {
 public:
  std::string name() const override { return "lbfgs"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const LbfgsSettings settings = LbfgsSettings::parse(options.settings);
    MinimizerOptions minimizer;
    minimizer.direction.type = DirectionType::kLbfgs;
    minimizer.direction.memory = settings.memory;
    minimizer.line_search.type = LineSearchType::kFeasibleArmijo;
    minimizer.line_search.armijo = settings.armijo;
    minimizer.line_search.max_trials = settings.max_line_search;
    minimizer.line_search.max_extrapolations = 0;
    minimizer.line_search.gradient_at_trials = true;
    minimizer.initial_step_length = settings.initial_step * problem.typical_edge();
    minimizer.check_limits_in_line_search = true;
    minimizer.stationary_decrease = kRoundingDecrease;
    return minimize_problem(problem, x, options, minimizer, name());
  }
};

}  // namespace

std::unique_ptr<Optimizer> make_lbfgs(const std::string&) { return std::make_unique<Lbfgs>(); }

}  // namespace hexshape::optimizers
