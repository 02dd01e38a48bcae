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

  template <int n>
  static double mu(const Eigen::Matrix<double, n, n>& T, Eigen::Matrix<double, n, n>* g) {
    const Eigen::Matrix<double, n, n> C = cofactor(T);
    const double tau = (T.transpose() * C).trace() / n;
    if (!(tau > 0.0)) return kInfinity;
    const double a = T.squaredNorm();
    if constexpr (n == 3) {
      const double b = C.squaredNorm();
      const double root = std::sqrt(a * b);
      const double mu = root / (3.0 * tau);
      if (g)
        *g = (1.0 / (3.0 * tau * root)) * (b * T + (a * T - T * (T.transpose() * T)) * a) - (mu / tau) * C;
      return mu;
    } else {
      const double mu = a / (2.0 * tau);
      if (g) *g = T / tau - (mu / tau) * C;
      return mu;
    }
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_inverse_condition() { return std::make_unique<KernelMetric<InverseCondition>>(); }

}  // namespace hexshape::metrics
