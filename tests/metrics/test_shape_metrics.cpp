// The four shape metrics: exact values for ideal and hand-derived elements, invariance, analytic
// gradients against central finite differences, tangle detection, the floor, the registry.
#include "mesh/element_geometry.hpp"
#include "metrics/element_objective.hpp"
#include "metrics/registry.hpp"
#include "mesh/error.hpp"
#include "tests/metrics/metric_test_util.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

using metrics::ShapeMetric;

const std::vector<std::string> kMetrics = {"condition", "mean-ratio", "modified-winslow", "inverse-condition"};

// sum_k max(mu_k, floor) over an element's corners, through the element objective (power 1).
double hex_sum(const ShapeMetric& m, const Eigen::Matrix<double, 3, 8>& x, double floor = 0.0, double* g = nullptr) {
  return metrics::ElementObjective(m, floor).hex(x.data(), g);
}
double quad_sum(const ShapeMetric& m, const Eigen::Matrix<double, 3, 4>& x, double floor = 0.0, double* g = nullptr) {
  return metrics::ElementObjective(m, floor).quad(x.data(), g);
}

// Independent reference values of one corner's distortion, straight from the definitions
// (explicit inverse, Frobenius norms), not from the code under test.
double reference_mu(const std::string& metric, const Eigen::Matrix3d& T) {
  const double kappa = T.norm() * T.inverse().norm();
  const double tau = T.determinant();
  if (metric == "condition") return std::pow(kappa / 3.0, 2);
  if (metric == "mean-ratio") return T.squaredNorm() / (3.0 * std::pow(tau, 2.0 / 3.0));
  if (metric == "modified-winslow") return std::pow(tau, 2.0 / 3.0) * T.inverse().squaredNorm() / 3.0;
  return kappa / 3.0;
}
double reference_mu(const std::string& metric, const Eigen::Matrix2d& T) {
  const double kappa = T.norm() * T.inverse().norm();
  const double tau = T.determinant();
  if (metric == "condition") return std::pow(kappa / 2.0, 2);
  if (metric == "mean-ratio") return T.squaredNorm() / (2.0 * tau);
  if (metric == "modified-winslow") return tau * T.inverse().squaredNorm() / 2.0;
  return kappa / 2.0;
}

class EveryMetric : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<ShapeMetric> metric = metrics::make_metric(GetParam());
};

TEST_P(EveryMetric, UnitCubeAndSquareAreIdeal) {
  EXPECT_DOUBLE_EQ(hex_sum(*metric, unit_cube()), 8.0);
  EXPECT_DOUBLE_EQ(quad_sum(*metric, unit_square()), 4.0);
  EXPECT_DOUBLE_EQ(metric->corner(Eigen::Matrix3d(Eigen::Matrix3d::Identity()), nullptr), 1.0);
  EXPECT_DOUBLE_EQ(metric->corner(Eigen::Matrix2d(Eigen::Matrix2d::Identity()), nullptr), 1.0);
}

TEST_P(EveryMetric, ScaledRotationsAreIdeal) {
  mesh::SplitMix64 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3d R = random_rotation(rng);
    const double s = std::exp(rng.uniform(-5, 5));
    EXPECT_NEAR(metric->corner(Eigen::Matrix3d(s * R), nullptr), 1.0, 1e-12);
    const double angle = rng.uniform(0, 6.28);
    Eigen::Matrix2d R2;
    R2 << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    EXPECT_NEAR(metric->corner(Eigen::Matrix2d(s * R2), nullptr), 1.0, 1e-12);
    const Eigen::Vector3d t(rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(-9, 9));
    const Eigen::Matrix<double, 3, 8> cube = ((s * R) * unit_cube()).colwise() + t;
    EXPECT_NEAR(hex_sum(*metric, cube), 8.0, 1e-11);
    const Eigen::Matrix<double, 3, 4> square = ((s * R) * unit_square()).colwise() + t;
    EXPECT_NEAR(quad_sum(*metric, square), 4.0, 1e-11);
  }
}

