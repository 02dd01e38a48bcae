// "Add a metric and compare" (README, "Adding a shape metric"), end to end through the public
// extension point only: a toy metric written as a kernel struct, registered at run time with
// metrics::register_metric, its analytic gradient checked against central differences, then a
// comparison experiment built in memory that runs it beside a built-in metric through the
// experiments runner, exactly as `hexshape run` would.
#include "experiments/experiment_file.hpp"
#include "experiments/spec.hpp"
#include "metrics/element_objective.hpp"
#include "metrics/kernel_metric.hpp"
#include "metrics/registry.hpp"
#include "optimizers/registry.hpp"
#include "tests/support/test_support.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

namespace hexshape::testing {
namespace {

// The toy: the mean ratio distortion squared,
//   3D: m = |T|^2 / (3 tau^(2/3)),  mu = m^2,  d mu / dT = 2 m dm/dT,
//       dm/dT = 2 T / (3 tau^(2/3)) - (2/3) m cof(T) / tau;
//   2D: m = |T|^2 / (2 tau),        mu = m^2,  dm/dT = T / tau - m cof(T) / tau.
struct SquaredMeanRatio {
  static constexpr std::string_view kName = "toy-squared-mean-ratio";
  static constexpr std::string_view kFormula = "mu = (|T|^2 / (n det(T)^(2/n)))^2";

  template <class S>
  static S mu3(const metrics::CornerTerms<S>& t, metrics::M3<S>* g) {
    const S scale = 1.0 / (3.0 * metrics::pow_two_thirds(t.tau));
    const S m = t.a * scale;
    if (g) metrics::combine_gradient<S>(t, 4.0 * m * scale, (-4.0 / 3.0) * m * m / t.tau, *g);
    return m * m;
  }

  static double mu2(const Eigen::Matrix2d& T, Eigen::Matrix2d* g) {
    const double tau = T.determinant();
    if (!(tau > 0.0)) return metrics::kInfinity;
    const double m = T.squaredNorm() / (2.0 * tau);
    if (g) *g = (2.0 * m / tau) * (T - m * metrics::cofactor(T));
    return m * m;
  }
};

const std::string kToy(SquaredMeanRatio::kName);

// Registered once per test program (the registry refuses a second registration of a name).
void register_toy() {
  if (!metrics::has_metric(kToy))
    metrics::register_metric(kToy, [] { return std::make_unique<metrics::KernelMetric<SquaredMeanRatio>>(); });
}

template <int N>
Eigen::Matrix<double, N, N> random_corner(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  Eigen::Matrix<double, N, N> T = Eigen::Matrix<double, N, N>::Identity();
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) T(i, j) += u(rng);
  if (T.determinant() < 0) T.col(0) = -T.col(0);
  return T;
}

TEST(AddMetric, RegistersThroughThePublicExtensionPoint) {
  register_toy();
  EXPECT_TRUE(metrics::has_metric(kToy));
  const auto names = metrics::metric_names();
  EXPECT_NE(std::find(names.begin(), names.end(), kToy), names.end());
  EXPECT_THROW(metrics::register_metric(kToy, [] { return std::make_unique<metrics::KernelMetric<SquaredMeanRatio>>(); }),
               std::invalid_argument);
  const auto metric = metrics::make_metric(kToy);
  EXPECT_EQ(metric->name(), kToy);
}

TEST(AddMetric, ValueIsTheSquaredMeanRatioAndOneAtScaledRotations) {
  register_toy();
  const auto metric = metrics::make_metric(kToy);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d T = random_corner<3>(rng);
    const double mean_ratio = T.squaredNorm() / (3.0 * std::pow(T.determinant(), 2.0 / 3.0));
    EXPECT_NEAR(metric->corner(T, nullptr), mean_ratio * mean_ratio, 1e-12 * mean_ratio * mean_ratio);
    const Eigen::Matrix2d Q = random_corner<2>(rng);
    const double mean_ratio2 = Q.squaredNorm() / (2.0 * Q.determinant());
    EXPECT_NEAR(metric->corner(Q, nullptr), mean_ratio2 * mean_ratio2, 1e-12 * mean_ratio2 * mean_ratio2);
  }
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(metric->corner(Eigen::Matrix3d(2.5 * rotation), nullptr), 1.0, 1e-12);
  EXPECT_NEAR(metric->corner(Eigen::Matrix2d(3.0 * Eigen::Matrix2d::Identity()), nullptr), 1.0, 1e-12);
  Eigen::Matrix3d inverted = Eigen::Matrix3d::Identity();
  inverted(2, 2) = -1.0;
  EXPECT_TRUE(std::isinf(metric->corner(inverted, nullptr)));
}

// Central differences with step h: error O(h^2) times the third derivative; with h = 1e-6 and
// these well-shaped corners, agreement to 1e-6 relative is far above the rounding error (~1e-10)
// and far below any mistake in a formula.
template <int N>
void expect_corner_gradient(const metrics::ShapeMetric& metric, const Eigen::Matrix<double, N, N>& T) {
  using M = Eigen::Matrix<double, N, N>;
  M g;
  metric.corner(T, &g);
  const double h = 1e-6;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      M plus = T, minus = T;
      plus(i, j) += h;
      minus(i, j) -= h;
      const double fd = (metric.corner(plus, nullptr) - metric.corner(minus, nullptr)) / (2 * h);
      EXPECT_NEAR(g(i, j), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "entry (" << i << ", " << j << ")";
    }
}

TEST(AddMetric, CornerGradientMatchesFiniteDifferences) {
  register_toy();
  const auto metric = metrics::make_metric(kToy);
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    expect_corner_gradient<3>(*metric, random_corner<3>(rng));
    expect_corner_gradient<2>(*metric, random_corner<2>(rng));
  }
}

