#pragma once
// What every optimizer does around its iterations: the clock, the trace row with the mesh's
// quality at each iterate, progress on stderr, and the common stopping tests (target p, time
// limit q, iteration and evaluation limits, interruption, tolerances).
#include "optimizers/optimizer.hpp"

#include <chrono>
#include <ctime>
#include <limits>
#include <optional>

namespace hexshape::optimizers {

class IterationMonitor {
 public:
  IterationMonitor(Problem& problem, const OptimizerOptions& options, std::string optimizer);

  // Records iteration `iteration` at x (g may be null). Returns the status to stop with when a
  // stopping test holds after this iteration.
  std::optional<Status> record(int iteration, const double* x, double objective, const double* gradient);
  // The run's first row, iteration 0 at the start x. Returns the run's Summary when it ends there:
  // the problem has nothing to move (no variables on any process), or a stopping test holds.
  std::optional<Summary> start(const double* x, double objective, const double* gradient);
  // The tests that need no new iterate (time, interruption, evaluations); cheap, for inner loops.
  std::optional<Status> check_limits() const;

  // Final summary at x (computes the final quality).
  Summary finish(Status status, std::string reason, const double* x, double objective);

  double elapsed() const;
  const IterateQuality& last_quality() const { return last_quality_; }
  const OptimizerOptions& options() const { return options_; }
  static std::string describe(Status status);
  // Whether a run whose iterate is below p goes on (OptimizerOptions::target_budget).
  bool within_target_budget(int iteration) const;

 private:
  Problem& problem_;
  const OptimizerOptions& options_;
  Summary summary_;
  std::chrono::steady_clock::time_point start_;
  std::clock_t cpu_start_;
  double last_progress_ = 0.0;
  double previous_objective_ = std::numeric_limits<double>::quiet_NaN();
  IterateQuality last_quality_;
  bool have_initial_ = false;
  // The stall test: the lowest worst condition so far (by the tolerance) and its iteration.
  double stall_best_ = std::numeric_limits<double>::infinity();
  int stall_since_ = 0;
  bool stalled_ = false;
};

}  // namespace hexshape::optimizers
