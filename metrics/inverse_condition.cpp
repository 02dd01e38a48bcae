// Inverse condition number (paper, Section 2): quality n / kappa(T), so the distortion is
// mu = kappa / n = |T| |T^-1| / n.
//   3D: mu = sqrt(a b) / (3 tau), with a = |T|^2, b = |cof T|^2, tau = det T;
//       d mu / dT = (b T + a db/dT / 2) / (3 tau sqrt(a b)) - mu cof(T) / tau.
//   2D: mu = a / (2 tau), d mu / dT = T / tau - mu cof(T) / tau.
#include "metrics/kernel_metric.hpp"
#include "metrics/registry.hpp"

namespace hexshape::metrics {
namespace {

struct InverseCondition {
  static constexpr std::string_view kName = "inverse-condition";
  static constexpr std::string_view kFormula = "mu = |T| |T^-1| / n (quality n / kappa)";

  template <class S>
  static S mu3(const CornerTerms<S>& t, M3<S>* g) {
    const S root = lane_sqrt(t.a * t.b);
    const S mu = root / (3.0 * t.tau);
    if (g) {
      const S s = 1.0 / (3.0 * t.tau * root);
      combine_gradient<S>(t, t.a * s, t.b * s, -mu / t.tau, *g);
    }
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

std::unique_ptr<ShapeMetric> make_inverse_condition() { return std::make_unique<KernelMetric<InverseCondition>>(); }

}  // namespace hexshape::metrics
