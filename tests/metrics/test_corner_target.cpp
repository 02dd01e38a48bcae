// Target matrices (metrics/corner_target.hpp) in the element objective: the identity target is
// the ideal path bit for bit, the initial target of an affine cell makes it optimal, and the
// chain rule d mu / dA = d mu / dT W^-T is checked against central differences for every metric,
// hexes and quads, with a target that is far from the identity.
#include "metrics/element_objective.hpp"
#include "metrics/registry.hpp"
#include "tests/metrics/metric_test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

std::array<double, 24> soa_of(const Eigen::Matrix<double, 3, 8>& x) {
  std::array<double, 24> s;
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) s[8 * d + k] = x(d, k);
  return s;
}

// An affine image of the unit cube: stretched 40:1, sheared and rotated (a boundary-layer cell).
Eigen::Matrix<double, 3, 8> affine_hex(mesh::SplitMix64& rng) {
  Eigen::Matrix3d M = Eigen::Vector3d(1.0, 0.8, 0.025).asDiagonal();
  M(0, 1) = 0.3;
  M(1, 2) = 0.01;
  const Eigen::Matrix<double, 3, 8> x = (random_rotation(rng) * M * unit_cube()).colwise() + Eigen::Vector3d(1, 2, 3);
  return x;
}

Eigen::Matrix<double, 3, 4> affine_quad(mesh::SplitMix64& rng) {
  Eigen::Matrix3d M = Eigen::Vector3d(1.0, 0.03, 1.0).asDiagonal();
  M(0, 1) = 0.02;
  return (random_rotation(rng) * M * unit_square()).colwise() + Eigen::Vector3d(-1, 0.5, 2);
}

// The same cell with its nodes moved by `amplitude` times its shortest edge (0.025 or 0.03 here).
template <int K>
Eigen::Matrix<double, 3, K> perturbed(Eigen::Matrix<double, 3, K> x, mesh::SplitMix64& rng, double amplitude,
                                      bool in_plane = false) {
  for (int k = 0; k < K; ++k)
    for (int d = 0; d < 3; ++d) x(d, k) += amplitude * rng.uniform(-1, 1);
  if (in_plane) {  // keep a quad planar: project onto the plane of its first three nodes
    const Eigen::Vector3d n = (x.col(1) - x.col(0)).cross(x.col(3) - x.col(0)).normalized();
    for (int k = 1; k < K; ++k) x.col(k) -= (x.col(k) - x.col(0)).dot(n) * n;
  }
  return x;
}

TEST(CornerTarget, IdentityTargetIsTheIdealPathBitForBit) {
  mesh::SplitMix64 rng(11);
  const metrics::HexTarget hex_identity = metrics::identity_hex_target();
  const metrics::QuadTarget quad_identity = metrics::identity_quad_target();
  for (const std::string& name : metrics::metric_names()) {
    const auto metric = metrics::make_metric(name);
    for (const metrics::Power power : {metrics::Power{}, metrics::Power{3.0, 2.0}}) {
      const metrics::ElementObjective e(*metric, 0.0, power);
      for (int trial = 0; trial < 20; ++trial) {
        const auto s = soa_of(random_hex(rng, 0.2));
        double g0[24], g1[24];
        metrics::CellStats s0, s1;
        const double f0 = e.hex_soa(s.data(), g0, &s0), f1 = e.hex_soa(s.data(), g1, &s1, &hex_identity);
        ASSERT_EQ(f0, f1) << name;
        for (int i = 0; i < 24; ++i) ASSERT_EQ(g0[i], g1[i]) << name;
        // The statistics are the ideal's either way (computed in another inlining context, so
        // equal to rounding).
        EXPECT_NEAR(s0.worst_condition, s1.worst_condition, 1e-14 * s0.worst_condition);
        EXPECT_NEAR(s0.min_scaled_jacobian, s1.min_scaled_jacobian, 1e-15);
        EXPECT_EQ(e.hex_max_corner_soa(s.data()), e.hex_max_corner_soa(s.data(), &hex_identity));
        const Eigen::Matrix<double, 3, 4> q = random_planar_quad(rng, 0.2);
        double q0[12], q1[12];
        ASSERT_EQ(e.quad(q.data(), q0), e.quad(q.data(), q1, &quad_identity)) << name;
        for (int i = 0; i < 12; ++i) ASSERT_EQ(q0[i], q1[i]) << name;
      }
    }
  }
}

