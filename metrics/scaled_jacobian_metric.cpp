// Scaled Jacobian as an objective: the distortion of a corner is the inverse of its scaled
// Jacobian (Verdict's corner SJ, the determinant of the unit edge vectors),
//   mu = L1 L2 L3 / tau,   L_j = |column j of T|, tau = det T,
//   d mu / d column j = mu column_j / L_j^2 - (mu / tau) cof(T) column j,
// and in 2D mu = L1 L2 / tau with the same gradient. mu >= 1, with 1 exactly when the corner's
// edges are orthogonal (any lengths: a box corner, not only a cube's), so minimizing it with the
// L^q continuation of worst-cg maximizes the smallest corner scaled Jacobian, the field's first
// measure of a hex mesh, without asking stretched boundary-layer cells to become cubes.
#include "metrics/kernel_metric.hpp"
#include "metrics/registry.hpp"

namespace hexshape::metrics {
namespace {

struct InverseScaledJacobian {
  static constexpr std::string_view kName = "scaled-jacobian";
  static constexpr std::string_view kFormula = "mu = |T e1| |T e2| |T e3| / det(T) = 1 / (corner scaled Jacobian)";

  template <class S>
  static S mu3(const CornerTerms<S>& t, M3<S>* g) {
    const S l0 = dot(t.T.c[0], t.T.c[0]), l1 = dot(t.T.c[1], t.T.c[1]), l2 = dot(t.T.c[2], t.T.c[2]);
    const S mu = lane_sqrt(l0 * l1 * l2) / t.tau;
    if (g) {
      const S over_tau = mu / t.tau;
      const S over_length[3] = {mu / l0, mu / l1, mu / l2};
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) g->c[j][i] = over_length[j] * t.T.c[j][i] - over_tau * t.C.c[j][i];
    }
    return mu;
  }

  static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) {
    const double tau = T.determinant();
    if (!(tau > 0.0)) return kInfinity;
    const double l0 = T.col(0).squaredNorm(), l1 = T.col(1).squaredNorm();
    const double mu = std::sqrt(l0 * l1) / tau;
    if (g) {
      const Eigen::Matrix2d C = cofactor(T);
      g->col(0) = (mu / l0) * T.col(0) - (mu / tau) * C.col(0);
      g->col(1) = (mu / l1) * T.col(1) - (mu / tau) * C.col(1);
    }
    return mu;
  }
};

}  // namespace

std::unique_ptr<ShapeMetric> make_scaled_jacobian_metric() {
  return std::make_unique<KernelMetric<InverseScaledJacobian>>();
}

}  // namespace hexshape::metrics
