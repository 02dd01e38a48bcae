#pragma once
// Limited-memory BFGS (Nocedal and Wright, Numerical Optimization, Alg. 7.4 and 7.5) for the
// untangling objectives, which are finite on tangled meshes, so no feasibility test is needed.
// The line search looks for a step that meets the strong Wolfe conditions (Alg. 3.5/3.6, with
// safeguarded quadratic interpolation in the zoom); when the curvature test cannot be met within
// the trial budget (Knupp's q = 1 function has kinks) it takes the best step that decreases F
// enough (Armijo) and skips the quasi-Newton update for that step.
#include "optimizers/untangle_problem.hpp"

#include <Eigen/Core>

#include <functional>

namespace hexshape::optimizers {

struct LbfgsOptions {
  int max_iterations = 100;
  int memory = 8;
  // Converged when an iteration decreases F by no more than this fraction of |F|, or F = 0.
  double relative_decrease = 1e-10;
  // The first step moves the fastest node by this many typical edges.
  double first_step = 0.1;
  int max_line_search = 30;
};

enum class LbfgsStop { kCallback, kConverged, kNoDescent, kIterationLimit };

struct LbfgsResult {
  LbfgsStop stop = LbfgsStop::kIterationLimit;
  int iterations = 0;
  double objective = 0;
};

// Called after each accepted iteration with (iteration, x, F); returning true stops the run.
using LbfgsCallback = std::function<bool(int, const Eigen::VectorXd&, double)>;

LbfgsResult minimize_lbfgs(UntangleProblem& problem, Eigen::VectorXd& x, const LbfgsOptions& options,
                           const LbfgsCallback& after_iteration);

}  // namespace hexshape::optimizers
