// Quality measures for reports: ideal elements, hand-derived elements, invariance, tangled
// elements, and the mesh summary.
#include "mesh/generators.hpp"
#include "metrics/quality.hpp"
#include "tests/metrics/metric_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

TEST(Quality, UnitCube) {
  const metrics::ElementQuality q = metrics::hex_quality(unit_cube());
  EXPECT_FALSE(q.tangled);
  EXPECT_DOUBLE_EQ(q.worst_condition, 1.0);
  EXPECT_DOUBLE_EQ(q.rms_condition, 1.0);
  EXPECT_DOUBLE_EQ(q.shape, 1.0);
  EXPECT_DOUBLE_EQ(q.scaled_jacobian, 1.0);
}

TEST(Quality, InvariantUnderSimilarity) {
  mesh::SplitMix64 rng(21);
  for (int trial = 0; trial < 50; ++trial) {
    const auto x = random_hex(rng, 0.2);
    const Eigen::Matrix3d R = random_rotation(rng);
    const double s = std::exp(rng.uniform(-4, 4));
    const Eigen::Vector3d t(rng.uniform(-1e3, 1e3), 0.5, -7.0);
    const auto a = metrics::hex_quality(x);
    const auto b = metrics::hex_quality(((s * R) * x).colwise() + t);
    EXPECT_NEAR(a.worst_condition, b.worst_condition, 1e-9 * a.worst_condition);
    EXPECT_NEAR(a.shape, b.shape, 1e-9);
    EXPECT_NEAR(a.scaled_jacobian, b.scaled_jacobian, 1e-9);
    const auto q = random_planar_quad(rng, 0.2);
    const auto c = metrics::quad_quality(q);
    const auto d = metrics::quad_quality(((s * R) * q).colwise() + t);
    EXPECT_NEAR(c.worst_condition, d.worst_condition, 1e-9 * c.worst_condition);
    EXPECT_NEAR(c.scaled_jacobian, d.scaled_jacobian, 1e-9);
  }
}

