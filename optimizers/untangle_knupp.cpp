// untangle knupp: Knupp 2001's untangling function (untangle_problem.hpp) minimized over the
// whole mesh by the minimizer's untangling configuration (L-BFGS, strong Wolfe). beta is a fraction of the mean |corner determinant|, so it scales with
// the mesh. A beta that the fixed boundary does not allow everywhere can leave the minimizer at
// a positive F with tangled cells (the negative terms are traded against corners that cannot
// reach beta); each retry divides beta by 4, which weakens that trade. An attempt also ends
// after `patience` iterations without fewer tangled cells, fewer negative corners or a larger
// smallest determinant.
#include "optimizers/settings.hpp"
#include "optimizers/untangle_stages.hpp"

namespace hexshape::optimizers {
namespace {

bool made_progress(const CornerCheck& now, const CornerCheck& before) {
  return now.tangled_cells < before.tangled_cells || now.negative_corners < before.negative_corners ||
         now.min_determinant > before.min_determinant + 1e-6;
}

}  // namespace

Summary run_knupp(UntangleRun& run, Eigen::VectorXd& x, const nlohmann::json& settings) {
  SettingsReader reader(settings, "untangle knupp");
  double beta = reader.number("beta", 0.1, 1e-9, 10.0);
  const double exponent = reader.number("exponent", 2.0, 1.0, 8.0);
  const int retries = reader.integer("retries", 2, 0, 20);
  const int patience = reader.integer("patience", 100, 1, 1000000);
  reader.finish();

  const StageRecorder stage(run, "knupp");

  CornerCheck check = run.problem().check(x.data());
  for (int attempt = 0; attempt <= retries; ++attempt, beta *= 0.25) {
    run.problem().set_knupp(beta, exponent);
    std::optional<Status> stopped;
    CornerCheck reference = check;
    int without_progress = 0;
    const double objective = minimize_untangling(
        run.problem(), x, std::max(0, run.remaining_iterations()), 1e-10, [&](const Eigen::VectorXd& xi, double f) {
          check = run.observe(xi);
          run.progress("knupp", check, f, false);
          // F = 0 means every corner reached beta: nothing left to gain.
          if (f == 0.0) return true;
          stopped = run.limit();
          if (stopped) return true;
          // F can creep down for a long time on meshes it cannot untangle (folded regions whose
          // corners are all positive form a flat zero region); give up when the corners stop
          // improving. Once untangled, margin is the only thing left to gain.
          if (made_progress(check, reference)) {
            reference = check;
            without_progress = 0;
            return false;
          }
          return ++without_progress >= patience;
        });
    check = run.problem().check(x.data());
    run.progress("knupp", check, objective, true);
    if (check.tangled_cells == 0) return stage.finish(Status::kConverged, check);
    if (stopped) return stage.finish(*stopped, check);
    if (auto limit = run.limit()) return stage.finish(*limit, check);
  }
  return stage.finish(Status::kFailed, check);
}

}  // namespace hexshape::optimizers
