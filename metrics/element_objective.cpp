#include "metrics/element_objective.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/error.hpp"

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

// The quad's own plane frame (u, v) and its four corner matrices A_k in it; false when the quad
// has no normal.
bool quad_frame(const double* x, Eigen::Vector3d& u, Eigen::Vector3d& v, Eigen::Matrix2d* A) {
  using V = Eigen::Vector3d;
  const Eigen::Map<const Eigen::Matrix<double, 3, 4>> X(x);
  const V n = mesh::quad_normal(X);
  if (n.squaredNorm() == 0.0) return false;
  u = (X.col(1) - X.col(0)) - (X.col(1) - X.col(0)).dot(n) * n;
  if (u.norm() == 0.0) u = n.unitOrthogonal();
  u.normalize();
  v = n.cross(u);
  for (int k = 0; k < 4; ++k) {
    const V e1 = X.col(mesh::kQuadCornerNeighbors[k][0]) - X.col(k);
    const V e2 = X.col(mesh::kQuadCornerNeighbors[k][1]) - X.col(k);
    A[k] << e1.dot(u), e2.dot(u), e1.dot(v), e2.dot(v);
  }
  return true;
}

// With a target, T_k = A_k W_k^-1 and the gradients returned are d mu / dA_k = d mu / dT_k W_k^-T.
bool quad_corners(const ShapeMetric& metric, const double* x, QuadCorners& c, bool with_gradient,
                  const QuadTarget* target = nullptr) {
  Eigen::Matrix2d T[4];
  if (!quad_frame(x, c.u, c.v, T)) return false;
  if (target)
    for (int k = 0; k < 4; ++k) T[k] = (T[k] * target->inverse[k]).eval();
  metric.quad_corners(T, c.mu, with_gradient ? c.g : nullptr);
  for (int k = 0; k < 4; ++k)
    if (!(c.mu[k] < kInf)) return false;
  if (target && with_gradient)
    for (int k = 0; k < 4; ++k) c.g[k] = (c.g[k] * target->inverse[k].transpose()).eval();
  return true;
}

// T = A W^-1 lane by lane: T.c[j][i] = sum_m A.c[m][i] W^-1(m, j).
HEXSHAPE_INLINE M3<Lanes> times_target(const M3<Lanes>& A, const HexTarget& w) {
  M3<Lanes> T;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) T.c[j][i] = A.c[0][i] * w.inverse[0][j] + A.c[1][i] * w.inverse[1][j] + A.c[2][i] * w.inverse[2][j];
  return T;
}

// d mu / dA = d mu / dT W^-T: G_A.c[m][i] = sum_j G_T.c[j][i] W^-1(m, j).
HEXSHAPE_INLINE void times_target_transpose(M3<Lanes>& g, const HexTarget& w) {
  const M3<Lanes> gT = g;
  for (int m = 0; m < 3; ++m)
    for (int i = 0; i < 3; ++i) g.c[m][i] = gT.c[0][i] * w.inverse[m][0] + gT.c[1][i] * w.inverse[m][1] + gT.c[2][i] * w.inverse[m][2];
}

// x^n lane by lane for a whole n >= 2, and x^(n-1) beside it (the gradient's factor): binary
// powering of x^(n-1), then one more product.
HEXSHAPE_INLINE void whole_power(const Lanes& x, int n, Lanes& xn, Lanes& xn1) {
  Lanes base = x;
  xn1 = Lanes::Ones();
  for (int m = n - 1; m > 0; m >>= 1) {
    if (m & 1) xn1 *= base;
    if (m > 1) base *= base;
  }
  xn = xn1 * x;
}

// Parametric coordinates of the unit cube's (square's) nodes, VTK order.
constexpr int kHexParam[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
constexpr int kQuadParam[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};

}  // namespace