TEST(CornerTarget, AnAffineCellIsOptimalAgainstItsInitialTarget) {
  mesh::SplitMix64 rng(12);
  for (const std::string& name : metrics::metric_names()) {
    const auto metric = metrics::make_metric(name);
    const metrics::ElementObjective e(*metric, 0.0);
    // mu of a cube corner (T orthogonal with det 1): the metric's minimum, 1 for the built-in ones.
    const auto cube = soa_of(unit_cube());
    const double cube_value = e.hex_soa(cube.data(), nullptr);
    for (int trial = 0; trial < 5; ++trial) {
      const auto s = soa_of(affine_hex(rng));
      const metrics::HexTarget w = metrics::initial_hex_target_soa(s.data());
      double g[24];
      const double f = e.hex_soa(s.data(), g, nullptr, &w);
      EXPECT_NEAR(f, cube_value, 1e-9 * cube_value) << name;
      // Against the ideal the stretched cell is far from optimal (the scaled-Jacobian metric is
      // the exception on a box, but this cell is sheared too).
      EXPECT_GT(e.hex_soa(s.data(), nullptr), 1.05 * cube_value) << name;
      // Stationary: the gradient vanishes on the scale of f / edge length (shortest edge 0.025).
      for (double gi : g) EXPECT_LT(std::abs(gi), 1e-6) << name;

      const Eigen::Matrix<double, 3, 4> q = affine_quad(rng);
      const metrics::QuadTarget wq = metrics::initial_quad_target(q.data());
      double gq[12];
      const double square = e.quad(unit_square().data(), nullptr);
      EXPECT_NEAR(e.quad(q.data(), gq, &wq), square, 1e-9 * square) << name;
      for (double gi : gq) EXPECT_LT(std::abs(gi), 1e-6) << name;
    }
  }
}

TEST(CornerTarget, GradientMatchesCentralDifferencesWithAStretchedTarget) {
  mesh::SplitMix64 rng(13);
  for (const std::string& name : metrics::metric_names()) {
    const auto metric = metrics::make_metric(name);
    for (const metrics::Power power : {metrics::Power{}, metrics::Power{4.0, 3.0}}) {
      const metrics::ElementObjective e(*metric, 0.0, power);
      for (int trial = 0; trial < 6; ++trial) {
        // Target from an affine boundary-layer cell, evaluated at a distorted version of it.
        const Eigen::Matrix<double, 3, 8> base = affine_hex(rng);
        const metrics::HexTarget w = metrics::initial_hex_target_soa(soa_of(base).data());
        Eigen::Matrix<double, 3, 8> x = perturbed<8>(base, rng, 0.006);
        double g[24];
        const double f = e.hex(x.data(), g, &w);
        ASSERT_TRUE(std::isfinite(f)) << name;
        double scale = 0.0;
        for (double gi : g) scale = std::max(scale, std::abs(gi));
        for (int i = 0; i < 24; ++i) {
          const double h = 1e-7;
          Eigen::Matrix<double, 3, 8> xp = x, xm = x;
          xp.data()[i] += h;
          xm.data()[i] -= h;
          const double fd = (e.hex(xp.data(), nullptr, &w) - e.hex(xm.data(), nullptr, &w)) / (2 * h);
          EXPECT_NEAR(g[i], fd, 1e-5 * scale + 1e-7) << name << " hex coordinate " << i;
        }
        // The target matters: the value differs from the ideal's.
        EXPECT_GT(std::abs(f - e.hex(x.data(), nullptr)), 1e-3 * f) << name;

        const Eigen::Matrix<double, 3, 4> qb = affine_quad(rng);
        const metrics::QuadTarget wq = metrics::initial_quad_target(qb.data());
        Eigen::Matrix<double, 3, 4> q = perturbed<4>(qb, rng, 0.006, true);
        double gq[12];
        const double fq = e.quad(q.data(), gq, &wq);
        ASSERT_TRUE(std::isfinite(fq)) << name;
        double qscale = 0.0;
        for (double gi : gq) qscale = std::max(qscale, std::abs(gi));
        // In-plane directions only: the frame is held fixed (exact for planar quads to first
        // order in the plane), so differences along the plane's two axes are compared.
        const Eigen::Vector3d n = (q.col(1) - q.col(0)).cross(q.col(3) - q.col(0)).normalized();
        const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
        for (int k = 0; k < 4; ++k)
          for (const Eigen::Vector3d& dir : {a, b}) {
            const double h = 1e-7;
            Eigen::Matrix<double, 3, 4> qp = q, qm = q;
            qp.col(k) += h * dir;
            qm.col(k) -= h * dir;
            const double fd = (e.quad(qp.data(), nullptr, &wq) - e.quad(qm.data(), nullptr, &wq)) / (2 * h);
            const double analytic = Eigen::Map<const Eigen::Vector3d>(gq + 3 * k).dot(dir);
            EXPECT_NEAR(analytic, fd, 1e-5 * qscale + 1e-7) << name << " quad node " << k;
          }
      }
    }
  }
}