// Sheared hex, edges (1,0,0), (s,1,0), (0,0,1): kappa = 3 + s^2 at every corner, so
// worst = rms = (3 + s^2)/3, shape = 9 / (3 + s^2)^2, scaled Jacobian = 1 / sqrt(1 + s^2).
TEST(Quality, ShearedHexByHand) {
  const double s = 1.0;
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  for (int i : {3, 2, 7, 6}) x(0, i) += s;
  const auto q = metrics::hex_quality(x);
  EXPECT_NEAR(q.worst_condition, 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(q.rms_condition, 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(q.shape, 9.0 / 16.0, 1e-14);
  EXPECT_NEAR(q.scaled_jacobian, 1.0 / std::sqrt(2.0), 1e-14);
}

// A hex whose top face is shrunk to half size about its centre (a frustum): the bottom corners
// have T = [(1,0,0) (0,1,0) (0.25,0.25,1)], the top corners T = [(0.5,0,0) (0,0.5,0) (-0.25,-0.25,-1)]
// up to column signs/order. Computed here by hand:
//   bottom: |T|^2 = 3.125, det = 1, cof = [(1,0,-0.25) (0,1,-0.25) (0,0,1)], |cof|^2 = 3.125,
//           kappa/3 = 3.125/3; SJ = 1 / |(0.25,0.25,1)| = 1 / sqrt(1.125).
//   top: worked out in the test body.
TEST(Quality, FrustumByHand) {
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  for (int i = 4; i < 8; ++i) {
    x(0, i) = 0.25 + 0.5 * x(0, i);
    x(1, i) = 0.25 + 0.5 * x(1, i);
  }
  // Bottom corner 0: e1 = (1,0,0), e2 = (0,1,0), e3 = (0.25,0.25,1).
  const double bottom = std::sqrt(3.125 * 3.125) / 3.0;
  // Top corner 4: e1 = x7 - x4 = (0,0.5,0), e2 = x5 - x4 = (0.5,0,0), e3 = x0 - x4 = (-0.25,-0.25,-1).
  // T = [0 .5 -.25; .5 0 -.25; 0 0 -1]; det = 0.25; |T|^2 = 1.625;
  // cofactor columns: e2 x e3 = (0*-1 - 0*-.25, 0*-.25 - .5*-1, .5*-.25 - 0*-.25) = (0, .5, -.125)
  //                   e3 x e1 = (-.25*0 - -1*.5, -1*0 - -.25*0, -.25*.5 - -.25*0) = (.5, 0, -.125)
  //                   e1 x e2 = (.5*0 - 0*0, 0*.5 - 0*0, 0*0 - .5*.5) = (0, 0, -.25)
  // |cof|^2 = .25 + .015625 + .25 + .015625 + .0625 = 0.59375.
  const double top = std::sqrt(1.625 * 0.59375) / (3.0 * 0.25);
  const auto q = metrics::hex_quality(x);
  EXPECT_NEAR(q.worst_condition, std::max(bottom, top), 1e-13);
  EXPECT_NEAR(q.shape, 8.0 / (4 * bottom * bottom + 4 * top * top), 1e-13);
  const double sj_bottom = 1.0 / std::sqrt(1.125);
  const double sj_top = 0.25 / (0.5 * 0.5 * std::sqrt(1.125));
  EXPECT_NEAR(q.scaled_jacobian, std::min(sj_bottom, sj_top), 1e-13);
}

// Trapezoid (0,0) (2,0) (1.5,1) (0.5,1): bottom corners |e1|^2 + |e2|^2 = 5.25, area 2, so
// kappa/2 = 1.3125; top corners 2.25 / (2 * 1) = 1.125.
TEST(Quality, TrapezoidByHand) {
  Eigen::Matrix<double, 3, 4> x;
  x << 0, 2, 1.5, 0.5, 0, 0, 1, 1, 0, 0, 0, 0;
  const auto q = metrics::quad_quality(x);
  EXPECT_NEAR(q.worst_condition, 1.3125, 1e-14);
  EXPECT_NEAR(q.shape, 4.0 / (2 * 1.3125 * 1.3125 + 2 * 1.125 * 1.125), 1e-14);
  EXPECT_NEAR(q.scaled_jacobian, 2.0 / (2.0 * std::sqrt(1.25)), 1e-14);
}

TEST(Quality, TangledElements) {
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  x.col(6) = Eigen::Vector3d(0.2, 0.2, 0.2);
  const auto q = metrics::hex_quality(x);
  EXPECT_TRUE(q.tangled);
  EXPECT_EQ(q.shape, 0.0);
  EXPECT_TRUE(std::isinf(q.worst_condition));
  EXPECT_LT(q.scaled_jacobian, 0.0);
  Eigen::Matrix<double, 3, 4> bow = unit_square();
  std::swap(bow(0, 2), bow(0, 3));  // bow-tie
  EXPECT_TRUE(metrics::quad_quality(bow).tangled);
}

TEST(Quality, SummaryOfBoxAndOfTwoKnownCells) {
  const mesh::HexMesh box = mesh::structured_box(3, 4, 5, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 4, 5));
  const metrics::QualitySummary s = metrics::summarize(box);
  EXPECT_EQ(s.cells, 60);
  EXPECT_EQ(s.nodes, 4 * 5 * 6);
  EXPECT_EQ(s.tangled, 0);
  EXPECT_NEAR(s.condition.max, 1.0, 1e-15);
  EXPECT_NEAR(s.objective, 0.0, 1e-15);
  EXPECT_EQ(s.condition_histogram.front().count, 60);

  mesh::HexMesh two = mesh::structured_box(2, 1, 1, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 1));
  two.points.col(1) = Eigen::Vector3d(1.5, 0, 0);  // a bottom node shared by both hexes
  const auto q = metrics::cell_qualities(two);
  const auto s2 = metrics::summarize(two);
  EXPECT_EQ(s2.cells, 2);
  EXPECT_NEAR(s2.condition.max, std::max(q[0].worst_condition, q[1].worst_condition), 0);
  EXPECT_NEAR(s2.condition.mean, 0.5 * (q[0].worst_condition + q[1].worst_condition), 1e-15);
  EXPECT_NEAR(s2.objective, 0.5 * (1 / q[0].shape + 1 / q[1].shape) - 1, 1e-14);
  EXPECT_GT(s2.objective, 0.0);
}

TEST(Quality, JsonHasTheDocumentedKeys) {
  const auto s = metrics::summarize(mesh::structured_box(2, 2, 2));
  const nlohmann::json j = metrics::to_json(s);
  for (const char* key : {"cells", "nodes", "tangled", "condition", "shape", "scaled_jacobian", "objective"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"min", "mean", "max"}) EXPECT_TRUE(j["condition"].contains(key)) << key;
}

}  // namespace
}  // namespace hexshape::testing
