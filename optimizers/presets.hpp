#pragma once
// Named configurations of an optimization, one table for the CLI (--preset) and experiment
// files ("preset"): which optimizer, which floor, whether to cull, which gradient.
//   fast:  worst-cg, floor 0, no culling, analytic gradient, do no harm, scaled-Jacobian polish,
//          past p on to convergence within a budget of 250 000 cell-evaluations (the CLI's default:
//          the lowest worst element in the least time, never a worse mesh than the input, its
//          smallest scaled Jacobians raised; a mesh of up to a few thousand cells converges);
//   paper: paper-cg, the metric's default floor (p^2 for the condition metric), culling,
//          analytic gradient (the paper's procedure, Section 4, whatever it returns).
#include "mesh/registry.hpp"
#include "optimizers/optimize.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hexshape::optimizers {

struct Preset {
  std::string optimizer;
  std::optional<double> floor;  // unset: the metric's default floor (ShapeMetric::default_floor)
  bool cull = true;
  GradientMode gradient = GradientMode::kAnalytic;
  // Never return a mesh worse than the start on min scaled Jacobian or worst kappa/n
  // (OptimizeRequest::do_no_harm).
  bool do_no_harm = false;
  // Polish the smallest scaled Jacobians after the shape stage (OptimizeRequest::polish_scaled_jacobian).
  bool polish_scaled_jacobian = false;
  // Past the target p, converge on while evaluations x active cells stay below this
  // (OptimizerOptions::target_budget); 0: stop at p.
  long target_budget = 0;
};
using PresetEntry = Registry<Preset>::Entry;

const Registry<Preset>& presets();
// Throws InputError "unknown preset '<name>' (known: fast, paper)".
Preset preset(const std::string& name);

// Sets the request's optimizer, floor, culling, gradient, do-no-harm, polish and target budget
// from the preset; everything else
// (metric, target p, limits, settings, untangling) is left as it is.
void apply(const Preset& preset, OptimizeRequest& request);

}  // namespace hexshape::optimizers
