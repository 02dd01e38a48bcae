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
  // mu = (kappa/n)^2, so the paper's floor p^2 is mu at kappa/n = p.
  static double default_floor(double p) { return p * p; }

  template <class S>
  static S mu3(const CornerTerms<S>& t, M3<S>* g) {
    const S inv = 1.0 / (9.0 * t.tau * t.tau);
    const S mu = t.a * t.b * inv;
    if (g) combine_gradient<S>(t, 2.0 * t.a * inv, 2.0 * t.b * inv, -2.0 * mu / t.tau, *g);
    return mu;
  }

  static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) {
    const double tau = T.determinant();
    if (!(tau > 0.0)) return kInfinity;
    const double r = T.squaredNorm() / (2.0 * tau);
    if (g) *g = (2.0 * r / tau) * (T - r * cofactor(T));
    return r * r;
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_condition_number() { return std::make_unique<KernelMetric<ConditionNumber>>(); }

}  // namespace hexshape::metrics
