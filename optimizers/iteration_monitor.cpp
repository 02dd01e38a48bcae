#include "optimizers/iteration_monitor.hpp"

#include <cmath>
#include <cstdio>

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

std::optional<Status> IterationMonitor::check_limits() const {
  if (options_.interrupt && options_.interrupt->load(std::memory_order_relaxed)) return Status::kInterrupted;
  if (elapsed() > options_.time_limit) return Status::kTimeLimit;
  if (options_.max_evaluations > 0 && problem_.evaluations() + summary_.evaluations >= options_.max_evaluations)
    return Status::kEvaluationLimit;
  return std::nullopt;
}

std::optional<Status> IterationMonitor::record(int iteration, const double* x, double objective, const double* g) {
  if (options_.on_iterate) options_.on_iterate(x);
  // The run's first row is the assessment of the start (the one optimize() reports as before).
  last_quality_ = have_initial_ ? problem_.quality(x) : problem_.assessed_quality(x);
  TraceRow row;
  row.iteration = iteration;
  row.objective = objective;
  row.max_gradient = std::numeric_limits<double>::quiet_NaN();
  if (g) {
    double m = 0.0;
    for (int i = 0; i < problem_.num_variables(); ++i) m = std::max(m, std::abs(g[i]));
    row.max_gradient = m;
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

  if (options_.stop_at_target && last_quality_.max_condition < problem_.target()) return Status::kTargetReached;
  if (g && row.max_gradient <= options_.gradient_tolerance) return Status::kConverged;
  if (options_.objective_tolerance > 0 && std::isfinite(previous_objective_) &&
      previous_objective_ - objective <= options_.objective_tolerance * (std::abs(objective) + 1e-300))
    return Status::kConverged;
  previous_objective_ = objective;
  if (iteration >= options_.max_iterations) return Status::kIterationLimit;
  return check_limits();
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
