// Condition number (paper, Section 2): kappa(T) = |T|_F |T^-1|_F with the Frobenius norm,
// mu = (kappa / n)^2, n = 3 for hex corners and 2 for quad corners.
//
// 3D: with a = |T|^2, b = |cof T|^2 and tau = det T, |T^-1| = |cof T| / tau, so
//   mu = a b / (9 tau^2),
//   d mu / dT = (2 b T + a db/dT) / (9 tau^2) - 2 mu cof(T) / tau,  db/dT = 2 (a T - T T^t T).
// 2D: |T^-1| = |T| / |tau|, so with r = a / (2 tau), mu = r^2 and dr/dT = T / tau - r cof(T) / tau.
#include "metrics/kernel_metric.hpp"
#include "metrics/registry.hpp"

namespace hexshape::metrics {
namespace {

struct ConditionNumber {
  static constexpr std::string_view kName = "condition";
  static constexpr std::string_view kFormula = "mu = (|T| |T^-1| / n)^2 (Frobenius norm; n = 3 hex, 2 quad)";

  template <int n>
  static double mu(const Eigen::Matrix<double, n, n>& T, Eigen::Matrix<double, n, n>* g) {
    if constexpr (n == 3) {
      const Eigen::Matrix3d C = cofactor(T);
      const double tau = T.col(0).dot(C.col(0));
      if (!(tau > 0.0)) return kInfinity;
      const double a = T.squaredNorm();
      const double b = C.squaredNorm();
      const double inv = 1.0 / (9.0 * tau * tau);
      const double mu = a * b * inv;
      if (g) {
        const Eigen::Matrix3d db = 2.0 * (a * T - T * (T.transpose() * T));
        *g = (2.0 * b * inv) * T + (a * inv) * db - (2.0 * mu / tau) * C;
      }
      return mu;
    } else {
      const double tau = T.determinant();
      if (!(tau > 0.0)) return kInfinity;
      const double r = T.squaredNorm() / (2.0 * tau);
      if (g) *g = (2.0 * r / tau) * (T - r * cofactor(T));
      return r * r;
    }
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_condition_number() { return std::make_unique<KernelMetric<ConditionNumber>>(); }

}  // namespace hexshape::metrics
