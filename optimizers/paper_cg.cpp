// paper-cg: the optimization procedure of the paper's Section 4 (Fig. 4).
//   - Polak-Ribiere conjugate gradient: beta = g1.(g1 - g0) / g0.g0, d = -g1 + beta d
//     (a direction that is not a descent direction is replaced by -g1, as any PR code must);
//   - get-alpha: a line search that rejects tangled trial points and returns a step that
//     significantly reduces F (feasible_line_search.hpp);
//   - alpha = 0: retry along steepest descent; alpha = 0 again: stop at a local minimum;
//   - stop when the worst element condition is below p, or the time limit q is exceeded.
// Floor and culling live in the Problem. The initial step of each line search follows Nocedal
// and Wright (3.60): alpha0 = alpha_prev (g_prev.d_prev) / (g.d), the first one moves the
// fastest node by `initial_step` of the typical edge length.
#include "optimizers/feasible_line_search.hpp"
#include "optimizers/iteration_monitor.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"

#include <cmath>

namespace hexshape::optimizers {
namespace {

class PaperCg final : public Optimizer {
 public:
  std::string name() const override { return "paper-cg"; }

  Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) override {
    const PaperCgSettings settings = PaperCgSettings::parse(options.settings);
    LineSearchOptions ls;
    ls.armijo = settings.armijo;
    ls.max_trials = settings.max_line_search;
    const double initial_step = settings.initial_step;

    IterationMonitor monitor(problem, options, name());
    const int n = problem.num_variables();
    Eigen::VectorXd g(n), g_new(n), d(n), trial(n);
    double f = problem.value_and_gradient(x.data(), g.data());
    if (n == 0) {
      monitor.record(0, x.data(), f, g.data());
      return monitor.finish(Status::kTargetReached, "no element above p: nothing to move", x.data(), f);
    }
    if (auto stop = monitor.record(0, x.data(), f, g.data())) return monitor.finish(*stop, "", x.data(), f);

    d = -g;
    double previous_alpha = 0.0, previous_slope = 0.0;
    for (int iteration = 1;; ++iteration) {
      const double slope = g.dot(d);
      double alpha0 = previous_alpha > 0.0 ? previous_alpha * previous_slope / slope : 0.0;
      const double first = initial_step * problem.typical_edge() / (d.cwiseAbs().maxCoeff() + 1e-300);
      if (!(alpha0 > 0.0) || !std::isfinite(alpha0)) alpha0 = first;
      alpha0 = std::min(alpha0, 10.0 * first);

      LineSearchResult step = feasible_line_search(problem, x, f, g, d, alpha0, ls, trial);
      if (step.alpha == 0.0) {
        d = -g;
        const double sd0 = initial_step * problem.typical_edge() / (d.cwiseAbs().maxCoeff() + 1e-300);
        step = feasible_line_search(problem, x, f, g, d, sd0, ls, trial);
        if (step.alpha == 0.0) return monitor.finish(Status::kLocalMinimum, "", x.data(), f);
      }
      previous_alpha = step.alpha;
      previous_slope = g.dot(d);
      x = trial;
      f = problem.value_and_gradient(x.data(), g_new.data());
      const double beta = g_new.dot(g_new - g) / g.dot(g);
      d = -g_new + (std::isfinite(beta) ? beta : 0.0) * d;
      if (!(g_new.dot(d) < 0.0)) d = -g_new;
      g.swap(g_new);
      if (auto stop = monitor.record(iteration, x.data(), f, g.data())) return monitor.finish(*stop, "", x.data(), f);
    }
  }
};

}  // namespace

std::unique_ptr<Optimizer> make_paper_cg(const std::string&) { return std::make_unique<PaperCg>(); }

}  // namespace hexshape::optimizers
