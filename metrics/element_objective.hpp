#pragma once
// The element objective: a metric's corner distortions mu_k, floored, raised to a power and
// summed over the element's corners (Mesquite's ElementPMeanP over a target metric),
//   e(x) = sum_k (max(mu_k, corner_floor) / scale)^exponent,
// with its gradient with respect to the element's node coordinates (floored corners contribute
// nothing). Exponent 1, scale 1 give the plain sum the paper's F averages; larger exponents weigh
// the worst corners more (an L^q norm that tends to the max; `scale` keeps them finite: divide by
// the largest mu). +infinity for a tangled element, leaving the gradient unspecified.
//
// Quad corners are measured in the element's own plane: the plane normal to the cross product of
// the diagonals, with an orthonormal in-plane frame. The gradient holds that frame fixed, which is
// exact for planar quads (moving a node out of the plane changes mu only at second order).
//
// With a target (corner_target.hpp) each corner is measured as T = A W^-1 instead of T = A, and
// the chain rule adds d mu / dA = d mu / dT W^-T; without one (nullptr) the code path is the
// paper's, bit for bit. Condition statistics (`stats`) are always those of A: reports measure
// against the ideal.
#include "metrics/cell_stats.hpp"
#include "metrics/corner_target.hpp"
#include "metrics/shape_metric.hpp"

namespace hexshape::metrics {

struct Power {
  double exponent = 1.0;
  double scale = 1.0;
};

class ElementObjective {
 public:
  ElementObjective(const ShapeMetric& metric, double corner_floor, Power power = {})
      : metric_(&metric), floor_(corner_floor), power_(power), integer_exponent_(integer_exponent(power.exponent)) {}

  const ShapeMetric& metric() const { return *metric_; }
  double corner_floor() const { return floor_; }
  Power power() const { return power_; }

  // Hex coordinates in structure-of-arrays order (x[8 d + k] is coordinate d of node k), the
  // gradient node by node (grad[3 k + d]): the optimizers' hot loop. With `stats`, the cell's
  // condition statistics too (also when tangled).
  double hex_soa(const double* x, double* grad, CellStats* stats = nullptr, const HexTarget* target = nullptr) const;
  // Node coordinates node by node (node i at x[3i .. 3i+2]): 8 nodes for a hex, 4 for a quad.
  double hex(const double* x, double* grad, const HexTarget* target = nullptr) const;
  double quad(const double* x, double* grad, const QuadTarget* target = nullptr) const;

  // The largest corner distortion of one element (+infinity when tangled): hex coordinates in
  // structure-of-arrays order, quad coordinates node by node.
  double hex_max_corner_soa(const double* x, const HexTarget* target = nullptr) const;
  double quad_max_corner(const double* x, const QuadTarget* target = nullptr) const;

 private:
  // An exponent that is a whole number in [2, 64] (worst-cg's stages: 2, 4, ..., 32) is applied by
  // repeated multiplication instead of exp(exponent log x), which cost as much as the rest of the
  // hex kernel; 0 for any other exponent.
  static int integer_exponent(double e) { return e >= 2.0 && e <= 64.0 && e == static_cast<int>(e) ? static_cast<int>(e) : 0; }

  const ShapeMetric* metric_;
  double floor_;
  Power power_;
  int integer_exponent_;
};

// Worst-corner and RMS-corner kappa(T)/n of one cell against its target (T = A W^-1; +infinity
// when tangled): what culling and the floor see with a target. Coordinates as above.
struct TargetCondition {
  double worst = 0, rms = 0;
};
TargetCondition hex_target_condition_soa(const double* x, const HexTarget& target);
TargetCondition quad_target_condition(const double* x, const QuadTarget& target);

}  // namespace hexshape::metrics