// All eight corners at once, corner k in lane k. Edge j of corner k goes to node
// kHexCornerNeighbors[k][j]; for each j that map is a permutation of the nodes, so the gradient
// gathers back with its inverse.
double ElementObjective::hex_soa(const double* x, double* grad, CellStats* stats, const HexTarget* target) const {
  CornerTerms<Lanes> t;
  if (target) {
    const M3<Lanes> A = hex_corner_matrices(x);
    if (stats) *stats = cell_stats(corner_terms(A));
    t = corner_terms(times_target(A, *target));
  } else {
    t = corner_terms(hex_corner_matrices(x));
    if (stats) *stats = cell_stats(t);
  }
  if (!(t.tau > 0.0).all()) return kInf;
  M3<Lanes> g;
  const Lanes mu = metric_->hex_corners(t, grad ? &g : nullptr);
  if (target && grad) times_target_transpose(g, *target);
  const auto keep = mu > floor_;
  const Lanes kept = keep.select(mu, Lanes::Constant(floor_));
  Lanes factor;
  double sum;
  if (power_.exponent == 1.0) {
    // The paper's F has scale 1: no division of eight lanes per cell for it.
    sum = power_.scale == 1.0 ? kept.sum() : Lanes(kept / power_.scale).sum();
    factor = keep.select(Lanes::Constant(1.0 / power_.scale), Lanes::Zero());
  } else if (integer_exponent_ > 0) {
    // (mu/s)^n and its derivative n (mu/s)^(n-1) / s, zero where floored.
    const double inverse_scale = 1.0 / power_.scale;
    Lanes terms, below;
    whole_power(kept * inverse_scale, integer_exponent_, terms, below);
    sum = terms.sum();
    factor = keep.select((power_.exponent * inverse_scale) * below, Lanes::Zero());
  } else {
    const Lanes terms = (power_.exponent * Lanes(kept / power_.scale).log()).exp();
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

double ElementObjective::hex(const double* x, double* grad, const HexTarget* target) const {
  alignas(64) double soa[24];
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) soa[8 * d + k] = x[3 * k + d];
  return hex_soa(soa, grad, nullptr, target);
}

double ElementObjective::quad(const double* x, double* grad, const QuadTarget* target) const {
  QuadCorners c;
  if (!quad_corners(*metric_, x, c, grad != nullptr, target)) return kInf;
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

double ElementObjective::hex_max_corner_soa(const double* x, const HexTarget* target) const {
  const CornerTerms<Lanes> t =
      corner_terms(target ? times_target(hex_corner_matrices(x), *target) : hex_corner_matrices(x));
  if (!(t.tau > 0.0).all()) return kInf;
  return metric_->hex_corners(t, nullptr).maxCoeff();
}

double ElementObjective::quad_max_corner(const double* x, const QuadTarget* target) const {
  QuadCorners c;
  if (!quad_corners(*metric_, x, c, false, target)) return kInf;
  return std::max(std::max(c.mu[0], c.mu[1]), std::max(c.mu[2], c.mu[3]));
}

TargetCondition hex_target_condition_soa(const double* x, const HexTarget& target) {
  const CornerTerms<Lanes> t = corner_terms(times_target(hex_corner_matrices(x), target));
  if (!(t.tau > 0.0).all()) return {kInf, kInf};
  const Lanes kappa2 = t.a * t.b / (t.tau * t.tau);  // 9 (kappa/3)^2
  double worst = kappa2[0], sum = kappa2[0];
  for (int k = 1; k < 8; ++k) {
    worst = std::max(worst, kappa2[k]);
    sum += kappa2[k];
  }
  return {std::sqrt(worst) / 3.0, std::sqrt(sum / 8.0) / 3.0};
}

TargetCondition quad_target_condition(const double* x, const QuadTarget& target) {
  Eigen::Vector3d u, v;
  Eigen::Matrix2d A[4];
  if (!quad_frame(x, u, v, A)) return {kInf, kInf};
  double worst = 0.0, sum = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Matrix2d T = A[k] * target.inverse[k];
    const double tau = T.determinant();
    if (!(tau > 0.0)) return {kInf, kInf};
    const double kappa2 = T.squaredNorm() * T.squaredNorm() / (tau * tau);  // |T|^2 |T^-1|^2 = 4 (kappa/2)^2
    worst = std::max(worst, kappa2);
    sum += kappa2;
  }
  return {std::sqrt(worst) / 2.0, std::sqrt(sum / 4.0) / 2.0};
}

std::string to_string(TargetKind t) { return t == TargetKind::kIdeal ? "ideal" : "initial"; }

TargetKind parse_target_kind(const std::string& text) {
  if (text == "ideal") return TargetKind::kIdeal;
  if (text == "initial") return TargetKind::kInitial;
  throw InputError("unknown target '" + text + "' (known: ideal, initial)");
}

HexTarget identity_hex_target() {
  HexTarget w;
  for (int m = 0; m < 3; ++m)
    for (int j = 0; j < 3; ++j) w.inverse[m][j] = Lanes::Constant(m == j ? 1.0 : 0.0);
  return w;
}

QuadTarget identity_quad_target() {
  QuadTarget w;
  for (auto& m : w.inverse) m.setIdentity();
  return w;
}

// W_k^-1 = s E_k^-1 J_c^-1 with s = det(J_c)^(1/3) (det W_k = det E_k = 1); E_k^-1 = E_k^T,
// E_k being a rotation of the unit cube's axes.
HexTarget initial_hex_target_soa(const double* x) {
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();  // d x / d xi at the centre: 1/4 sum_n (2 xi_n - 1) x_n
  for (int n = 0; n < 8; ++n)
    for (int i = 0; i < 3; ++i)
      for (int d = 0; d < 3; ++d) J(d, i) += 0.25 * (2 * kHexParam[n][i] - 1) * x[8 * d + n];
  const double det = J.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) return identity_hex_target();
  const Eigen::Matrix3d Jinv = std::cbrt(det) * J.inverse();
  HexTarget w;
  for (int k = 0; k < 8; ++k) {
    Eigen::Matrix3d E;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) E(i, j) = kHexParam[mesh::kHexCornerNeighbors[k][j]][i] - kHexParam[k][i];
    const Eigen::Matrix3d Winv = E.transpose() * Jinv;
    for (int m = 0; m < 3; ++m)
      for (int j = 0; j < 3; ++j) w.inverse[m][j][k] = Winv(m, j);
  }
  return w;
}

QuadTarget initial_quad_target(const double* x) {
  Eigen::Vector3d u, v;
  Eigen::Matrix2d A[4];
  if (!quad_frame(x, u, v, A)) return identity_quad_target();
  const Eigen::Map<const Eigen::Matrix<double, 3, 4>> X(x);
  Eigen::Matrix2d J = Eigen::Matrix2d::Zero();  // in the quad's frame: 1/2 sum_n (2 xi_n - 1) x_n
  for (int n = 0; n < 4; ++n)
    for (int i = 0; i < 2; ++i) {
      const double c = 0.5 * (2 * kQuadParam[n][i] - 1);
      J(0, i) += c * X.col(n).dot(u);
      J(1, i) += c * X.col(n).dot(v);
    }
  const double det = J.determinant();
  if (!(det > 0.0) || !std::isfinite(det)) return identity_quad_target();
  const Eigen::Matrix2d Jinv = std::sqrt(det) * J.inverse();
  QuadTarget w;
  for (int k = 0; k < 4; ++k) {
    Eigen::Matrix2d E;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) E(i, j) = kQuadParam[mesh::kQuadCornerNeighbors[k][j]][i] - kQuadParam[k][i];
    w.inverse[k] = E.transpose() * Jinv;
  }
  return w;
}

}  // namespace hexshape::metrics