// The element sums go through the eight-lane kernel and the chain rule to node coordinates:
// check that path too, on a distorted unit cube.
TEST(AddMetric, HexGradientMatchesFiniteDifferences) {
  register_toy();
  const auto metric = metrics::make_metric(kToy);
  const metrics::ElementObjective element(*metric, 0.0);
  Eigen::Matrix<double, 3, 8> x;
  x << 0, 1, 1, 0, 0, 1, 1, 0,  //
      0, 0, 1, 1, 0, 0, 1, 1,   //
      0, 0, 0, 0, 1, 1, 1, 1;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::Matrix<double, 3, 8> y = x;
    for (int k = 0; k < 24; ++k) y.data()[k] += u(rng);
    Eigen::Matrix<double, 3, 8> g;
    const double value = element.hex(y.data(), g.data());
    double corners = 0.0;
    for (int k = 0; k < 8; ++k) {
      Eigen::Matrix3d T;
      for (int j = 0; j < 3; ++j) T.col(j) = y.col(mesh::kHexCornerNeighbors[k][j]) - y.col(k);
      corners += metric->corner(T, nullptr);
    }
    EXPECT_NEAR(value, corners, 1e-10 * corners);
    const double h = 1e-6;
    for (int k = 0; k < 24; ++k) {
      Eigen::Matrix<double, 3, 8> plus = y, minus = y;
      plus.data()[k] += h;
      minus.data()[k] -= h;
      const double fd = (element.hex(plus.data(), nullptr) - element.hex(minus.data(), nullptr)) / (2 * h);
      EXPECT_NEAR(g.data()[k], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "coordinate " << k;
    }
  }
}

std::vector<std::map<std::string, std::string>> read_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  // The runner quotes fields that hold a comma or a quote (the mesh description does: "box
  // 4x4x4, perturbed ..."), doubling the quotes inside: RFC 4180 without line breaks in fields.
  auto split = [](const std::string& s) {
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const char c = s[i];
      if (quoted && c == '"' && i + 1 < s.size() && s[i + 1] == '"') {
        cells.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        cells.emplace_back();
      } else {
        cells.back() += c;
      }
    }
    return cells;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

// The README's one command, in process: the toy beside the paper's metric, every optimizer of
// the comparison that minimizes a metric (paper-cg, and NLopt's L-BFGS when built in), on a
// perturbed 4^3 grid. Nothing but this file knows the toy exists.
TEST(AddMetric, ComparesWithTheBuiltinsThroughTheRunner) {
  register_toy();
  std::vector<std::string> optimizers = {"paper-cg"};
  if (optimizers::has_optimizer("nlopt:LD_LBFGS")) optimizers.push_back("nlopt:LD_LBFGS");
  const experiments::Json spec_json = {
      {"name", "compare-toy"},
      {"mesh", {{"generator", "box"}, {"cells", 4}, {"perturb", {{"amplitude", 0.35}, {"seed", 3}}}}},
      {"problem", {{"p", 1.0}, {"floor", 0}, {"cull", false}}},
      {"stop", {{"at_target", false}, {"max_iterations", 200}, {"objective_tolerance", 1e-10}}},
      {"sweep", {{"product", experiments::Json::array({{{"path", "metric"}, {"values", {"condition", kToy}}},
                                                        {{"path", "optimizer"}, {"values", optimizers}}})}}},
      {"outputs", {{"trace", false}, {"meshes", "none"}}}};
  const experiments::ExperimentSpec spec = experiments::parse_experiment(spec_json, std::filesystem::current_path());
  ASSERT_EQ(spec.runs.size(), 2 * optimizers.size());

  ScratchDir dir;
  experiments::RunnerOptions options;
  options.out_dir = dir.path();
  options.quiet = true;
  options.threads = 1;
  const experiments::ExperimentResult result = experiments::run_and_record(spec, options);
  ASSERT_EQ(result.status, "complete") << result.error;
  ASSERT_TRUE(std::filesystem::exists(dir / "results.json"));

  const auto rows = read_csv(dir / "summary.csv");
  ASSERT_EQ(rows.size(), spec.runs.size());
  int toy_rows = 0;
  for (const auto& row : rows) {
    const double before = std::stod(row.at("worst_before")), after = std::stod(row.at("worst_after"));
    EXPECT_LT(after, before) << row.at("metric") << " with " << row.at("optimizer");
    // Every interior node is free and the boundary is the unit cube's, so the uniform grid (every
    // corner a scaled rotation, kappa/3 = 1) is the minimum of any shape metric: each optimizer
    // that minimizes one, given a correct gradient, gets there (the built-ins do to 1e-6 here).
    // A metric with a wrong gradient or value stalls far from it.
    EXPECT_LT(after, 1.001) << row.at("metric") << " with " << row.at("optimizer");
    EXPECT_NE(row.at("status"), "failed");
    EXPECT_EQ(row.at("tangled_after"), "0");
    EXPECT_GT(std::stod(row.at("min_sj_after")), std::stod(row.at("min_sj_before")) - 1e-12);
    if (row.at("metric") == kToy) ++toy_rows;
  }
  EXPECT_EQ(toy_rows, static_cast<int>(optimizers.size()));

  const experiments::Json results = experiments::Json::parse(read_text(dir / "results.json"));
  ASSERT_EQ(results["runs"].size(), spec.runs.size());
  int toy_runs = 0;
  for (const auto& run : results["runs"]) {
    EXPECT_TRUE(run.contains("after"));
    if (run["spec"]["metric"] == kToy) ++toy_runs;
  }
  EXPECT_EQ(toy_runs, static_cast<int>(optimizers.size()));
}

}  // namespace
}  // namespace hexshape::testing
