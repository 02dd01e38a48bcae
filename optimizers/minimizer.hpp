#pragma once
// One minimizer for every gradient method of hexshape, in the style of Ceres' gradient solver:
// Solve(options, objective, x, callback, &summary) runs
//
//   F, g at x; callback(iteration 0)
//   repeat: d = direction(g, memory); a0 = the direction's first step
//           a = line search along d from a0
//           a = 0: reset the direction and retry along steepest descent (when the direction asks
//                  for it); a = 0 again: stop (local minimum, or a stationary point to rounding)
//           x += a d; F, g at x; update the direction's memory; callback(iteration)
//
// until the callback returns a status (the IterationMonitor's target, tolerances, limits), F
// reaches its lower bound, the decrease stalls, or the iteration budget is spent. The Objective
// is +infinity where infeasible, so a line search that rejects such trials keeps every iterate
// feasible. The paper's CG (paper-cg), lbfgs, the untangling L-BFGS and the node patches' BFGS
// are configurations of it (see each one's source file).
#include "optimizers/direction.hpp"
#include "optimizers/line_search.hpp"
#include "optimizers/objective.hpp"
#include "optimizers/optimizer.hpp"

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <string>

namespace hexshape::optimizers {

struct MinimizerOptions {
  // Search direction: steepest descent, Polak-Ribiere CG, L-BFGS or dense BFGS.
  DirectionOptions direction;
  // Line search: feasible Armijo backtracking (the paper's get-alpha) or strong Wolfe.
  LineSearchOptions line_search;
  // The first trial step of directions without a natural scale (CG, steepest descent, a fresh
  // L-BFGS) moves the fastest variable by this length (hexshape: 0.1 typical edge).
  double initial_step_length = 0.1;
  // Accepted steps before stopping with kIterationLimit.
  int max_iterations = std::numeric_limits<int>::max();
  // Stop (kConverged) once F <= this: the objective's known minimum (0 for untangling).
  double value_lower_bound = -std::numeric_limits<double>::infinity();
  // Stop (kConverged) when a step lowers F by no more than this fraction of |F| (0: never).
  double relative_decrease = 0.0;
  // When neither search finds a step and the best decrease the line search's quadratic model
  // predicts along steepest descent is at most this fraction of 1 + |F|, no step can lower F
  // above its rounding: x is a stationary point (kConverged), not a local minimum where F is not
  // smooth (kLocalMinimum). 0: never.
  double stationary_decrease = 0.0;
  // Ask the callback's check_limits() after every rejected line-search trial.
  bool check_limits_in_line_search = false;

  bool IsValid(std::string* error) const;
};

// What the callback sees after each accepted step (and at the start, iteration 0).
struct IterationState {
  int iteration = 0;
  const Eigen::VectorXd& x;
  double value = 0;
  const Eigen::VectorXd& gradient;
  double previous_value = std::numeric_limits<double>::quiet_NaN();  // NaN at iteration 0
  double step = 0;                    // the accepted alpha (0 at iteration 0)
  const Eigen::VectorXd& direction;   // the d it was taken along
  int line_search_trials = 0;         // evaluations of this iteration's searches
};

class MinimizerCallback {
 public:
  virtual ~MinimizerCallback() = default;
  // The status to stop with, or none to go on.
  virtual std::optional<Status> operator()(const IterationState& state) = 0;
  // Tests that need no new iterate (time, interruption), for between line-search trials.
  virtual std::optional<Status> check_limits() { return std::nullopt; }
};

struct MinimizerSummary {
  Status status = Status::kFailed;
  std::string message;              // one line: why it stopped
  bool stopped_by_callback = false; // status came from the callback
  int iterations = 0;               // accepted steps
  long evaluations = 0;             // F only
  long gradient_evaluations = 0;    // F with gradient
  int restarts = 0;                 // retries along steepest descent
  double initial_value = 0, final_value = 0;
  double seconds = 0;
  std::string direction, line_search;

  std::string BriefReport() const;  // one line
  std::string FullReport() const;   // a few lines
};

// x: the starting point (num_variables() entries; F finite there), on return the last
// accepted iterate. callback may be null.
void Solve(const MinimizerOptions& options, Objective& objective, Eigen::VectorXd& x, MinimizerCallback* callback,
           MinimizerSummary* summary);

}  // namespace hexshape::optimizers
