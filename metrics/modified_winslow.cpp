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

  template <int n>
  static double mu(const Eigen::Matrix<double, n, n>& T, Eigen::Matrix<double, n, n>* g) {
    const Eigen::Matrix<double, n, n> C = cofactor(T);
    const double tau = (T.transpose() * C).trace() / n;
    if (!(tau > 0.0)) return kInfinity;
    if constexpr (n == 3) {
      const double scale = 1.0 / (3.0 * tau * std::cbrt(tau));
      const double b = C.squaredNorm();
      const double mu = b * scale;
      if (g) {
        const double a = T.squaredNorm();
        *g = (2.0 * scale) * (a * T - T * (T.transpose() * T)) - (4.0 / 3.0) * (mu / tau) * C;
      }
      return mu;
    } else {
      const double mu = T.squaredNorm() / (2.0 * tau);
      if (g) *g = T / tau - (mu / tau) * C;
      return mu;
    }
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_modified_winslow() { return std::make_unique<KernelMetric<ModifiedWinslow>>(); }

}  // namespace hexshape::metrics
