#pragma once
// Turns a metric kernel into a ShapeMetric. A kernel is a struct with
//
//   static constexpr std::string_view kName, kFormula;
//   template <class S> static S mu3(const CornerTerms<S>& t, M3<S>* dmu_dT);   // hex corner
//   static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* dmu_dT);     // quad corner
//
// and optionally `static double default_floor(double p)` (the objective's floor on mu for the
// target p; without it the metric declares none).
//
// mu3 is written once for S = double and S = Lanes (see corner_algebra.hpp): it may assume
// det T > 0 (other lanes are masked here), must not branch on values, and fills dmu_dT when
// given. mu2 returns +infinity when det T <= 0. Everything else (corner matrices from node
// coordinates, the floor, the chain rule to node coordinates) is written once here.
#include "mesh/element_geometry.hpp"
#include "metrics/corner_algebra.hpp"
#include "metrics/shape_metric.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>

namespace hexshape::metrics {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The cofactor matrix of T: column j is d det(T) / d (column j of T).
inline Eigen::Matrix3d cofactor(const Eigen::Matrix3d& T) {
  Eigen::Matrix3d C;
  C.col(0) = T.col(1).cross(T.col(2));
  C.col(1) = T.col(2).cross(T.col(0));
  C.col(2) = T.col(0).cross(T.col(1));
  return C;
}
inline Eigen::Matrix2d cofactor(const Eigen::Matrix2d& T) {
  Eigen::Matrix2d C;
  C << T(1, 1), -T(1, 0), -T(0, 1), T(0, 0);
  return C;
}

template <class Kernel>
class KernelMetric final : public ShapeMetric {
 public:
  std::string_view name() const override { return Kernel::kName; }
  std::string_view formula() const override { return Kernel::kFormula; }
  std::optional<double> default_floor(double p) const override {
    if constexpr (requires { Kernel::default_floor(p); }) return Kernel::default_floor(p);
    else return std::nullopt;
  }

  double corner(const Eigen::Matrix3d& T, Eigen::Matrix3d* g) const override {
    M3<double> m;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) m.c[j][i] = T(i, j);
    const CornerTerms<double> t = corner_terms(m);
    if (!(t.tau > 0.0)) return kInfinity;
    M3<double> d;
    const double mu = Kernel::template mu3<double>(t, g ? &d : nullptr);
    if (g)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) (*g)(i, j) = d.c[j][i];
    return mu;
  }
  double corner(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) const override { return Kernel::mu2(T, g); }

  double hex_sum(const double* x, double corner_floor, double* grad) const override {
    alignas(64) double soa[24];
    for (int k = 0; k < 8; ++k)
      for (int d = 0; d < 3; ++d) soa[8 * d + k] = x[3 * k + d];
    return hex_sum_lanes(soa, corner_floor, grad, nullptr, Power{});
  }
  double hex_sum_soa(const double* x, double corner_floor, double* grad, CellStats* stats, Power power) const override {
    return hex_sum_lanes(x, corner_floor, grad, stats, power);
  }

  double quad_sum(const double* x, double corner_floor, double* grad) const override {
    return quad_sum_power(x, corner_floor, Power{}, grad);
  }

  double hex_max_corner_soa(const double* x) const override {
    const CornerTerms<Lanes> t = corner_terms(hex_corner_matrices(x));
    if (!(t.tau > 0.0).all()) return kInfinity;
    return Kernel::template mu3<Lanes>(t, nullptr).maxCoeff();
  }

  double quad_max_corner(const double* x) const override {
    QuadCorners c;
    if (!quad_corners(x, c, false)) return kInfinity;
    return std::max(std::max(c.mu[0], c.mu[1]), std::max(c.mu[2], c.mu[3]));
  }

  double quad_sum_power(const double* x, double corner_floor, Power power, double* grad) const override {
    QuadCorners c;
    if (!quad_corners(x, c, grad != nullptr)) return kInfinity;
    if (grad) std::fill(grad, grad + 12, 0.0);
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double mu = c.mu[k];
      if (mu <= corner_floor) {
        sum += power.exponent == 1.0 ? corner_floor / power.scale : std::pow(corner_floor / power.scale, power.exponent);
        continue;
      }
      double factor = 1.0 / power.scale;
      if (power.exponent == 1.0) {
        sum += mu / power.scale;
      } else {
        const double term = std::pow(mu / power.scale, power.exponent);
        sum += term;
        factor = power.exponent * term / mu;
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

 private:
  // The four corners of a quad in its own plane: frame (u, v) with u x v = n, mu and d mu / dT.
  struct QuadCorners {
    Eigen::Vector3d u, v;
    double mu[4];
    Eigen::Matrix2d g[4];
  };

  static bool quad_corners(const double* x, QuadCorners& c, bool with_gradient) {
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
      c.mu[k] = Kernel::mu2(T, with_gradient ? &c.g[k] : nullptr);
      if (!(c.mu[k] < kInfinity)) return false;
    }
    return true;
  }

  // All eight corners at once, corner k in lane k. x is SoA (x[8 d + k] is coordinate d of node
  // k), grad node by node (grad[3 k + d]), so a node's gradient sits in one cache line. Edge j of corner k goes to node kHexCornerNeighbors[k][j]; for each j that map
  // is a permutation of the nodes, so the gradient gathers back with its inverse.
  static double hex_sum_lanes(const double* x, double corner_floor, double* grad, CellStats* stats, Power power) {
    const CornerTerms<Lanes> t = corner_terms(hex_corner_matrices(x));
    if (stats) *stats = cell_stats(t);
    if (!(t.tau > 0.0).all()) return kInfinity;
    M3<Lanes> g;
    const Lanes mu = Kernel::template mu3<Lanes>(t, grad ? &g : nullptr);
    const auto keep = mu > corner_floor;
    const Lanes floored = keep.select(mu, Lanes::Constant(corner_floor)) / power.scale;
    Lanes factor = keep.select(Lanes::Constant(1.0 / power.scale), Lanes::Zero());
    double sum;
    if (power.exponent == 1.0) {
      sum = floored.sum();
    } else {
      const Lanes terms = (power.exponent * floored.log()).exp();
      sum = terms.sum();
      factor = keep.select(power.exponent * terms / mu, Lanes::Zero());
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
};

}  // namespace hexshape::metrics
