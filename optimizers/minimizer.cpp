#include "optimizers/minimizer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Counts the evaluations into the summary.
class CountingObjective final : public Objective {
 public:
  CountingObjective(Objective& inner, MinimizerSummary& summary) : inner_(inner), summary_(summary) {}
  int num_variables() const override { return inner_.num_variables(); }
  double value(const double* x) override {
    ++summary_.evaluations;
    return inner_.value(x);
  }
  double value_and_gradient(const double* x, double* g) override {
    ++summary_.gradient_evaluations;
    return inner_.value_and_gradient(x, g);
  }
  const Reduction& reduction() const override { return inner_.reduction(); }

 private:
  Objective& inner_;
  MinimizerSummary& summary_;
};

std::string format(const char* pattern, auto... values) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, pattern, values...);
  return buffer;
}

}  // namespace

bool MinimizerOptions::IsValid(std::string* error) const {
  if (!direction.IsValid(error) || !line_search.IsValid(error)) return false;
  auto fail = [&](const std::string& why) {
    if (error) *error = "minimizer: " + why;
    return false;
  };
  if (!(initial_step_length > 0.0 && std::isfinite(initial_step_length))) return fail("initial_step_length must be > 0");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(relative_decrease >= 0.0)) return fail("relative_decrease must be >= 0");
  if (!(stationary_decrease >= 0.0)) return fail("stationary_decrease must be >= 0");
  return true;
}

std::string MinimizerSummary::BriefReport() const {
  return format("%s + %s: %s after %d iterations (F %.6g -> %.6g, %ld + %ld evaluations, %.3f s)", direction.c_str(),
                line_search.c_str(), to_string(status).c_str(), iterations, initial_value, final_value, evaluations,
                gradient_evaluations, seconds);
}

std::string MinimizerSummary::FullReport() const {
  return format(
      "Minimizer summary\n"
      "  direction            %s\n"
      "  line search          %s\n"
      "  status               %s (%s)\n"
      "  iterations           %d (%d restarts along steepest descent)\n"
      "  F                    %.10g -> %.10g\n"
      "  evaluations          %ld of F, %ld of F with gradient\n"
      "  time                 %.3f s\n",
      direction.c_str(), line_search.c_str(), to_string(status).c_str(), message.c_str(), iterations, restarts,
      initial_value, final_value, evaluations, gradient_evaluations, seconds);
}

void Solve(const MinimizerOptions& options, Objective& objective, Eigen::VectorXd& x, MinimizerCallback* callback,
           MinimizerSummary* summary_out) {
  const auto start = std::chrono::steady_clock::now();
  MinimizerSummary summary;
  summary.direction = to_string(options.direction.type);
  summary.line_search = to_string(options.line_search.type);
  auto done = [&](Status status, std::string message, bool by_callback, double f) {
    summary.status = status;
    summary.message = std::move(message);
    summary.stopped_by_callback = by_callback;
    summary.final_value = f;
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    *summary_out = std::move(summary);
  };
  std::string invalid;
  if (!options.IsValid(&invalid)) return done(Status::kFailed, invalid, false, summary.initial_value);

  CountingObjective counted(objective, summary);
  const int n = objective.num_variables();
  if (x.size() != n) return done(Status::kFailed, "the starting point has the wrong number of variables", false, 0.0);
  Eigen::VectorXd g(n), g_prev(n), d(n);
  double f = counted.value_and_gradient(x.data(), g.data());
  summary.initial_value = f;
  if (!(f < kInf)) return done(Status::kFailed, "the starting point is infeasible", false, f);
  if (callback)
    if (auto stop = (*callback)(IterationState{0, x, f, g, std::numeric_limits<double>::quiet_NaN(), 0.0, d, 0}))
      return done(*stop, "", true, f);
  if (f <= options.value_lower_bound) return done(Status::kConverged, "F is at its lower bound", false, f);

  const Reduction& reduce = objective.reduction();
  const auto direction = make_direction(options.direction, n, reduce);
  const auto line_search = make_line_search(options.line_search);
  LineSearchWorkspace work;
  line_search->reserve(work, n);
  std::optional<Status> limit;
  std::function<bool()> abort;
  if (options.check_limits_in_line_search && callback)
    abort = [&] {
      limit = callback->check_limits();
      return limit.has_value();
    };
  // Neither search found a step; `last` was along steepest descent.
  auto no_step = [&](const LineSearchResult& last) {
    if (options.stationary_decrease > 0.0 && last.model_decrease <= options.stationary_decrease * (1.0 + std::abs(f)))
      return done(Status::kConverged,
                  format("no step lowers F: the best decrease along steepest descent, %.2g, is at the rounding of F "
                         "(stationary point)",
                         last.model_decrease),
                  false, f);
    done(Status::kLocalMinimum, "no descent step along the search direction or steepest descent (local minimum)", false,
         f);
  };
  StepHistory history;

  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    direction->compute(g, g_prev, d);
    double slope = reduce.dot(g, d);
    // Every direction falls back to -g, so a non-descent d means g = 0.
    if (!(slope < 0.0)) return done(Status::kConverged, "zero gradient (stationary point)", false, f);
    double scaled = options.initial_step_length / (reduce.max_abs(d) + 1e-300);
    // The model step's trial gradient goes into g_prev's storage, dead until the step is taken
    // (the direction is made): one vector of n less (24 MB at 100^3).
    if (options.line_search.model_step) work.trial_gradient.swap(g_prev);
    LineSearchResult step =
        line_search->search(counted, x, f, g, d, direction->initial_step(slope, scaled, history), work, abort);
    int trials = step.trials;
    if (step.aborted) return done(*limit, "", true, f);
    if (step.alpha == 0.0) {
      if (!direction->retry_along_steepest_descent()) return no_step(step);
      ++summary.restarts;
      direction->reset();
      direction->compute(g, g_prev, d);
      slope = reduce.dot(g, d);
      scaled = options.initial_step_length / (reduce.max_abs(d) + 1e-300);
      step = line_search->search(counted, x, f, g, d, direction->initial_step(slope, scaled, StepHistory{}), work, abort);
      trials += step.trials;
      if (step.aborted) return done(*limit, "", true, f);
      if (step.alpha == 0.0) return no_step(step);
    }
    if (options.line_search.model_step) work.trial_gradient.swap(g_prev);
    history = {step.alpha, slope};
    const double previous = f;
    x.swap(work.trial);  // work.trial: the previous iterate until the next search
    g_prev.swap(g);
    if (step.has_gradient) {
      if (!options.line_search.model_step) g.swap(work.trial_gradient);  // model step: g_prev's storage, now g's
      f = step.value;
    } else {
      f = counted.value_and_gradient(x.data(), g.data());
    }
    direction->update(work.trial, x, g_prev, g, step.curvature_met);
    summary.iterations = iteration;
    if (callback)
      if (auto stop = (*callback)(IterationState{iteration, x, f, g, previous, step.alpha, d, trials}))
        return done(*stop, "", true, f);
    if (f <= options.value_lower_bound) return done(Status::kConverged, "F is at its lower bound", false, f);
    if (options.relative_decrease > 0.0 && previous - f <= options.relative_decrease * std::abs(f))
      return done(Status::kConverged, "F stopped decreasing (relative decrease below the tolerance)", false, f);
  }
  return done(Status::kIterationLimit, "iteration limit reached", false, f);
}

}  // namespace hexshape::optimizers
