#pragma once
// One cell's coordinates as the shape problem and its node-by-node view gather them: hexes in
// the metrics' structure-of-arrays layout (all x, then all y, then all z), quads node by node.
// And the quad test both use against whole-quad mirroring: quads are measured in their own
// plane, where a quad mirrored as a whole looks as good as the original; against its starting
// normal every corner area of such a quad is negative.
#include "mesh/element_geometry.hpp"
#include "metrics/quality.hpp"

#include <Eigen/Geometry>

namespace hexshape::optimizers {

// Where coordinate d of corner k sits in a cell's coordinate buffer.
template <int K>
constexpr int at(int k, int d) {
  return K == 8 ? 8 * d + k : 3 * k + d;
}

template <int K>
Eigen::Matrix<double, 3, K> as_matrix(const double* xc) {
  Eigen::Matrix<double, 3, K> m;
  for (int k = 0; k < K; ++k)
    for (int d = 0; d < 3; ++d) m(d, k) = xc[at<K>(k, d)];
  return m;
}

template <int K>
metrics::ElementQuality quality_of(const double* xc) {
  if constexpr (K == 8) return metrics::hex_quality_soa(xc);
  else return metrics::quad_quality(as_matrix<4>(xc));
}

// A quad with a corner area <= 0 along the normal it started with.
inline bool quad_flipped(const double* xc, const Eigen::Vector3d& normal) {
  const Eigen::Matrix<double, 3, 4> m = as_matrix<4>(xc);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d e1 = m.col(mesh::kQuadCornerNeighbors[k][0]) - m.col(k);
    const Eigen::Vector3d e2 = m.col(mesh::kQuadCornerNeighbors[k][1]) - m.col(k);
    if (!(e1.cross(e2).dot(normal) > 0.0)) return true;
  }
  return false;
}

}  // namespace hexshape::optimizers
