#pragma once
// Turns a metric kernel into a ShapeMetric. A kernel is a struct with
//
//   static constexpr std::string_view kName, kFormula;
//   template <int n> static double mu(const Eigen::Matrix<double, n, n>& T,
//                                     Eigen::Matrix<double, n, n>* dmu_dT);
//
// returning +infinity when det T <= 0. Everything else (corner matrices from node coordinates,
// the floor, the chain rule to node coordinates) is written once here and inlined per kernel.
#include "mesh/element_geometry.hpp"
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

  double corner(const Eigen::Matrix3d& T, Eigen::Matrix3d* g) const override { return Kernel::template mu<3>(T, g); }
  double corner(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) const override { return Kernel::template mu<2>(T, g); }

  double hex_sum(const double* x, double corner_floor, double* grad) const override {
    return hex_sum_inline(x, corner_floor, grad);
  }
  void hex_sums(int n, const double* x, double corner_floor, double* sums, double* grads) const override {
    for (int e = 0; e < n; ++e) sums[e] = hex_sum_inline(x + 24 * e, corner_floor, grads ? grads + 24 * e : nullptr);
  }

  double quad_sum(const double* x, double corner_floor, double* grad) const override {
    using V = Eigen::Vector3d;
    const Eigen::Map<const Eigen::Matrix<double, 3, 4>> X(x);
    const V n = mesh::quad_normal(X);
    if (n.squaredNorm() == 0.0) return kInfinity;
    // An in-plane orthonormal frame (u, v) with u x v = n.
    V u = (X.col(1) - X.col(0)) - (X.col(1) - X.col(0)).dot(n) * n;
    if (u.norm() == 0.0) u = n.unitOrthogonal();
    u.normalize();
    const V v = n.cross(u);
    if (grad) std::fill(grad, grad + 12, 0.0);
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const V e1 = X.col(mesh::kQuadCornerNeighbors[k][0]) - X.col(k);
      const V e2 = X.col(mesh::kQuadCornerNeighbors[k][1]) - X.col(k);
      Eigen::Matrix2d T;
      T << e1.dot(u), e2.dot(u), e1.dot(v), e2.dot(v);
      Eigen::Matrix2d g;
      const double mu = Kernel::template mu<2>(T, grad ? &g : nullptr);
      if (!(mu < kInfinity)) return kInfinity;
      if (mu <= corner_floor) {
        sum += corner_floor;
        continue;
      }
      sum += mu;
      if (!grad) continue;
      const V g1 = g(0, 0) * u + g(1, 0) * v;
      const V g2 = g(0, 1) * u + g(1, 1) * v;
      Eigen::Map<Eigen::Matrix<double, 3, 4>> G(grad);
      G.col(mesh::kQuadCornerNeighbors[k][0]) += g1;
      G.col(mesh::kQuadCornerNeighbors[k][1]) += g2;
      G.col(k) -= g1 + g2;
    }
    return sum;
  }

 private:
  static inline double hex_sum_inline(const double* x, double corner_floor, double* grad) {
    const Eigen::Map<const Eigen::Matrix<double, 3, 8>> X(x);
    Eigen::Matrix<double, 3, 8> G;
    if (grad) G.setZero();
    double sum = 0.0;
    for (int k = 0; k < 8; ++k) {
      const int* nb = mesh::kHexCornerNeighbors[k];
      Eigen::Matrix3d T;
      T.col(0) = X.col(nb[0]) - X.col(k);
      T.col(1) = X.col(nb[1]) - X.col(k);
      T.col(2) = X.col(nb[2]) - X.col(k);
      Eigen::Matrix3d g;
      const double mu = Kernel::template mu<3>(T, grad ? &g : nullptr);
      if (!(mu < kInfinity)) return kInfinity;
      if (mu <= corner_floor) {
        sum += corner_floor;
        continue;
      }
      sum += mu;
      if (!grad) continue;
      G.col(nb[0]) += g.col(0);
      G.col(nb[1]) += g.col(1);
      G.col(nb[2]) += g.col(2);
      G.col(k) -= g.rowwise().sum();
    }
    if (grad) std::copy(G.data(), G.data() + 24, grad);
    return sum;
  }
};

}  // namespace hexshape::metrics
