#include "optimizers/presets.hpp"

namespace hexshape::optimizers {
namespace {

// fast's budget past p, in cell-evaluations (evaluations x active cells): 25-40 ms of CPU at
// the measured 0.09-0.17 us per cell-evaluation on the shared meshes, the order of a small
// run's fixed costs (start, reading, writing). The biased Mesquite block (1 000 cells) reaches
// p = 2 after 63 evaluations and worst kappa/3 1 + 4e-14 by the 250th; a mesh of more than
// ~20 000 cells has spent it on its way to p and stops there as before (bench/README.md,
// "small15e"). 10^6 converged pave2 and the biased block further, at 2-3x the time of the
// whole run on pave2 and cylinder_transfinite (whose result do no harm then cut back to the start).
constexpr long kFastTargetBudget = 250000;

}  // namespace

const Registry<Preset>& presets() {
  static const Registry<Preset> r(
      "preset",
      {
          {"fast", "worst-cg, floor 0, no culling, never worse than the input, then a scaled-Jacobian polish: the lowest worst element in the least time, the smallest SJs raised",
           {"worst-cg", 0.0, false, GradientMode::kAnalytic, true, true, kFastTargetBudget}},
          {"paper", "the paper's procedure: paper-cg, the metric's floor (p^2 for condition), culling",
           {"paper-cg", std::nullopt, true, GradientMode::kAnalytic, false}},
      });
  return r;
}

Preset preset(const std::string& name) { return presets().get(name).value; }

void apply(const Preset& preset, OptimizeRequest& request) {
  request.optimizer = preset.optimizer;
  request.problem.floor = preset.floor;
  request.problem.cull = preset.cull;
  request.problem.gradient = preset.gradient;
  request.do_no_harm = preset.do_no_harm;
  request.polish_scaled_jacobian = preset.polish_scaled_jacobian;
  request.options.target_budget = preset.target_budget;
}

}  // namespace hexshape::optimizers
