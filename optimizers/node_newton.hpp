#pragma once
// The local problem of one free node of a hex mesh under the condition metric: the sum of the
// floored, powered corner distortions that depend on the node, its gradient and its 3x3 Hessian
// with respect to the node's position, in closed form (for newton-colour).
//
// Corner c of a hex has T = [x_a - x_c, x_b - x_c, x_d - x_c] ((a, b, d) = kHexCornerNeighbors[c])
// and mu = |T|^2 |T^-1|^2 / 9. Moving node i by delta changes T by a rank-one term delta b^t:
// b = -(1, 1, 1) at i's own corner, b = e_j at the corner whose edge j ends at i; the other four
// corners of the hex do not change. With f = |T|^2, g = |T^-1|^2, S = T^-1, w = S^t b, P = S^t S,
// q = P w, and Sherman-Morrison for (T + delta b^t)^-1, to second order in delta:
//   f(delta) = f + 2 (T b).delta + |b|^2 |delta|^2                      (exact)
//   g(delta) = g - 2 q.delta + delta^t (|w|^2 P + q w^t + w q^t) delta
// so grad mu = (f grad g + g grad f) / 9, hess mu = (f hess g + g hess f + grad f grad g^t +
// grad g grad f^t) / 9. The floor and power of the objective are applied by the chain rule:
// term = (max(mu, floor) / scale)^e.
//
// Values are divided by 8 (corners per hex), as the Problem's element contribution is, so
// differences of node_value equal differences of NodeNeighbourhood::local_value.
#include "mesh/element_geometry.hpp"
#include "metrics/element_objective.hpp"

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace hexshape::optimizers {

struct NodeModel {
  double floor = 0.0;
  metrics::Power power;
};

// The corners of a hex whose T moves with node k: (corner, edge index j) with j = 3 for k's own
// corner, j < 3 for the corner whose edge j ends at k.
struct AffectedCorners {
  int corner[4];
  int edge[4];
};

inline AffectedCorners affected_corners(int k) {
  AffectedCorners a{};
  a.corner[0] = k;
  a.edge[0] = 3;
  int n = 1;
  for (int m = 0; m < 8; ++m)
    for (int j = 0; j < 3; ++j)
      if (mesh::kHexCornerNeighbors[m][j] == k) {
        a.corner[n] = m;
        a.edge[n] = j;
        ++n;
      }
  return a;
}

// One powered corner term of corner `corner` of a hex with node positions X (3 x 8, columns by
// local node); with grad/hess, their derivatives with respect to the position of the node that
// moves (b as above, from `edge`) are added. Returns +infinity when det T <= 0.
inline double corner_term(const NodeModel& model, const Eigen::Matrix<double, 3, 8>& X, int corner, int edge,
                          Eigen::Vector3d* grad, Eigen::Matrix3d* hess) {
  const int* nb = mesh::kHexCornerNeighbors[corner];
  Eigen::Matrix3d T;
  for (int j = 0; j < 3; ++j) T.col(j) = X.col(nb[j]) - X.col(corner);
  const double tau = T.determinant();
  if (!(tau > 0.0)) return std::numeric_limits<double>::infinity();
  Eigen::Matrix3d cof;
  cof.col(0) = T.col(1).cross(T.col(2));
  cof.col(1) = T.col(2).cross(T.col(0));
  cof.col(2) = T.col(0).cross(T.col(1));
  const double f = T.squaredNorm();
  const double g = cof.squaredNorm() / (tau * tau);
  const double mu = f * g / 9.0;
  const double s = model.power.scale, e = model.power.exponent;
  if (!(mu > model.floor)) return (e == 1.0 ? model.floor / s : std::pow(model.floor / s, e)) / 8.0;
  const double term = e == 1.0 ? mu / s : std::pow(mu / s, e);
  if (!grad) return term / 8.0;

  // S = T^-1 = cof^t / tau.
  const Eigen::Matrix3d S = cof.transpose() / tau;
  Eigen::Vector3d Tb, w;
  double bb;
  if (edge == 3) {
    Tb = -(T.col(0) + T.col(1) + T.col(2));
    w = -(S.row(0) + S.row(1) + S.row(2)).transpose();
    bb = 3.0;
  } else {
    Tb = T.col(edge);
    w = S.row(edge).transpose();
    bb = 1.0;
  }
  const Eigen::Matrix3d P = S.transpose() * S;
  const Eigen::Vector3d q = P * w;
  const Eigen::Vector3d df = 2.0 * Tb;
  const Eigen::Vector3d dg = -2.0 * q;
  const Eigen::Matrix3d qw = q * w.transpose();
  const Eigen::Matrix3d hg = 2.0 * w.squaredNorm() * P + 2.0 * (qw + qw.transpose());
  const Eigen::Vector3d dmu = (f * dg + g * df) / 9.0;
  const Eigen::Matrix3d dfdg = df * dg.transpose();
  Eigen::Matrix3d hmu = (f * hg + dfdg + dfdg.transpose()) / 9.0;
  hmu.diagonal().array() += g * 2.0 * bb / 9.0;
  // term = (mu / s)^e: d term = e term / mu d mu, d2 term = e term / mu (d2 mu + (e - 1) / mu d mu d mu^t).
  const double d1 = e * term / mu;
  *grad += d1 * dmu / 8.0;
  if (hess) {
    Eigen::Matrix3d h = d1 * hmu;
    if (e != 1.0) h += (d1 * (e - 1.0) / mu) * dmu * dmu.transpose();
    *hess += h / 8.0;
  }
  return term / 8.0;
}

}  // namespace hexshape::optimizers
