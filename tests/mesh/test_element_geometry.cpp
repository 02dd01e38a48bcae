// Corner determinants, quad normals and the hex face table on elements whose values follow
// from their shape: boxes, mirrored boxes, squares in other planes, a bow-tie.
#include "mesh/element_geometry.hpp"
#include "mesh/generators.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace hexshape::testing {
namespace {

Eigen::Matrix<double, 3, 8> box(double a, double b, double c) {
  const mesh::HexMesh m = mesh::structured_box(1, 1, 1, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(a, b, c));
  return mesh::cell_points(m, 0);
}

TEST(ElementGeometry, BoxCornerDeterminantsAreTheVolume) {
  for (double det : mesh::hex_corner_determinants(box(1, 1, 1))) EXPECT_DOUBLE_EQ(det, 1.0);
  for (double det : mesh::hex_corner_determinants(box(2, 3, 0.5))) EXPECT_DOUBLE_EQ(det, 3.0);
  EXPECT_FALSE(mesh::cell_tangled(box(2, 3, 0.5)));
  Eigen::Matrix<double, 3, 8> mirrored = box(1, 1, 1);
  mirrored.row(2) *= -1.0;  // a reflection turns every corner inside out
  for (double det : mesh::hex_corner_determinants(mirrored)) EXPECT_DOUBLE_EQ(det, -1.0);
  EXPECT_TRUE(mesh::cell_tangled(mirrored));
  Eigen::Matrix<double, 3, 8> flat = box(1, 1, 1);
  flat.row(2).setZero();
  EXPECT_TRUE(mesh::cell_tangled(flat));
}

TEST(ElementGeometry, HexFacesPointOutward) {
  const Eigen::Matrix<double, 3, 8> x = box(1, 2, 3);
  const Eigen::Vector3d centre = x.rowwise().mean();
  for (const auto& face : mesh::kHexFaces) {
    Eigen::Matrix<double, 3, 4> q;
    for (int k = 0; k < 4; ++k) q.col(k) = x.col(face[k]);
    EXPECT_GT(mesh::quad_normal(q).dot(q.rowwise().mean() - centre), 0.0);
  }
}

TEST(ElementGeometry, QuadsInAnyPlane) {
  const mesh::QuadMesh square = mesh::structured_rectangle(1, 1, Eigen::Vector2d(0, 0), Eigen::Vector2d(2, 1));
  Eigen::Matrix<double, 3, 4> x = mesh::cell_points(square, 0);
  EXPECT_TRUE((mesh::quad_normal(x).array() == Eigen::Array3d(0, 0, 1)).all());
  for (double det : mesh::quad_corner_determinants(x)) EXPECT_DOUBLE_EQ(det, 2.0);
  // The same rectangle turned into the plane x = 5: same determinants, normal along x.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix<double, 3, 4> y = (turn * x).colwise() + Eigen::Vector3d(5, 0, 0);
  EXPECT_NEAR(std::abs(mesh::quad_normal(y).x()), 1.0, 1e-15);
  for (double det : mesh::quad_corner_determinants(y)) EXPECT_NEAR(det, 2.0, 1e-14);
  EXPECT_FALSE(mesh::cell_tangled(y));
  Eigen::Matrix<double, 3, 4> bow = x;
  bow.col(2).swap(bow.col(3));
  EXPECT_TRUE(mesh::cell_tangled(bow));
  EXPECT_TRUE((mesh::quad_normal(Eigen::Matrix<double, 3, 4>::Zero()).array() == 0.0).all());
}

}  // namespace
}  // namespace hexshape::testing
