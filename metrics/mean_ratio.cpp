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

  template <class S>
  static S mu3(const CornerTerms<S>& t, M3<S>* g) {
    const S scale = 1.0 / (3.0 * pow_two_thirds(t.tau));
    const S mu = t.a * scale;
    if (g) combine_gradient<S>(t, 2.0 * scale, (-2.0 / 3.0) * mu / t.tau, *g);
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

std::unique_ptr<ShapeMetric> make_mean_ratio() { return std::make_unique<KernelMetric<MeanRatio>>(); }

}  // namespace hexshape::metrics