TEST_P(EveryMetric, MatchesTheDefinitionAndIsAtLeastOne) {
  mesh::SplitMix64 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    for (int i = 0; i < 9; ++i) T.data()[i] += rng.uniform(-0.6, 0.6);
    if (T.determinant() <= 0.05) continue;
    const double mu = metric->corner(T, nullptr);
    EXPECT_NEAR(mu, reference_mu(GetParam(), T), 1e-10 * mu);
    EXPECT_GE(mu, 1.0 - 1e-12);
    Eigen::Matrix2d S = Eigen::Matrix2d::Identity();
    for (int i = 0; i < 4; ++i) S.data()[i] += rng.uniform(-0.6, 0.6);
    if (S.determinant() <= 0.05) continue;
    const double mu2 = metric->corner(S, nullptr);
    EXPECT_NEAR(mu2, reference_mu(GetParam(), S), 1e-10 * mu2);
    EXPECT_GE(mu2, 1.0 - 1e-12);
  }
}

TEST_P(EveryMetric, InvariantUnderScalingRotationAndTranslation) {
  mesh::SplitMix64 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix<double, 3, 8> x = random_hex(rng, 0.2);
    const Eigen::Matrix<double, 3, 4> q = random_planar_quad(rng, 0.2);
    const Eigen::Matrix3d R = random_rotation(rng);
    const double s = std::exp(rng.uniform(-3, 3));
    const Eigen::Vector3d t(rng.uniform(-9, 9), rng.uniform(-9, 9), rng.uniform(-9, 9));
    const double hex = hex_sum(*metric, x);
    EXPECT_NEAR(hex_sum(*metric, ((s * R) * x).colwise() + t), hex, 1e-11 * hex);
    const double quad = quad_sum(*metric, q);
    EXPECT_NEAR(quad_sum(*metric, ((s * R) * q).colwise() + t), quad, 1e-11 * quad);
  }
}

// Largest |entry| (a plain loop: GCC 12 warns spuriously on Eigen's AVX-512 maxCoeff).
template <class M>
double max_abs(const M& m) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < m.size(); ++i) worst = std::max(worst, std::abs(m.data()[i]));
  return worst;
}

// Central differences with a step relative to the element size; the analytic gradient must
// agree to a relative error well below 1e-6.
template <int N, class F>
void expect_gradient_matches(F value, Eigen::Matrix<double, 3, N> x, const Eigen::Matrix<double, 3, N>& analytic) {
  const double h = 1e-6;
  double worst = 0.0;
  const double scale = std::max(1.0, max_abs(analytic));
  for (int i = 0; i < 3 * N; ++i) {
    const double saved = x.data()[i];
    x.data()[i] = saved + h;
    const double plus = value(x);
    x.data()[i] = saved - h;
    const double minus = value(x);
    x.data()[i] = saved;
    worst = std::max(worst, std::abs((plus - minus) / (2 * h) - analytic.data()[i]) / scale);
  }
  EXPECT_LT(worst, 1e-7);
}

TEST_P(EveryMetric, HexGradientMatchesFiniteDifferences) {
  mesh::SplitMix64 rng(14);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix<double, 3, 8> x = random_hex(rng, 0.22);
    Eigen::Matrix<double, 3, 8> g;
    ASSERT_TRUE(std::isfinite(hex_sum(*metric, x, 0.0, g.data())));
    expect_gradient_matches<8>([&](const Eigen::Matrix<double, 3, 8>& y) { return hex_sum(*metric, y); }, x, g);
  }
}

TEST_P(EveryMetric, QuadGradientMatchesFiniteDifferences) {
  mesh::SplitMix64 rng(15);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix<double, 3, 4> x = random_planar_quad(rng, 0.22);
    Eigen::Matrix<double, 3, 4> g;
    ASSERT_TRUE(std::isfinite(quad_sum(*metric, x, 0.0, g.data())));
    expect_gradient_matches<4>([&](const Eigen::Matrix<double, 3, 4>& y) { return quad_sum(*metric, y); }, x, g);
  }
}

