#include "mesh/element_geometry.hpp"

#include <Eigen/Geometry>

namespace hexshape::mesh {

Eigen::Vector3d quad_normal(const Eigen::Matrix<double, 3, 4>& x) {
  const Eigen::Vector3d n = (x.col(2) - x.col(0)).cross(x.col(3) - x.col(1));
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

std::array<double, 8> hex_corner_determinants(const Eigen::Matrix<double, 3, 8>& x) {
  std::array<double, 8> det{};
  for (int k = 0; k < 8; ++k) {
    const auto& nb = kHexCornerNeighbors[k];
    const Eigen::Vector3d e1 = x.col(nb[0]) - x.col(k);
    const Eigen::Vector3d e2 = x.col(nb[1]) - x.col(k);
    const Eigen::Vector3d e3 = x.col(nb[2]) - x.col(k);
    det[k] = e1.dot(e2.cross(e3));
  }
  return det;
}

std::array<double, 4> quad_corner_determinants(const Eigen::Matrix<double, 3, 4>& x) {
  const Eigen::Vector3d n = quad_normal(x);
  std::array<double, 4> det{};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d e1 = x.col(kQuadCornerNeighbors[k][0]) - x.col(k);
    const Eigen::Vector3d e2 = x.col(kQuadCornerNeighbors[k][1]) - x.col(k);
    det[k] = e1.cross(e2).dot(n);
  }
  return det;
}

bool cell_tangled(const Eigen::Matrix<double, 3, 8>& x) {
  for (double d : hex_corner_determinants(x))
    if (!(d > 0.0)) return true;
  return false;
}

bool cell_tangled(const Eigen::Matrix<double, 3, 4>& x) {
  for (double d : quad_corner_determinants(x))
    if (!(d > 0.0)) return true;
  return false;
}

}  // namespace hexshape::mesh
