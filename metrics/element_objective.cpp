#include "metrics/element_objective.hpp"

#include "mesh/element_geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexshape::metrics {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The four corners of a quad in its own plane: frame (u, v) with u x v = n, mu and d mu / dT.
struct QuadCorners {
  Eigen::Vector3d u, v;
  double mu[4];
  Eigen::Matrix2d g[4];
};

bool quad_corners(const ShapeMetric& metric, const double* x, QuadCorners& c, bool with_gradient) {
  using V = Eigen::Vector3d;
  const Eigen::Map<const Eigen::Matrix<double, 3, 4>> X(x);
  const V n = mesh::quad_normal(X);
  if (n.squaredNorm() == 0.0) return false;
  c.u = (X.col(1) - X.col(0)) - (X.col(1) - X.col(0)).dot(n) * n;
  if (c.u.norm() == 0.0) c.u = n.unitOrthogonal();
  c.u.normalize();
  c.v = n.cross(c.u);
  for (int k = 0; k < 4; ++k) {
    const V e1 = X.col(mesh::kQuadCornerNeighbors[k][0]) - X.col(k);
    const V e2 = X.col(mesh::kQuadCornerNeighbors[k][1]) - X.col(k);
    Eigen::Matrix2d T;
    T << e1.dot(c.u), e2.dot(c.u), e1.dot(c.v), e2.dot(c.v);
    c.mu[k] = metric.corner(T, with_gradient ? &c.g[k] : nullptr);
    if (!(c.mu[k] < kInf)) return false;
  }
  return true;
}

}  // namespace

// All eight corners at once, corner k in lane k. Edge j of corner k goes to node
// kHexCornerNeighbors[k][j]; for each j that map is a permutation of the nodes, so the gradient
// gathers back with its inverse.
double ElementObjective::hex_soa(const double* x, double* grad, CellStats* stats) const {
  const CornerTerms<Lanes> t = corner_terms(hex_corner_matrices(x));
  if (stats) *stats = cell_stats(t);
  if (!(t.tau > 0.0).all()) return kInf;
  M3<Lanes> g;
  const Lanes mu = metric_->hex_corners(t, grad ? &g : nullptr);
  const auto keep = mu > floor_;
  const Lanes floored = keep.select(mu, Lanes::Constant(floor_)) / power_.scale;
  Lanes factor = keep.select(Lanes::Constant(1.0 / power_.scale), Lanes::Zero());
  double sum;
  if (power_.exponent == 1.0) {
    sum = floored.sum();
  } else {
    const Lanes terms = (power_.exponent * floored.log()).exp();
    sum = terms.sum();
    factor = keep.select(power_.exponent * terms / mu, Lanes::Zero());
  }
  if (grad) {
    for (int j = 0; j < 3; ++j)
      for (int d = 0; d < 3; ++d) g.c[j][d] = factor * g.c[j][d];
    for (int d = 0; d < 3; ++d) {
      // node v receives +g_j from the corner whose j-th edge ends at v, and -g_j of its own corner.
      alignas(64) double out[8];
      Eigen::Map<Lanes> own(out);
      own = -(g.c[0][d] + g.c[1][d] + g.c[2][d]);
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 8; ++k) out[mesh::kHexCornerNeighbors[k][j]] += g.c[j][d][k];
      for (int k = 0; k < 8; ++k) grad[3 * k + d] = out[k];
    }
  }
  return sum;
}

double ElementObjective::hex(const double* x, double* grad) const {
  alignas(64) double soa[24];
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) soa[8 * d + k] = x[3 * k + d];
  return hex_soa(soa, grad);
}

double ElementObjective::quad(const double* x, double* grad) const {
  QuadCorners c;
  if (!quad_corners(*metric_, x, c, grad != nullptr)) return kInf;
  if (grad) std::fill(grad, grad + 12, 0.0);
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double mu = c.mu[k];
    if (mu <= floor_) {
      sum += power_.exponent == 1.0 ? floor_ / power_.scale : std::pow(floor_ / power_.scale, power_.exponent);
      continue;
    }
    double factor = 1.0 / power_.scale;
    if (power_.exponent == 1.0) {
      sum += mu / power_.scale;
    } else {
      const double term = std::pow(mu / power_.scale, power_.exponent);
      sum += term;
      factor = power_.exponent * term / mu;
    }
    if (!grad) continue;
    const Eigen::Vector3d g1 = factor * (c.g[k](0, 0) * c.u + c.g[k](1, 0) * c.v);
    const Eigen::Vector3d g2 = factor * (c.g[k](0, 1) * c.u + c.g[k](1, 1) * c.v);
    Eigen::Map<Eigen::Matrix<double, 3, 4>> G(grad);
    G.col(mesh::kQuadCornerNeighbors[k][0]) += g1;
    G.col(mesh::kQuadCornerNeighbors[k][1]) += g2;
    G.col(k) -= g1 + g2;
  }
  return sum;
}

double ElementObjective::hex_max_corner_soa(const double* x) const {
  const CornerTerms<Lanes> t = corner_terms(hex_corner_matrices(x));
  if (!(t.tau > 0.0).all()) return kInf;
  return metric_->hex_corners(t, nullptr).maxCoeff();
}

double ElementObjective::quad_max_corner(const double* x) const {
  QuadCorners c;
  if (!quad_corners(*metric_, x, c, false)) return kInf;
  return std::max(std::max(c.mu[0], c.mu[1]), std::max(c.mu[2], c.mu[3]));
}

}  // namespace hexshape::metrics
