// Mean ratio (paper, Section 2): quality 3 tau^(2/3) / |T|^2, so the distortion is
//   3D: mu = a / (3 tau^(2/3)),  d mu / dT = 2 T / (3 tau^(2/3)) - (2/3) mu cof(T) / tau;
//   2D: mu = a / (2 tau),        d mu / dT = T / tau - mu cof(T) / tau,
// with a = |T|^2 and tau = det T.
#include "metrics/kernel_metric.hpp"
#include "metrics/registry.hpp"

namespace hexshape::metrics {
namespace {

struct MeanRatio {
  static constexpr std::string_view kName = "mean-ratio";
  static constexpr std::string_view kFormula = "mu = |T|^2 / (n det(T)^(2/n))";

  template <int n>
  static double mu(const Eigen::Matrix<double, n, n>& T, Eigen::Matrix<double, n, n>* g) {
    const Eigen::Matrix<double, n, n> C = cofactor(T);
    const double tau = (T.transpose() * C).trace() / n;
    if (!(tau > 0.0)) return kInfinity;
    const double scale = n == 3 ? 1.0 / (3.0 * std::cbrt(tau * tau)) : 1.0 / (2.0 * tau);
    const double mu = T.squaredNorm() * scale;
    if (g) *g = (2.0 * scale) * T - (2.0 / n) * (mu / tau) * C;
    return mu;
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_mean_ratio() { return std::make_unique<KernelMetric<MeanRatio>>(); }

}  // namespace hexshape::metrics