TEST_P(EveryMetric, CornerGradientMatchesFiniteDifferences) {
  mesh::SplitMix64 rng(16);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    for (int i = 0; i < 9; ++i) T.data()[i] += rng.uniform(-0.5, 0.5);
    if (T.determinant() <= 0.1) continue;
    Eigen::Matrix3d g;
    metric->corner(T, &g);
    const double h = 1e-6;
    for (int i = 0; i < 9; ++i) {
      Eigen::Matrix3d p = T, m = T;
      p.data()[i] += h;
      m.data()[i] -= h;
      const double fd = (metric->corner(p, nullptr) - metric->corner(m, nullptr)) / (2 * h);
      EXPECT_NEAR(fd, g.data()[i], 1e-7 * std::max(1.0, max_abs(g)));
    }
  }
}

TEST_P(EveryMetric, TangledElementsAreInfinite) {
  Eigen::Matrix<double, 3, 8> inverted = unit_cube();
  inverted.col(6) = Eigen::Vector3d(0.2, 0.2, 0.2);  // node 6 pulled through the element
  EXPECT_TRUE(std::isinf(hex_sum(*metric, inverted)));
  Eigen::Matrix<double, 3, 8> mirrored = unit_cube();
  mirrored.row(2) *= -1.0;  // reflection: every corner determinant is negative
  EXPECT_TRUE(std::isinf(hex_sum(*metric, mirrored)));
  Eigen::Matrix<double, 3, 8> flat = unit_cube();
  flat.col(4).z() = flat.col(5).z() = flat.col(6).z() = flat.col(7).z() = 0.0;
  EXPECT_TRUE(std::isinf(hex_sum(*metric, flat)));
  Eigen::Matrix<double, 3, 4> dart = unit_square();
  dart.col(2) = Eigen::Vector3d(0.25, 0.25, 0.0);  // reflex corner
  EXPECT_TRUE(std::isinf(quad_sum(*metric, dart)));
  EXPECT_TRUE(std::isinf(metric->corner(Eigen::Matrix3d(-Eigen::Matrix3d::Identity()), nullptr)));
  EXPECT_TRUE(std::isinf(metric->corner(Eigen::Matrix3d(Eigen::Matrix3d::Zero()), nullptr)));
}

TEST_P(EveryMetric, FloorReplacesSmallCornersAndDropsTheirGradient) {
  mesh::SplitMix64 rng(17);
  const Eigen::Matrix<double, 3, 8> x = random_hex(rng, 0.2);
  std::vector<double> mu(8);
  for (int k = 0; k < 8; ++k) {
    Eigen::Matrix3d T;
    for (int j = 0; j < 3; ++j) T.col(j) = x.col(mesh::kHexCornerNeighbors[k][j]) - x.col(k);
    mu[k] = metric->corner(T, nullptr);
  }
  std::vector<double> sorted = mu;
  std::sort(sorted.begin(), sorted.end());
  const double floor = 0.5 * (sorted[3] + sorted[4]);
  double expected = 0.0;
  for (double m : mu) expected += std::max(m, floor);
  Eigen::Matrix<double, 3, 8> g;
  EXPECT_NEAR(hex_sum(*metric, x, floor, g.data()), expected, 1e-12 * expected);
  expect_gradient_matches<8>([&](const Eigen::Matrix<double, 3, 8>& y) { return hex_sum(*metric, y, floor); }, x, g);
  Eigen::Matrix<double, 3, 8> zero;
  EXPECT_DOUBLE_EQ(hex_sum(*metric, x, sorted[7] + 1.0, zero.data()), 8 * (sorted[7] + 1.0));
  EXPECT_EQ(max_abs(zero), 0.0);
}

