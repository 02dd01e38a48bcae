#pragma once
// A shape metric maps one corner matrix T (3x3 for a hex corner, 2x2 for a quad corner, columns
// = the corner's edge vectors, paper Table I) to a distortion mu(T) >= 1 that equals 1 exactly
// when T is a scaled rotation and is +infinity when det T <= 0, with its analytic gradient
// d mu / d T. The element quality is f = K / sum_k mu(T_k) (K corners).
//
// The element-level entry points are what the optimizers call in their hot loop: they build the
// corner matrices from node coordinates, apply a per-corner floor, and return the gradient with
// respect to the element's nodes. Implement a new metric as a kernel (see kernel_metric.hpp).
#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace hexshape::metrics {

// Condition statistics of one hex, computed alongside a metric evaluation at little extra cost:
// worst-corner and RMS-corner kappa/3 and the minimum scaled Jacobian (definitions as in
// quality.hpp; +infinity conditions when tangled).
struct CellStats {
  double worst_condition = 0;
  double rms_condition = 0;
  double min_scaled_jacobian = 0;
};

// The same statistics without a metric (for cells that are checked but not in the objective).
CellStats hex_stats_soa(const double* x);

// Powers of the floored corner distortions, for objectives that emphasize the worst corners:
// sum_k (max(mu_k, corner_floor) / scale)^exponent and its gradient; exponent 1 and scale 1 give
// the plain sums. `scale` keeps large exponents finite (divide by the largest mu).
struct Power {
  double exponent = 1.0;
  double scale = 1.0;
};

class ShapeMetric {
 public:
  virtual ~ShapeMetric() = default;
  virtual std::string_view name() const = 0;
  // One line, e.g. "mu = (|T| |T^-1| / 3)^2" (for reports and --help).
  virtual std::string_view formula() const = 0;
  // The floor on mu an objective uses by default for the target p on the element condition
  // (kappa/n <= p), or none when mu is on another scale than kappa/n. The condition metric
  // declares p^2, the paper's floor on (kappa/n)^2.
  virtual std::optional<double> default_floor(double p) const = 0;

  virtual double corner(const Eigen::Matrix3d& T, Eigen::Matrix3d* dmu_dT) const = 0;
  virtual double corner(const Eigen::Matrix2d& T, Eigen::Matrix2d* dmu_dT) const = 0;

  // sum_k max(mu(T_k), corner_floor) over the element's corners, for node coordinates x (node i
  // at x[3i .. 3i+2]: 8 nodes for a hex, 4 for a quad). When `grad` is given it receives the
  // gradient with respect to x (floored corners contribute nothing). Returns +infinity for a
  // tangled element, leaving `grad` unspecified.
  //
  // Quad corners are measured in the element's own plane: the plane normal to the cross product
  // of the diagonals, with an orthonormal in-plane frame. The gradient holds that frame fixed,
  // which is exact for planar quads (moving a node out of the plane changes mu only at second
  // order).
  virtual double hex_sum(const double* x, double corner_floor, double* grad) const = 0;
  virtual double quad_sum(const double* x, double corner_floor, double* grad) const = 0;

  // The largest corner distortion of one element (+infinity when tangled): hex coordinates in
  // structure-of-arrays order, quad coordinates node by node.
  virtual double hex_max_corner_soa(const double* x) const = 0;
  virtual double quad_max_corner(const double* x) const = 0;

  virtual double quad_sum_power(const double* x, double corner_floor, Power power, double* grad) const = 0;

  // hex_sum with coordinates in structure-of-arrays order (x[8 d + k] is coordinate d of node
  // k; the gradient stays node by node, grad[3 k + d]). This is the optimizers' hot loop.
  // When `stats` is given it receives the cell's condition statistics.
  virtual double hex_sum_soa(const double* x, double corner_floor, double* grad, CellStats* stats = nullptr,
                             Power power = {}) const = 0;

  // hex_sum for n hexes at once: x holds 24 values per hex, sums n values, grads 24 per hex.
  void hex_sums(int n, const double* x, double corner_floor, double* sums, double* grads) const {
    for (int e = 0; e < n; ++e) sums[e] = hex_sum(x + 24 * e, corner_floor, grads ? grads + 24 * e : nullptr);
  }
};

}  // namespace hexshape::metrics