TEST(CornerTarget, DegenerateCellsFallBackToTheIdealTarget) {
  // All nodes of a hex on one plane: the centre Jacobian is singular.
  Eigen::Matrix<double, 3, 8> flat = unit_cube();
  flat.row(2).setZero();
  const metrics::HexTarget w = metrics::initial_hex_target_soa(soa_of(flat).data());
  for (int m = 0; m < 3; ++m)
    for (int j = 0; j < 3; ++j) EXPECT_TRUE((w.inverse[m][j] == (m == j ? 1.0 : 0.0)).all());
  // Inverted (mirrored) hex: det of the centre Jacobian < 0.
  Eigen::Matrix<double, 3, 8> mirrored = unit_cube();
  mirrored.row(2) *= -1.0;
  const metrics::HexTarget v = metrics::initial_hex_target_soa(soa_of(mirrored).data());
  EXPECT_TRUE((v.inverse[0][0] == 1.0).all() && (v.inverse[2][2] == 1.0).all() && (v.inverse[0][1] == 0.0).all());
  // The target condition of a cube against the ideal is 1, and +infinity when tangled.
  const auto cube = soa_of(unit_cube());
  EXPECT_NEAR(metrics::hex_target_condition_soa(cube.data(), metrics::identity_hex_target()).worst, 1.0, 1e-14);
  EXPECT_TRUE(std::isinf(metrics::hex_target_condition_soa(soa_of(mirrored).data(), metrics::identity_hex_target()).worst));
}

TEST(CornerTarget, TargetConditionOfAStretchedCellIsOneAgainstItself) {
  mesh::SplitMix64 rng(14);
  const auto s = soa_of(affine_hex(rng));
  const metrics::TargetCondition c = metrics::hex_target_condition_soa(s.data(), metrics::initial_hex_target_soa(s.data()));
  EXPECT_NEAR(c.worst, 1.0, 1e-9);
  EXPECT_NEAR(c.rms, 1.0, 1e-9);
  EXPECT_GT(metrics::hex_target_condition_soa(s.data(), metrics::identity_hex_target()).worst, 10.0);
  const Eigen::Matrix<double, 3, 4> q = affine_quad(rng);
  EXPECT_NEAR(metrics::quad_target_condition(q.data(), metrics::initial_quad_target(q.data())).worst, 1.0, 1e-9);
  EXPECT_GT(metrics::quad_target_condition(q.data(), metrics::identity_quad_target()).worst, 10.0);
}

TEST(CornerTarget, ParsesItsNames) {
  EXPECT_EQ(metrics::parse_target_kind("ideal"), metrics::TargetKind::kIdeal);
  EXPECT_EQ(metrics::parse_target_kind("initial"), metrics::TargetKind::kInitial);
  EXPECT_EQ(metrics::to_string(metrics::TargetKind::kInitial), "initial");
  EXPECT_THROW(metrics::parse_target_kind("reference"), InputError);
}

}  // namespace
}  // namespace hexshape::testing
