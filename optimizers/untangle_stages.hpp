#pragma once
// Internal to untangle(): what the two methods share while they run (the clock, the iteration
// budget, interruption, the best iterate so far) and the two methods themselves.
#include "optimizers/untangle.hpp"
#include "optimizers/untangle_problem.hpp"

#include <Eigen/Core>

#include <functional>

#include <chrono>
#include <optional>

namespace hexshape::optimizers {

class UntangleRun {
 public:
  UntangleRun(UntangleProblem& problem, const UntangleOptions& options, const Eigen::VectorXd& start);

  UntangleProblem& problem() { return problem_; }
  const UntangleOptions& options() const { return options_; }

  // After each L-BFGS iteration: counts it, checks the corners, keeps the best iterate (fewest
  // tangled cells, then the largest smallest determinant).
  CornerCheck observe(const Eigen::VectorXd& x);
  // Interruption, time limit, iteration budget.
  std::optional<Status> limit() const;
  int remaining_iterations() const { return options_.max_iterations - iterations_; }
  int iterations() const { return iterations_; }
  double elapsed() const;
  const Eigen::VectorXd& best() const { return best_; }
  const CornerCheck& best_check() const { return best_check_; }
  // One progress line on stderr when options.progress (at most every 0.5 s unless `force`).
  void progress(const std::string& method, const CornerCheck& check, double objective, bool force);

 private:
  UntangleProblem& problem_;
  const UntangleOptions& options_;
  std::chrono::steady_clock::time_point start_;
  int iterations_ = 0;
  double last_progress_ = -1.0;
  Eigen::VectorXd best_;
  CornerCheck best_check_;
};

// One method's record: the run's counts when the method began; finish() is its Summary
// (iterations, evaluations and seconds since then, the status, final.tangled: the cells left).
class StageRecorder {
 public:
  StageRecorder(UntangleRun& run, std::string method);
  Summary finish(Status status, const CornerCheck& check) const;

 private:
  UntangleRun& run_;
  std::string method_;
  double start_;
  long evaluations0_;
  int iterations0_;
};

// The untangling configuration of the minimizer (minimizer.hpp): L-BFGS (memory 8, a pair kept
// when the strong Wolfe conditions hold and s.y > 1e-12 |s| |y|) with the strong Wolfe line
// search (c1 = 1e-4, c2 = 0.9, 30 trials), the first step moving the fastest node by 0.1 typical
// edge; no feasibility test, since the untangling objectives are finite on tangled meshes. Stops
// after max_iterations, once F = 0, when an iteration lowers F by no more than
// relative_decrease |F|, or when after_iteration(x, F) returns true. Returns the final F.
using UntangleIterationTest = std::function<bool(const Eigen::VectorXd& x, double objective)>;
double minimize_untangling(UntangleProblem& problem, Eigen::VectorXd& x, int max_iterations, double relative_decrease,
                           const UntangleIterationTest& after_iteration);

// Both return with x at the method's last iterate and status kConverged when it has no tangled
// cell, kFailed when the method gave up (stalled), or the limit that stopped it.
Summary run_knupp(UntangleRun& run, Eigen::VectorXd& x, const nlohmann::json& settings);
Summary run_regularized(UntangleRun& run, Eigen::VectorXd& x, const nlohmann::json& settings);

}  // namespace hexshape::optimizers
