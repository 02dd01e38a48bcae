#pragma once
// Line searches of the minimizer (minimizer.hpp): given x, F(x), g = dF/dx and a descent
// direction d (g.d < 0), find a step a > 0 along d that lowers F enough.
//
//   feasible-armijo  the paper's "get-alpha" (Section 4): backtracking that rejects every trial
//                    with F = +infinity (a tangled element) and accepts sufficient decrease,
//                    F(x + a d) <= F(x) + c1 a g.d (Armijo). The next trial after a finite
//                    rejection minimizes the quadratic through F(0), F'(0) and F(a), kept within
//                    [0.1 a, 0.5 a] (or is a / 2 without interpolation); after an infeasible one
//                    it is `infeasible_factor` a. A first trial that is accepted is doubled while
//                    F keeps decreasing (extrapolation).
//                    With `model_step` (not the paper's; worst-cg's option) the search is instead
//                    built to need one F and one F + gradient per iteration: value-only trials
//                    until one is finite, then the step goes to the minimizer of the quadratic
//                    through F(0), F'(0) and F(a) (a value-only trial at 4 a first while that
//                    minimizer lies beyond 4 a), and that step is evaluated with its gradient, so
//                    the accepted point needs no second evaluation. After a rejected model step
//                    the searches are the paper's until the model predicts their step again
//                    (a factor 2); see search_model in the source.
//   strong-wolfe     Nocedal and Wright, Numerical Optimization, Alg. 3.5 / 3.6: bracketing with
//                    doubling, then a zoom with safeguarded quadratic interpolation, until
//                    F(x + a d) <= F(x) + c1 a g.d and |g(x + a d).d| <= c2 |g.d|. For objectives
//                    that are finite everywhere (the untangling functions). When the curvature
//                    test is not met within the trial budget (kinks), the best Armijo point seen
//                    is returned with curvature_met = false.
#include "optimizers/objective.hpp"

#include <Eigen/Core>

#include <functional>
#include <limits>
#include <memory>
#include <string>

namespace hexshape::optimizers {

enum class LineSearchType { kFeasibleArmijo, kStrongWolfe };
std::string to_string(LineSearchType t);

struct LineSearchOptions {
  LineSearchType type = LineSearchType::kFeasibleArmijo;
  // Sufficient decrease constant c1 of the Armijo condition.
  double armijo = 1e-4;
  // Curvature constant c2 of the strong Wolfe condition (strong-wolfe only).
  double curvature = 0.9;
  // Trials per search (feasible-armijo: backtracking trials, its extrapolation not counted).
  int max_trials = 50;
  // feasible-armijo: doublings of an at-once accepted first trial (0: none).
  int max_extrapolations = 8;
  // feasible-armijo: backtrack by safeguarded quadratic interpolation (false: halve).
  bool interpolate = true;
  // feasible-armijo: factor applied to the step after an infeasible trial.
  double infeasible_factor = 0.25;
  // feasible-armijo: evaluate the gradient at every trial, so that the accepted point's
  // gradient comes with it (false: F only; the minimizer evaluates the gradient once after).
  bool gradient_at_trials = false;
  // feasible-armijo: give up once the step is below the resolution of x (x + a d == x to
  // rounding); false: only the trial budget ends the search.
  bool stop_at_resolution = true;
  // feasible-armijo: the model step above instead of the paper's doubling (false: the paper's).
  bool model_step = false;

  bool IsValid(std::string* error) const;
};

struct LineSearchResult {
  double alpha = 0;           // 0: no acceptable step
  double value = 0;           // F at x + alpha d (F(x) when alpha = 0)
  int trials = 0;             // objective evaluations
  bool has_gradient = false;  // the gradient at x + alpha d is in the workspace
  bool curvature_met = true;  // strong-wolfe: the curvature condition holds (armijo: true)
  bool aborted = false;       // the abort test held between trials
  // feasible-armijo: the largest decrease the quadratic through F(0), F'(0) and the first
  // finite rejected trial F(a) predicts, slope^2 a^2 / (4 (F(a) - F(0) - slope a)); +infinity
  // when there was no such trial or the quadratic has no minimum.
  double model_decrease = std::numeric_limits<double>::infinity();
};

// Scratch space of the objective's size, owned by the minimizer: on success `trial` holds
// x + alpha d and, when has_gradient, `trial_gradient` its gradient.
struct LineSearchWorkspace {
  Eigen::VectorXd trial, trial_gradient, best, best_gradient;
};

class LineSearch {
 public:
  virtual ~LineSearch() = default;
  // Sizes the workspace vectors this search uses (once, before the first search).
  virtual void reserve(LineSearchWorkspace& work, int n) const = 0;
  // `abort` (may be empty) is asked after each rejected trial; true ends the search at once.
  virtual LineSearchResult search(Objective& objective, const Eigen::VectorXd& x, double value,
                                  const Eigen::VectorXd& gradient, const Eigen::VectorXd& direction,
                                  double initial_alpha, LineSearchWorkspace& work,
                                  const std::function<bool()>& abort) = 0;
};

std::unique_ptr<LineSearch> make_line_search(const LineSearchOptions& options);

}  // namespace hexshape::optimizers
