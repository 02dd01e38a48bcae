#pragma once
// Element builders shared by the metric tests.
#include "mesh/generators.hpp"

#include <Eigen/Geometry>

namespace hexshape::testing {

inline Eigen::Matrix<double, 3, 8> unit_cube() {
  Eigen::Matrix<double, 3, 8> x;
  x << 0, 1, 1, 0, 0, 1, 1, 0,  //
      0, 0, 1, 1, 0, 0, 1, 1,   //
      0, 0, 0, 0, 1, 1, 1, 1;
  return x;
}

inline Eigen::Matrix<double, 3, 4> unit_square() {
  Eigen::Matrix<double, 3, 4> x;
  x << 0, 1, 1, 0,  //
      0, 0, 1, 1,   //
      0, 0, 0, 0;
  return x;
}

inline Eigen::Matrix3d random_rotation(mesh::SplitMix64& rng) {
  Eigen::Quaterniond q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  q.normalize();
  return q.toRotationMatrix();
}

// A cube with every node moved by up to `amplitude` per coordinate; untangled for amplitude < 0.25.
inline Eigen::Matrix<double, 3, 8> random_hex(mesh::SplitMix64& rng, double amplitude) {
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  for (int i = 0; i < 8; ++i)
    for (int d = 0; d < 3; ++d) x(d, i) += rng.uniform(-amplitude, amplitude);
  return x;
}

// A square with nodes moved in its plane, then placed in a random plane of 3D space.
inline Eigen::Matrix<double, 3, 4> random_planar_quad(mesh::SplitMix64& rng, double amplitude) {
  Eigen::Matrix<double, 3, 4> x = unit_square();
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 2; ++d) x(d, i) += rng.uniform(-amplitude, amplitude);
  const Eigen::Matrix3d R = random_rotation(rng);
  const Eigen::Vector3d t(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
  return (R * x).colwise() + t;
}

}  // namespace hexshape::testing
