#include "optimizers/iteration_monitor.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace hexshape::optimizers {

IterationMonitor::IterationMonitor(Problem& problem, const OptimizerOptions& options, std::string optimizer)
    : problem_(problem), options_(options), start_(std::chrono::steady_clock::now()), cpu_start_(std::clock()) {
  summary_.optimizer = std::move(optimizer);
  summary_.evaluations = -problem.evaluations();
  summary_.gradient_evaluations = -problem.gradient_evaluations();
}

double IterationMonitor::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

namespace {

std::optional<Status> local_limits(bool interrupted, bool out_of_time, bool out_of_evaluations) {
  if (interrupted) return Status::kInterrupted;
  if (out_of_time) return Status::kTimeLimit;
  if (out_of_evaluations) return Status::kEvaluationLimit;
  return std::nullopt;
}

}  // namespace

std::optional<Status> IterationMonitor::check_limits() const {
  bool interrupted = options_.interrupt && options_.interrupt->load(std::memory_order_relaxed);
  bool out_of_time = elapsed() > options_.time_limit;
  const bool out_of_evaluations =
      options_.max_evaluations > 0 && problem_.evaluations() + summary_.evaluations >= options_.max_evaluations;
  const Reduction& reduce = problem_.reduction();
  if (reduce.distributed()) {
    // Clocks and signals differ between processes: they all stop when one of them would.
    double flags[2] = {interrupted ? 1.0 : 0.0, out_of_time ? 1.0 : 0.0};
    reduce.max(flags, 2);
    interrupted = flags[0] > 0.0;
    out_of_time = flags[1] > 0.0;
  }
  return local_limits(interrupted, out_of_time, out_of_evaluations);
}

bool IterationMonitor::within_target_budget(int iteration) const {
  if (options_.target_budget <= 0) return false;
  // Cell-evaluations spent: the problem's evaluations (all stages of a staged optimizer) times
  // its active cells; an optimizer that evaluates nothing (laplace) is held by its iterations.
  const long cells = std::max(1L, problem_.total_active_cells());
  const long allowed = options_.target_budget / cells;
  return problem_.evaluations() < allowed && iteration < allowed;
}

std::optional<Status> IterationMonitor::record(int iteration, const double* x, double objective, const double* g) {
  if (options_.on_iterate) options_.on_iterate(x);
  // The run's first row is the assessment of the start (the one optimize() reports as before).
  last_quality_ = have_initial_ ? problem_.quality(x) : problem_.assessed_quality(x);
  TraceRow row;
  row.iteration = iteration;
  row.objective = objective;
  row.max_gradient = std::numeric_limits<double>::quiet_NaN();
  // A process of a distributed problem may hold no variables (g null) while others do.
  const bool have_gradient = g != nullptr || problem_.reduction().distributed();
  if (have_gradient) {
    double m = 0.0;
    for (int i = 0; i < problem_.num_variables(); ++i) m = std::max(m, std::abs(g[i]));
    row.max_gradient = problem_.reduction().max_of(m);
  }
  row.mean_condition = last_quality_.mean_condition;
  row.max_condition = last_quality_.max_condition;
  row.min_scaled_jacobian = last_quality_.min_scaled_jacobian;
  row.evaluations = problem_.evaluations() + summary_.evaluations;
  row.gradient_evaluations = problem_.gradient_evaluations() + summary_.gradient_evaluations;
  row.seconds = elapsed();
  summary_.trace.push_back(row);
  summary_.iterations = iteration;
  if (!have_initial_) {
    summary_.initial = last_quality_;
    summary_.initial_objective = objective;
    have_initial_ = true;
  }
  const bool run_start = iteration == 0 && !options_.start_printed;
  if (options_.progress && (run_start || (iteration > 0 && row.seconds - last_progress_ >= 0.5))) {
    std::fprintf(stderr, "  iteration %6d  F %.6g  worst %.6g  min SJ %.4f  evaluations %ld  %.2f s\n",
                 options_.first_iteration + iteration, objective, row.max_condition, row.min_scaled_jacobian,
                 row.evaluations, options_.start_seconds + row.seconds);
    last_progress_ = row.seconds;
  }

  if (options_.stop_at_target && last_quality_.max_condition < problem_.target() && !within_target_budget(iteration))
    return Status::kTargetReached;
  if (have_gradient && row.max_gradient <= options_.gradient_tolerance) return Status::kConverged;
  if (options_.objective_tolerance > 0 && std::isfinite(previous_objective_) &&
      previous_objective_ - objective <= options_.objective_tolerance * (std::abs(objective) + 1e-300))
    return Status::kConverged;
  previous_objective_ = objective;
  if (options_.stall_iterations > 0) {
    const double w = last_quality_.max_condition;
    if (!(stall_best_ < std::numeric_limits<double>::infinity()) ||
        w - 1.0 < (1.0 - options_.stall_tolerance) * (stall_best_ - 1.0)) {
      stall_best_ = w;
      stall_since_ = iteration;
    } else if (iteration - stall_since_ >= options_.stall_iterations) {
      stalled_ = true;
      return Status::kConverged;
    }
  }
  if (iteration >= options_.max_iterations) return Status::kIterationLimit;
  return check_limits();
}

std::optional<Summary> IterationMonitor::start(const double* x, double objective, const double* gradient) {
  const std::optional<Status> stop = record(0, x, objective, gradient);
  if (problem_.total_variables() == 0)
    return finish(Status::kTargetReached, "no element above p: nothing to move", x, objective);
  if (stop) return finish(*stop, "", x, objective);
  return std::nullopt;
}

std::string IterationMonitor::describe(Status status) {
  switch (status) {
    case Status::kTargetReached: return "the worst element condition is below p";
    case Status::kLocalMinimum: return "no descent step along the search direction or steepest descent (local minimum)";
    case Status::kConverged: return "tolerance reached (stationary point)";
    case Status::kTimeLimit: return "time limit reached";
    case Status::kIterationLimit: return "iteration limit reached";
    case Status::kEvaluationLimit: return "evaluation limit reached";
    case Status::kInterrupted: return "interrupted";
    case Status::kTangled: return "the result has tangled elements";
    case Status::kFailed: return "the method failed";
  }
  return "";
}

Summary IterationMonitor::finish(Status status, std::string reason, const double* x, double objective) {
  Summary s = std::move(summary_);
  s.status = status;
  if (reason.empty() && stalled_ && status == Status::kConverged) {
    char why[160];
    std::snprintf(why, sizeof why, "the worst element condition stalled (its excess over 1 fell by less than %g in %d iterations)",
                  options_.stall_tolerance, options_.stall_iterations);
    reason = why;
  }
  s.reason = reason.empty() ? describe(status) : std::move(reason);
  s.final = problem_.assessed_quality(x);  // the assessment optimize() reports as after
  s.final_objective = objective;
  if (!have_initial_) {
    s.initial = s.final;
    s.initial_objective = objective;
  }
  s.evaluations += problem_.evaluations();
  s.gradient_evaluations += problem_.gradient_evaluations();
  s.wall_seconds = elapsed();
  s.cpu_seconds = static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC;
  return s;
}

}  // namespace hexshape::optimizers
