// The scaled-Jacobian objective, mu = 1 / (corner scaled Jacobian): hand-derived values, the
// corner SJ straight from its definition, invariances, and its gradient against central
// differences, for hex and quad corners.
#include "metrics/registry.hpp"
#include "tests/metrics/metric_test_util.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

const auto kMetric = [] { return metrics::make_metric("scaled-jacobian"); };

// det of the unit edge vectors, from the definition.
double corner_sj(const Eigen::Matrix3d& T) {
  Eigen::Matrix3d U;
  for (int j = 0; j < 3; ++j) U.col(j) = T.col(j).normalized();
  return U.determinant();
}

Eigen::Matrix3d random_corner(mesh::SplitMix64& rng) {
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T(i, j) += rng.uniform(-0.45, 0.45);
  return T;
}

TEST(ScaledJacobianMetric, IsOneOnEveryBoxCornerAndTheInverseSjOtherwise) {
  const auto m = kMetric();
  EXPECT_DOUBLE_EQ(m->corner(Eigen::Matrix3d(Eigen::Vector3d(2.0, 1.0, 0.1).asDiagonal()), nullptr), 1.0);
  EXPECT_DOUBLE_EQ(m->corner(Eigen::Matrix2d(Eigen::Vector2d(5.0, 0.2).asDiagonal()), nullptr), 1.0);
  // Sheared: edges (1,0,0), (s,1,0), (0,0,1): lengths 1, sqrt(1 + s^2), 1 and det 1.
  const double s = 0.75;
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 1) = s;
  EXPECT_NEAR(m->corner(T, nullptr), std::sqrt(1 + s * s), 1e-15);
  mesh::SplitMix64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d R = random_corner(rng);
    const double sj = corner_sj(R);
    ASSERT_GT(sj, 0.0);
    EXPECT_NEAR(m->corner(R, nullptr), 1.0 / sj, 1e-12 / sj);
    EXPECT_GE(m->corner(R, nullptr), 1.0);
  }
  EXPECT_TRUE(std::isinf(m->corner(Eigen::Matrix3d(-Eigen::Matrix3d::Identity()), nullptr)));
  EXPECT_TRUE(std::isinf(m->corner(Eigen::Matrix2d(Eigen::Vector2d(1.0, -1.0).asDiagonal()), nullptr)));
}

TEST(ScaledJacobianMetric, IsInvariantUnderRotationAndScalingAndStretchingAlongEdges) {
  const auto m = kMetric();
  mesh::SplitMix64 rng(6);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3d T = random_corner(rng);
    const double mu = m->corner(T, nullptr);
    const Eigen::Matrix3d Q = random_rotation(rng);
    EXPECT_NEAR(m->corner(Eigen::Matrix3d(rng.uniform(0.1, 10.0) * Q * T), nullptr), mu, 1e-12 * mu);
    // Each edge scaled on its own: the unit edge vectors do not change.
    const Eigen::Matrix3d D = Eigen::Vector3d(rng.uniform(0.1, 10), rng.uniform(0.1, 10), rng.uniform(0.1, 10)).asDiagonal();
    EXPECT_NEAR(m->corner(Eigen::Matrix3d(T * D), nullptr), mu, 1e-12 * mu);
  }
}

TEST(ScaledJacobianMetric, GradientMatchesCentralDifferences) {
  const auto m = kMetric();
  mesh::SplitMix64 rng(7);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d T = random_corner(rng);
    Eigen::Matrix3d g;
    m->corner(T, &g);
    for (int i = 0; i < 9; ++i) {
      Eigen::Matrix3d p = T, q = T;
      p.data()[i] += h;
      q.data()[i] -= h;
      const double fd = (m->corner(p, nullptr) - m->corner(q, nullptr)) / (2 * h);
      ASSERT_NEAR(g.data()[i], fd, 1e-7 * std::max(1.0, g.cwiseAbs().maxCoeff())) << "trial " << trial << " entry " << i;
    }
    Eigen::Matrix2d T2 = T.topLeftCorner<2, 2>(), g2;
    if (!(T2.determinant() > 0)) continue;
    m->corner(T2, &g2);
    for (int i = 0; i < 4; ++i) {
      Eigen::Matrix2d p = T2, q = T2;
      p.data()[i] += h;
      q.data()[i] -= h;
      const double fd = (m->corner(p, nullptr) - m->corner(q, nullptr)) / (2 * h);
      ASSERT_NEAR(g2.data()[i], fd, 1e-7 * std::max(1.0, g2.cwiseAbs().maxCoeff())) << "quad trial " << trial;
    }
  }
}

}  // namespace
}  // namespace hexshape::testing