TEST_P(EveryMetric, PowerRaisesEachFlooredCorner) {
  // e = sum_k (max(mu_k, floor) / scale)^q, hex and quad, against the corners one by one.
  mesh::SplitMix64 rng(19);
  const Eigen::Matrix<double, 3, 8> x = random_hex(rng, 0.2);
  double mu[8];
  for (int k = 0; k < 8; ++k) {
    Eigen::Matrix3d T;
    for (int j = 0; j < 3; ++j) T.col(j) = x.col(mesh::kHexCornerNeighbors[k][j]) - x.col(k);
    mu[k] = metric->corner(T, nullptr);
  }
  const double floor = *std::min_element(mu, mu + 8) * 1.01, scale = *std::max_element(mu, mu + 8);
  // Whole exponents take repeated multiplication (odd, a power of two, the largest), others exp/log.
  for (const double q : {5.0, 32.0, 64.0, 2.5}) {
    SCOPED_TRACE(q);
    const metrics::ElementObjective powered(*metric, floor, {q, scale});
    double expected = 0.0;
    for (double m : mu) expected += std::pow(std::max(m, floor) / scale, q);
    Eigen::Matrix<double, 3, 8> g;
    EXPECT_NEAR(powered.hex(x.data(), g.data()), expected, 1e-12 * expected);
    expect_gradient_matches<8>([&](const Eigen::Matrix<double, 3, 8>& y) { return powered.hex(y.data(), nullptr); }, x, g);
  }
  const metrics::ElementObjective element(*metric, floor, {5.0, scale});
  double soa[24];
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) soa[8 * d + k] = x(d, k);
  EXPECT_NEAR(element.hex_max_corner_soa(soa), scale, 1e-12 * scale);

  Eigen::Matrix<double, 3, 4> quad;
  quad << 0, 1.1, 0.9, -0.1,  //
      0, 0.1, 1.2, 0.9,       //
      0, 0, 0, 0;
  const double plain = quad_sum(*metric, quad);
  const double top = metrics::ElementObjective(*metric, 0.0).quad_max_corner(quad.data());
  const metrics::ElementObjective quad_element(*metric, 0.0, {3.0, top});
  Eigen::Matrix<double, 3, 4> gq;
  const double powered = quad_element.quad(quad.data(), gq.data());
  EXPECT_GT(powered, 1.0);                             // the worst corner alone contributes 1
  EXPECT_LE(powered, plain / top * (1.0 + 1e-12));  // each term (mu/top)^3 <= mu/top
  expect_gradient_matches<4>([&](const Eigen::Matrix<double, 3, 4>& y) { return quad_element.quad(y.data(), nullptr); },
                             quad, gq);
}

TEST_P(EveryMetric, StructureOfArraysEqualsNodeByNode) {
  mesh::SplitMix64 rng(18);
  const metrics::ElementObjective element(*metric, 1.1);
  for (int e = 0; e < 7; ++e) {
    const auto x = random_hex(rng, 0.2);
    double soa[24];
    for (int k = 0; k < 8; ++k)
      for (int d = 0; d < 3; ++d) soa[8 * d + k] = x(d, k);
    double g[24], g_soa[24];
    EXPECT_EQ(element.hex_soa(soa, g_soa), element.hex(x.data(), g));
    for (int i = 0; i < 24; ++i) EXPECT_EQ(g_soa[i], g[i]);
  }
}

