// Modified Winslow (paper, Section 2): quality n / (tau^(2/n) |T^-1|^2), so the distortion is
//   mu = tau^(2/n) |T^-1|^2 / n.
//   3D: |T^-1|^2 = b / tau^2 with b = |cof T|^2, so mu = b / (3 tau^(4/3)) and
//       d mu / dT = db/dT / (3 tau^(4/3)) - (4/3) mu cof(T) / tau,  db/dT = 2 (a T - T T^t T).
//   2D: |cof T| = |T|, so mu = a / (2 tau), the same function as the 2D mean ratio.
#include "metrics/kernel_metric.hpp"
#include "metrics/registry.hpp"

namespace hexshape::metrics {
namespace {

struct ModifiedWinslow {
  static constexpr std::string_view kName = "modified-winslow";
  static constexpr std::string_view kFormula = "mu = det(T)^(2/n) |T^-1|^2 / n";

  template <class S>
  static S mu3(const CornerTerms<S>& t, M3<S>* g) {
    const S two_thirds = pow_two_thirds(t.tau);
    const S scale = 1.0 / (3.0 * two_thirds * two_thirds);
    const S mu = t.b * scale;
    if (g) combine_gradient<S>(t, 2.0 * scale, S(0.0 * scale), (-4.0 / 3.0) * mu / t.tau, *g);
    return mu;
  }

  static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) {
    const double tau = T.determinant();
    if (!(tau > 0.0)) return kInfinity;
    const double mu = T.squaredNorm() / (2.0 * tau);
    if (g) *g = T / tau - (mu / tau) * cofactor(T);
    return mu;
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_modified_winslow() { return std::make_unique<KernelMetric<ModifiedWinslow>>(); }

}  // namespace hexshape::metrics
