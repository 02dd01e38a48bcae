#include "optimizers/feasible_line_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexshape::optimizers {

LineSearchResult feasible_line_search(Problem& problem, const Eigen::VectorXd& x, double objective,
                                      const Eigen::VectorXd& gradient, const Eigen::VectorXd& direction,
                                      double initial_alpha, const LineSearchOptions& options,
                                      Eigen::VectorXd& trial) {
  LineSearchResult result;
  result.objective = objective;
  const double slope = gradient.dot(direction);
  if (!(slope < 0.0) || !(initial_alpha > 0.0)) return result;
  // Below this step the trial point equals x to rounding.
  const double resolution =
      1e-15 * (x.cwiseAbs().maxCoeff() + 1e-300) / (direction.cwiseAbs().maxCoeff() + 1e-300);

  double alpha = initial_alpha;
  for (int t = 0; t < options.max_trials && alpha > resolution; ++t) {
    trial = x + alpha * direction;
    const double f = problem.value(trial.data());
    ++result.trials;
    if (f < std::numeric_limits<double>::infinity() && f <= objective + options.armijo * alpha * slope) {
      result.alpha = alpha;
      result.objective = f;
      if (t == 0) {
        // Accepted at once: the step may be too short; extend while F keeps going down.
        for (int e = 0; e < options.max_extrapolations; ++e) {
          const double longer = 2.0 * result.alpha;
          trial = x + longer * direction;
          const double f2 = problem.value(trial.data());
          ++result.trials;
          if (!(f2 < result.objective)) break;
          result.alpha = longer;
          result.objective = f2;
        }
      }
      trial = x + result.alpha * direction;
      return result;
    }
    double next;
    if (f < std::numeric_limits<double>::infinity()) {
      // Minimizer of the quadratic through F(0), F'(0) and F(alpha), kept within [0.1, 0.5] alpha.
      const double curvature = f - objective - slope * alpha;
      next = curvature > 0 ? -slope * alpha * alpha / (2.0 * curvature) : 0.5 * alpha;
      next = std::clamp(next, 0.1 * alpha, 0.5 * alpha);
    } else {
      next = 0.25 * alpha;  // tangled: back off quickly
    }
    alpha = next;
  }
  result.alpha = 0.0;
  result.objective = objective;
  return result;
}

}  // namespace hexshape::optimizers
