#include "optimizers/presets.hpp"

namespace hexshape::optimizers {

const Registry<Preset>& presets() {
  static const Registry<Preset> r(
      "preset",
      {
          {"fast", "worst-cg, floor 0, no culling, never worse than the input, then a scaled-Jacobian polish: the lowest worst element in the least time, the smallest SJs raised",
           {"worst-cg", 0.0, false, GradientMode::kAnalytic, true, true}},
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
}

}  // namespace hexshape::optimizers