INSTANTIATE_TEST_SUITE_P(Metrics, EveryMetric, ::testing::ValuesIn(kMetrics),
                         [](const auto& info) {
                           std::string n = info.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// Hand-derived values. A 2 x 1 x 1 box: every corner is T = diag(2, 1, 1), so
// kappa^2 = (4 + 1 + 1)(1/4 + 1 + 1) = 13.5; mean ratio 6 / (3 * 2^(2/3)); modified Winslow
// 2^(2/3) * 2.25 / 3; inverse condition sqrt(13.5) / 3.
TEST(HandDerived, StretchedBox) {
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  x.row(0) *= 2.0;
  EXPECT_NEAR(hex_sum(*metrics::make_metric("condition"), x) / 8, 13.5 / 9.0, 1e-14);
  EXPECT_NEAR(hex_sum(*metrics::make_metric("mean-ratio"), x) / 8, 2.0 / std::cbrt(4.0), 1e-14);
  EXPECT_NEAR(hex_sum(*metrics::make_metric("modified-winslow"), x) / 8, std::cbrt(4.0) * 0.75, 1e-14);
  EXPECT_NEAR(hex_sum(*metrics::make_metric("inverse-condition"), x) / 8, std::sqrt(13.5) / 3.0, 1e-14);
}

// A sheared hex with edges (1,0,0), (s,1,0), (0,0,1): T = [1 s 0; 0 1 0; 0 0 1] at every corner
// up to column order and sign, det = 1, |T|^2 = |T^-1|^2 = 3 + s^2, so kappa = 3 + s^2.
TEST(HandDerived, ShearedHex) {
  const double s = 0.75;
  Eigen::Matrix<double, 3, 8> x = unit_cube();
  for (int i : {3, 2, 7, 6}) x(0, i) += s;
  const double kappa = 3 + s * s;
  EXPECT_NEAR(hex_sum(*metrics::make_metric("condition"), x) / 8, kappa * kappa / 9, 1e-13);
  EXPECT_NEAR(hex_sum(*metrics::make_metric("inverse-condition"), x) / 8, kappa / 3, 1e-13);
  EXPECT_NEAR(hex_sum(*metrics::make_metric("mean-ratio"), x) / 8, kappa / 3, 1e-13);
  EXPECT_NEAR(hex_sum(*metrics::make_metric("modified-winslow"), x) / 8, kappa / 3, 1e-13);
}

// Quads: a 2 x 1 rectangle has kappa/2 = (4 + 1) / (2 * 2) = 1.25 at every corner; a unit
// rhombus with angle 60 degrees has kappa/2 = 1 / sin 60. In 2D the mean ratio, modified Winslow
// and inverse condition distortions all equal kappa/2; the condition metric is its square.
TEST(HandDerived, Quads) {
  Eigen::Matrix<double, 3, 4> rect = unit_square();
  rect.row(0) *= 2.0;
  EXPECT_NEAR(quad_sum(*metrics::make_metric("condition"), rect) / 4, 1.5625, 1e-14);
  for (const char* m : {"mean-ratio", "modified-winslow", "inverse-condition"})
    EXPECT_NEAR(quad_sum(*metrics::make_metric(m), rect) / 4, 1.25, 1e-14) << m;
  Eigen::Matrix<double, 3, 4> rhombus;
  const double c = 0.5, si = std::sqrt(3.0) / 2;
  rhombus << 0, 1, 1 + c, c, 0, 0, si, si, 0, 0, 0, 0;
  EXPECT_NEAR(quad_sum(*metrics::make_metric("condition"), rhombus) / 4, 4.0 / 3.0, 1e-14);
  EXPECT_NEAR(quad_sum(*metrics::make_metric("inverse-condition"), rhombus) / 4, 2.0 / std::sqrt(3.0), 1e-14);
}

TEST(Registry, FindsBuiltinsAndRejectsUnknownNames) {
  const auto names = metrics::metric_names();
  for (const auto& m : kMetrics) {
    EXPECT_NE(std::find(names.begin(), names.end(), m), names.end()) << m;
    EXPECT_EQ(metrics::make_metric(m)->name(), m);
  }
  try {
    metrics::make_metric("conditon");
    FAIL() << "no error for an unknown metric";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown metric 'conditon'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("mean-ratio"), std::string::npos);
  }
}

}  // namespace
}  // namespace hexshape::testing
