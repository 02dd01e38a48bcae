#pragma once
// The paper's "get-alpha" (Section 4): a backtracking line search along a descent direction d
// that rejects every trial point with a tangled element (F = +infinity there) and accepts a step
// that reduces F significantly (Armijo: F(x + a d) <= F(x) + c1 a g.d). Safeguarded quadratic
// interpolation picks the next trial; a first trial that is accepted is extrapolated (doubled)
// while F keeps decreasing. Returns a = 0 when no such step exists above the resolution of x.
#include "optimizers/problem.hpp"

#include <Eigen/Core>

namespace hexshape::optimizers {

struct LineSearchOptions {
  double armijo = 1e-4;
  int max_trials = 50;
  int max_extrapolations = 8;
};

struct LineSearchResult {
  double alpha = 0;      // 0: no acceptable step
  double objective = 0;  // F at x + alpha d (F(x) when alpha = 0)
  int trials = 0;
};

// `trial` is scratch space of the problem's size; on success it holds x + alpha d.
LineSearchResult feasible_line_search(Problem& problem, const Eigen::VectorXd& x, double objective,
                                      const Eigen::VectorXd& gradient, const Eigen::VectorXd& direction,
                                      double initial_alpha, const LineSearchOptions& options,
                                      Eigen::VectorXd& trial);

}  // namespace hexshape::optimizers
