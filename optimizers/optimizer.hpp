#pragma once
// The optimizer interface: an optimizer takes a Problem and a starting point, moves the free
// nodes, and returns a Summary (why it stopped, iterations, evaluations, time) with a trace of one
// row per iteration in the columns of the paper's Table III. No optimizer accepts a tangled
// iterate, except `laplace`, whose Summary then says so.
#include "optimizers/problem.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <atomic>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace hexshape::optimizers {

enum class Status {
  kTargetReached,     // worst element condition below p
  kLocalMinimum,      // no descent step along CG or steepest descent (paper, Section 4)
  kConverged,         // gradient or objective tolerance met
  kTimeLimit,         // the paper's q
  kIterationLimit,
  kEvaluationLimit,
  kInterrupted,       // SIGINT or the caller's flag
  kTangled,           // laplace only: the result has tangled elements
  kFailed,            // the method could not proceed (e.g. NLopt error); best feasible iterate kept
};
std::string to_string(Status s);

struct TraceRow {
  int iteration = 0;
  double objective = 0;         // F
  double max_gradient = 0;      // max |dF/dx_i| (NaN when the method does not compute it)
  double mean_condition = 0;    // mean element condition, by the problem's measure
  double max_condition = 0;     // max element condition, by the problem's measure
  double min_scaled_jacobian = 0;
  long evaluations = 0;
  long gradient_evaluations = 0;
  double seconds = 0;           // wall time since the start
};

struct OptimizerOptions {
  double time_limit = std::numeric_limits<double>::infinity();  // wall seconds (the paper's q)
  int max_iterations = 100000;
  long max_evaluations = 0;  // 0: no limit
  // Stop at a stationary point: max |dF/dx_i| <= gradient_tolerance.
  double gradient_tolerance = 0.0;
  // Stop when an iteration decreases F by less than this fraction of |F| + 1e-300.
  double objective_tolerance = 0.0;
  bool stop_at_target = true;  // stop as soon as the worst element condition is below p
  // With stop_at_target: past p, go on (to the optimizer's own convergence) while the work
  // spent, the problem's evaluations times its active cells (over all processes), is below this
  // many cell-evaluations; the first iterate below p once it is spent ends the run. A count of
  // evaluations, not seconds, so the result does not depend on timing or threads: a small mesh
  // converges, one whose evaluations to reach p already cost the budget stops at p as without
  // it. 0: stop at p (the paper's procedure). The fast preset sets it (presets.cpp).
  long target_budget = 0;
  // Stop (kConverged) when the worst element condition w has not come closer to its ideal, 1, by
  // this fraction of its excess (w - 1 below (1 - stall_tolerance) (w_best - 1)) in
  // stall_iterations accepted iterations (0: never). worst-cg's stages stop on it.
  int stall_iterations = 0;
  double stall_tolerance = 0.0;
  bool progress = false;       // one line per iteration on stderr (at most every 0.5 s)
  // For an optimizer that runs another in stages (worst-cg): where the stage starts within the
  // whole run, so progress lines count iterations and seconds from the run's start, and that the
  // stage's starting point (the previous stage's end) was printed already.
  int first_iteration = 0;
  double start_seconds = 0.0;
  bool start_printed = false;
  const std::atomic<bool>* interrupt = nullptr;
  // Called by IterationMonitor::record with every iterate it records (the starting point and
  // each accepted iterate), before the stopping tests; x has problem.num_variables() entries.
  // For observers such as tests that check that no accepted iterate is tangled; it must not
  // change the problem.
  std::function<void(const double* x)> on_iterate;
  // Optimizer-specific settings; each optimizer rejects keys it does not know.
  nlohmann::json settings = nlohmann::json::object();
};

struct Summary {
  std::string optimizer;
  Status status = Status::kFailed;
  std::string reason;
  int iterations = 0;
  long evaluations = 0;
  long gradient_evaluations = 0;
  double wall_seconds = 0;
  double cpu_seconds = 0;
  double initial_objective = 0;
  double final_objective = 0;
  IterateQuality initial, final;
  std::vector<TraceRow> trace;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::string name() const = 0;
  // x starts at the problem's initial point (feasible) and ends at the returned iterate.
  virtual Summary minimize(Problem& problem, Eigen::VectorXd& x, const OptimizerOptions& options) = 0;
};

nlohmann::json to_json(const IterateQuality& q);
nlohmann::json to_json(const TraceRow& row);
nlohmann::json to_json(const Summary& s, bool with_trace = true);
// CSV with a header: iteration,objective,max_gradient,mean_condition,max_condition,
// min_scaled_jacobian,evaluations,gradient_evaluations,seconds. Written atomically.
void write_trace_csv(const std::string& path, const std::vector<TraceRow>& trace);
std::string trace_csv(const std::vector<TraceRow>& trace);

}  // namespace hexshape::optimizers
