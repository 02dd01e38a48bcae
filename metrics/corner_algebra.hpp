#pragma once
// 3x3 corner-matrix algebra written once for two scalar types: double (one corner) and Lanes,
// eight doubles holding the eight corners of a hex in SIMD lanes (one AVX-512 register), so the
// metric kernels below run all corners of an element at once. Column j of T is an edge vector.
#include <Eigen/Core>

#include "mesh/element_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hexshape::metrics {

using Lanes = Eigen::Array<double, 8, 1>;

// These helpers sit in the optimizers' innermost loop; GCC otherwise keeps some of them as calls
// that pass eight-lane arrays through memory.
#define HEXSHAPE_INLINE [[gnu::always_inline]] inline

template <class S>
struct M3 {
  S c[3][3];  // c[j][i]: row i of column j
};

inline double lane_sqrt(double v) { return std::sqrt(v); }
inline Lanes lane_sqrt(const Lanes& v) { return v.sqrt(); }
// v^(2/3) and v^(4/3) for v > 0 (other lanes are masked by the caller).
inline double pow_two_thirds(double v) { return std::cbrt(v * v); }
inline Lanes pow_two_thirds(const Lanes& v) { return ((2.0 / 3.0) * v.log()).exp(); }

template <class S>
HEXSHAPE_INLINE S dot(const S* u, const S* v) {
  return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

template <class S>
HEXSHAPE_INLINE void cross(const S* u, const S* v, S* out) {
  out[0] = u[1] * v[2] - u[2] * v[1];
  out[1] = u[2] * v[0] - u[0] * v[2];
  out[2] = u[0] * v[1] - u[1] * v[0];
}

// The same lane by lane: GCC 12 keeps Eigen's assignment of `a * b - c * d` on eight lanes as an
// out-of-line call (9 % of an optimize run's samples at 100^3, perf); plain loops over the lanes
// vectorize in place. The compiler may fuse a product and the difference here (FMA), which
// Eigen's packet calls did not, so results can differ in the last bits.
HEXSHAPE_INLINE void cross(const Lanes* u, const Lanes* v, Lanes* out) {
  const double *u0 = u[0].data(), *u1 = u[1].data(), *u2 = u[2].data();
  const double *v0 = v[0].data(), *v1 = v[1].data(), *v2 = v[2].data();
  double *o0 = out[0].data(), *o1 = out[1].data(), *o2 = out[2].data();
  for (int k = 0; k < 8; ++k) {
    o0[k] = u1[k] * v2[k] - u2[k] * v1[k];
    o1[k] = u2[k] * v0[k] - u0[k] * v2[k];
    o2[k] = u0[k] * v1[k] - u1[k] * v0[k];
  }
}

// What every metric needs at a corner: T, its cofactor C (column j = d det T / d column j),
// a = |T|^2, b = |C|^2 and tau = det T.
template <class S>
struct CornerTerms {
  M3<S> T, C;
  S a, b, tau;
};

template <class S>
HEXSHAPE_INLINE CornerTerms<S> corner_terms(const M3<S>& T) {
  CornerTerms<S> t;
  t.T = T;
  cross(T.c[1], T.c[2], t.C.c[0]);
  cross(T.c[2], T.c[0], t.C.c[1]);
  cross(T.c[0], T.c[1], t.C.c[2]);
  t.tau = dot(T.c[0], t.C.c[0]);
  t.a = dot(T.c[0], T.c[0]) + dot(T.c[1], T.c[1]) + dot(T.c[2], T.c[2]);
  t.b = dot(t.C.c[0], t.C.c[0]) + dot(t.C.c[1], t.C.c[1]) + dot(t.C.c[2], t.C.c[2]);
  return t;
}

// d |C|^2 / dT = 2 (a T - T T^t T), as out = alpha * (a T - T T^t T) + beta_T T + beta_C C.
template <class S>
HEXSHAPE_INLINE void combine_gradient(const CornerTerms<S>& t, const S& alpha, const S& beta_T, const S& beta_C, M3<S>& out) {
  // G = T^t T (symmetric): G[i][j] = column i . column j.
  S G[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) G[i][j] = G[j][i] = dot(t.T.c[i], t.T.c[j]);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const S tg = t.T.c[0][i] * G[0][j] + t.T.c[1][i] * G[1][j] + t.T.c[2][i] * G[2][j];
      out.c[j][i] = alpha * (t.a * t.T.c[j][i] - tg) + beta_T * t.T.c[j][i] + beta_C * t.C.c[j][i];
    }
}

// out = beta_T T + beta_C C (metrics whose gradient does not involve |C|^2).
template <class S>
HEXSHAPE_INLINE void combine_gradient(const CornerTerms<S>& t, const S& beta_T, const S& beta_C, M3<S>& out) {
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) out.c[j][i] = beta_T * t.T.c[j][i] + beta_C * t.C.c[j][i];
}

// The eight corner matrices of a hex, corner k in lane k, from structure-of-arrays node
// coordinates (x[8 d + k] = coordinate d of node k) and the paper's Table I neighbours.
HEXSHAPE_INLINE M3<Lanes> hex_corner_matrices(const double* x) {
  M3<Lanes> T;
  for (int j = 0; j < 3; ++j)
    for (int d = 0; d < 3; ++d)
      for (int k = 0; k < 8; ++k) T.c[j][d][k] = x[8 * d + mesh::kHexCornerNeighbors[k][j]] - x[8 * d + k];
  return T;
}

}  // namespace hexshape::metrics
