// untangle regularized: simultaneous untangling and smoothing after Escobar et al. 2003
// (untangle_problem.hpp). Each stage minimizes the regularized metric for a fixed delta with a
// few L-BFGS iterations, then lowers delta from the most negative corner determinant,
//   delta^2 = eps (eps - alpha_min)   (alpha_min, eps in units of the mean |det|),
// never raising it. delta stays above eps while a corner is negative, so h(alpha) and F stay
// finite and smooth; it shrinks as alpha_min approaches 0, which steepens the barrier.
// The stage gives up (stalled) after several rounds without fewer tangled cells, fewer negative
// corners or a larger alpha_min. With smooth_iterations > 0 it goes on smoothing once untangled.
#include "optimizers/settings.hpp"
#include "optimizers/untangle_stages.hpp"

#include <cmath>

namespace hexshape::optimizers {
namespace {

// Once untangled, more iterations with delta from the same rule (0 once every determinant is
// above eps: the metric's own barrier) improve the shape; x ends at the last untangled iterate
// and `objective` at its F.
CornerCheck keep_smoothing(UntangleRun& run, Eigen::VectorXd& x, RegularizedMetric metric, double eps, int iterations,
                           double& objective) {
  CornerCheck check = run.problem().check(x.data());
  if (iterations <= 0) return check;
  const double alpha = check.min_determinant;
  run.problem().set_regularized(metric, alpha < eps ? std::sqrt(eps * (eps - alpha)) : 0.0);
  Eigen::VectorXd untangled = x;
  CornerCheck untangled_check = check;
  // Smoothing is a refinement: stop once an iteration gains less than 1e-6 of F.
  minimize_untangling(run.problem(), x, iterations, 1e-6, [&](const Eigen::VectorXd& xi, double f) {
    const CornerCheck c = run.observe(xi);
    if (c.tangled_cells == 0) {
      untangled = xi;
      untangled_check = c;
      objective = f;
    }
    return run.limit().has_value();
  });
  x = untangled;
  return untangled_check;
}

}  // namespace

Summary run_regularized(UntangleRun& run, Eigen::VectorXd& x, const nlohmann::json& settings) {
  SettingsReader reader(settings, "untangle regularized");
  const RegularizedMetric metric =
      parse_regularized_metric(reader.choice("metric", "mean-ratio", {"mean-ratio", "condition"}));
  const double eps = reader.number("epsilon", 1e-2, 1e-8, 1.0);
  const int inner = reader.integer("inner_iterations", 25, 1, 100000);
  const int patience = reader.integer("patience", 8, 1, 1000);
  const int smooth = reader.integer("smooth_iterations", 100, 0, 1000000);
  reader.finish();

  const StageRecorder stage(run, "regularized");
  auto delta_for = [&](double min_det) { return std::sqrt(eps * (eps - std::min(min_det, 0.0))); };

  CornerCheck check = run.problem().check(x.data());
  double delta = delta_for(check.min_determinant);
  CornerCheck reference = check;
  int without_progress = 0;
  while (true) {
    run.problem().set_regularized(metric, delta);
    std::optional<Status> stopped;
    const double objective = minimize_untangling(
        run.problem(), x, std::max(0, std::min(inner, run.remaining_iterations())), 1e-12,
        [&](const Eigen::VectorXd& xi, double f) {
          check = run.observe(xi);
          run.progress("regularized", check, f, false);
          if (check.tangled_cells == 0) return true;
          stopped = run.limit();
          return stopped.has_value();
        });
    check = run.problem().check(x.data());
    if (check.tangled_cells == 0) {
      double f = objective;
      if (smooth > 0) check = keep_smoothing(run, x, metric, eps, std::min(smooth, run.remaining_iterations()), f);
      run.progress("regularized", check, f, true);
      return stage.finish(Status::kConverged, check);
    }
    if (stopped) return stage.finish(*stopped, check);
    if (auto limit = run.limit()) return stage.finish(*limit, check);

    const bool progressed = check.tangled_cells < reference.tangled_cells ||
                            check.negative_corners < reference.negative_corners ||
                            check.min_determinant > reference.min_determinant + 1e-6;
    if (progressed) {
      reference = check;
      without_progress = 0;
    } else if (++without_progress >= patience) {
      run.progress("regularized", check, objective, true);
      return stage.finish(Status::kFailed, check);
    }
    delta = std::min(delta, delta_for(check.min_determinant));
  }
}

}  // namespace hexshape::optimizers
