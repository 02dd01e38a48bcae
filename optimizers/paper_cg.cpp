// paper-cg: the optimization procedure of the paper's Section 4 (Fig. 4), as a configuration of
// the minimizer (minimizer.hpp):
//   - Polak-Ribiere conjugate gradient: beta = g1.(g1 - g0) / g0.g0, d = -g1 + beta d
//     (a direction that is not a descent direction is replaced by -g1, as any PR code must);
//   - get-alpha: the feasible Armijo line search, which rejects tangled trial points and returns
//     a step that significantly reduces F (line_search.hpp);
//   - alpha = 0: retry along steepest descent; alpha = 0 again: stop at a local minimum (or at a
//     stationary point, when the best decrease the line search predicts there is rounding);
//   - stop when the worst element condition is below p, or the time limit q is exceeded.
// Floor and culling live in the Problem. The initial step of each line search follows Nocedal
// and Wright (3.60): alpha0 = alpha_prev (g_prev.d_prev) / (g.d), the first one moves the
// fastest node by `initial_step` of the typical edge length.
#include "optimizers/problem_minimizer.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

namespace hexshape::optimizers {
namespace {

class PaperCg final : public Optimizer {
 public:
  std::string name() const override { return "paper-cg"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    return minimize_problem(problem, x, options, paper_cg_minimizer(PaperCgSettings::parse(options.settings), problem),
                            name());
  }
};

}  // namespace

MinimizerOptions paper_cg_minimizer(const PaperCgSettings& settings, const Problem& problem) {
  MinimizerOptions minimizer;
  minimizer.direction.type = DirectionType::kPolakRibiere;
  minimizer.line_search.type = LineSearchType::kFeasibleArmijo;
  minimizer.line_search.armijo = settings.armijo;
  minimizer.line_search.max_trials = settings.max_line_search;
  minimizer.initial_step_length = settings.initial_step * problem.typical_edge();
  minimizer.stationary_decrease = kRoundingDecrease;
  return minimizer;
}

std::unique_ptr<Optimizer> make_paper_cg(const std::string&) { return std::make_unique<PaperCg>(); }

}  // namespace hexshape::optimizers
