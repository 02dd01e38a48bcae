#pragma once
// Search directions of the minimizer (minimizer.hpp), each from the gradient g at the current
// iterate and what the direction remembers of earlier ones:
//   steepest-descent  d = -g
//   polak-ribiere     d = -g + beta d_prev, beta = g.(g - g_prev) / g_prev.g_prev (the paper's
//                     Section 4); replaced by -g when it is not a descent direction
//   lbfgs             d = -H g by the two-loop recursion over the last `memory` pairs
//                     (s, y) = (x - x_prev, g - g_prev), H0 = (s.y / y.y) I (Nocedal and Wright,
//                     Alg. 7.4); a pair is kept only when s.y > max(1e-300, curvature_ratio |s| |y|)
//                     and the line search met its curvature test, so H stays positive definite
//   dense-bfgs        d = -H g with the full inverse Hessian estimate H, updated by BFGS
//                     (N&W (6.17)), H0 = (s.y / y.y) I at the first update; a fresh H gives -g.
//                     For a handful of variables (the node patches of the experiments); d is
//                     shortened to max_step when fresh or longer.
// Each direction also proposes the first trial step of its line search.
#include "optimizers/objective.hpp"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>

namespace hexshape::optimizers {

enum class DirectionType { kSteepestDescent, kPolakRibiere, kLbfgs, kDenseBfgs };
std::string to_string(DirectionType t);

struct DirectionOptions {
  DirectionType type = DirectionType::kPolakRibiere;
  // lbfgs: curvature pairs kept.
  int memory = 8;
  // lbfgs: a pair is kept when s.y exceeds this multiple of |s| |y| (0: any s.y > 0).
  double curvature_ratio = 0.0;
  // dense-bfgs: longest step of a fresh or too long direction (2-norm).
  double max_step = std::numeric_limits<double>::infinity();

  bool IsValid(std::string* error) const;
};

// What the first trial step may use: the previous accepted step and its slope g_prev.d_prev,
// and `scaled`, the step that moves the fastest variable by the minimizer's initial step length.
struct StepHistory {
  double previous_alpha = 0;  // 0 before the first step
  double previous_slope = 0;
};

class Direction {
 public:
  virtual ~Direction() = default;
  // d from g; on entry d holds the previous direction (unspecified before the first) and
  // g_prev the previous gradient.
  virtual void compute(const Eigen::VectorXd& g, const Eigen::VectorXd& g_prev, Eigen::VectorXd& d) = 0;
  // After a failed search along the last d: try again along steepest descent from a fresh
  // state (false when the last d already was that, or there is nothing else to try).
  virtual bool retry_along_steepest_descent() const = 0;
  // Forget everything: the next d is steepest descent.
  virtual void reset() = 0;
  // After an accepted step from x_prev to x; curvature_met: the line search's curvature test.
  virtual void update(const Eigen::VectorXd& x_prev, const Eigen::VectorXd& x, const Eigen::VectorXd& g_prev,
                      const Eigen::VectorXd& g, bool curvature_met) = 0;
  // First trial step along d (slope = g.d), given the scaled step and the history.
  virtual double initial_step(double slope, double scaled, const StepHistory& history) const = 0;
};

// n: number of variables (the memory of lbfgs and dense-bfgs is allocated here, once). The dot
// products go through `reduce` (objective.hpp), so a distributed objective gets global ones.
std::unique_ptr<Direction> make_direction(const DirectionOptions& options, int n,
                                          const Reduction& reduce = Reduction::local());

}  // namespace hexshape::optimizers
