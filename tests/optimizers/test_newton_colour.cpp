// newton-colour: the closed-form node model (value, gradient, Hessian) against finite
// differences and against the Problem's own local sum; the optimizer lowers F, is the same for
// any thread count, colours a structured grid with 8 colours, and works through the
// finite-difference path (quads, the RMS measure) too. The registry's property tests (never
// tangles, limits, progress, settings) cover it as every optimizer.
#include "optimizers/node_neighbourhood.hpp"
#include "optimizers/node_newton.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <random>

namespace hexshape::testing {
namespace {

using optimizers::AffectedCorners;
using optimizers::NodeModel;

// The model's local sum of the corners that move with local node k of hex X, at position p.
double model_sum(const NodeModel& model, Eigen::Matrix<double, 3, 8> X, int k, const Eigen::Vector3d& p,
                 Eigen::Vector3d* g = nullptr, Eigen::Matrix3d* H = nullptr) {
  X.col(k) = p;
  const AffectedCorners a = optimizers::affected_corners(k);
  double sum = 0.0;
  for (int c = 0; c < 4; ++c) sum += optimizers::corner_term(model, X, a.corner[c], a.edge[c], g, H);
  return sum;
}

Eigen::Matrix<double, 3, 8> distorted_hex(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  Eigen::Matrix<double, 3, 8> X;
  const int corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (int k = 0; k < 8; ++k)
    for (int d = 0; d < 3; ++d) X(d, k) = corners[k][d] + u(rng);
  return X;
}

TEST(NewtonColour, NodeModelDerivativesMatchFiniteDifferences) {
  for (const NodeModel model : {NodeModel{0.0, {}}, NodeModel{0.0, {2.0, 1.7}}, NodeModel{0.0, {4.0, 3.0}}}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Eigen::Matrix<double, 3, 8> X = distorted_hex(seed);
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d p = X.col(k);
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        model_sum(model, X, k, p, &g, &H);
        const double h = 1e-5;
        for (int a = 0; a < 3; ++a) {
          const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * h;
          const double fd = (model_sum(model, X, k, p + e) - model_sum(model, X, k, p - e)) / (2 * h);
          EXPECT_NEAR(g[a], fd, 1e-6 * (1 + std::abs(fd))) << "seed " << seed << " node " << k;
          Eigen::Vector3d gp = Eigen::Vector3d::Zero(), gm = Eigen::Vector3d::Zero();
          model_sum(model, X, k, p + e, &gp);
          model_sum(model, X, k, p - e, &gm);
          const Eigen::Vector3d column = (gp - gm) / (2 * h);
          for (int b = 0; b < 3; ++b)
            EXPECT_NEAR(H(b, a), column[b], 1e-5 * (1 + column.norm())) << "seed " << seed << " node " << k;
        }
        EXPECT_LT((H - H.transpose()).norm(), 1e-9 * (1 + H.norm()));
      }
    }
  }
}

TEST(NewtonColour, NodeModelFloorGivesAConstantTerm) {
  const Eigen::Matrix<double, 3, 8> X = distorted_hex(3);
  const NodeModel floored{1e6, {}};
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  EXPECT_DOUBLE_EQ(model_sum(floored, X, 2, X.col(2), &g, &H), 4 * 1e6 / 8);
  EXPECT_EQ(g.norm(), 0.0);
  EXPECT_EQ(H.norm(), 0.0);
}

// Differences of the model's sum are differences of the Problem's local sum (the element
// objective's SIMD kernel, an independent implementation), power included.
TEST(NewtonColour, NodeModelDifferencesAreThoseOfTheProblemsLocalSum) {
  const mesh::HexMesh m = perturbed_box(3, 0.3, 7);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  auto problem = optimizers::make_problem(m, "condition", o);
  const metrics::Power power{2.0, 5.0};
  const NodeModel model{0.0, power};
  const optimizers::NodeNeighbourhood& view = problem->neighbourhood();
  Eigen::VectorXd x = problem->initial_point();
  const int i = 0;
  const int v = problem->free_nodes().nodes[i];
  double model_before = 0.0, model_after = 0.0;
  const Eigen::Vector3d shift(0.01, -0.02, 0.015);
  const double local_before = view.local_value(i, x.data(), power);
  for (int c : problem->active_cells()) {
    const auto nodes = view.cell_nodes(c);
    for (int k = 0; k < 8; ++k)
      if (nodes[k] == v) {
        Eigen::Matrix<double, 3, 8> X;
        for (int j = 0; j < 8; ++j) X.col(j) = view.position(nodes[j], x.data());
        model_before += model_sum(model, X, k, X.col(k));
        model_after += model_sum(model, X, k, X.col(k) + shift);
      }
  }
  x.segment<3>(0) += shift;
  const double local_after = view.local_value(i, x.data(), power);
  EXPECT_NEAR(model_after - model_before, local_after - local_before, 1e-12 * std::abs(local_before));
  EXPECT_NE(local_after, local_before);
}

optimizers::ProblemOptions whole(int threads) {
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = threads;
  return o;
}

TEST(NewtonColour, LowersFAndIsTheSameForAnyThreadCount) {
  const mesh::HexMesh m = perturbed_box(12, 0.35, 2);
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  options.max_iterations = 6;
  OptimizerRun one = run_optimizer(m, "newton-colour", "condition", whole(1), options);
  OptimizerRun two = run_optimizer(m, "newton-colour", "condition", whole(2), options);
  EXPECT_LT(one.summary.final_objective, 0.5 * one.summary.initial_objective);
  EXPECT_EQ(one.summary.final.tangled, 0);
  EXPECT_EQ(one.x, two.x);
  EXPECT_NE(one.summary.reason.find("; 8 colours"), std::string::npos) << one.summary.reason;
  // F never rises from one sweep to the next (block coordinate descent).
  for (std::size_t r = 1; r < one.summary.trace.size(); ++r)
    EXPECT_LE(one.summary.trace[r].objective, one.summary.trace[r - 1].objective);
}

TEST(NewtonColour, ConvergesToTheUniformGrid) {
  const mesh::HexMesh m = perturbed_box(6, 0.3, 4);
  optimizers::ProblemOptions o = whole(1);
  o.p = 1.0001;
  OptimizerRun r = run_optimizer(m, "newton-colour", "condition", o);
  EXPECT_EQ(r.summary.status, optimizers::Status::kTargetReached) << r.summary.reason;
  EXPECT_LT(r.summary.final.max_condition, 1.0001);
}

// Quads and the RMS measure go through the finite differences of the local sum.
TEST(NewtonColour, DifferencePathLowersF) {
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  options.max_iterations = 10;
  const mesh::QuadMesh q = perturbed_rectangle(10, 0.35, 5);
  OptimizerRun quads = run_optimizer(q, "newton-colour", "condition", whole(1), options);
  EXPECT_LT(quads.summary.final_objective, 0.5 * quads.summary.initial_objective);
  EXPECT_EQ(quads.summary.final.tangled, 0);

  optimizers::ProblemOptions rms = whole(1);
  rms.measure = optimizers::ElementMeasure::kRmsCorner;
  const mesh::HexMesh h = perturbed_box(6, 0.35, 6);
  OptimizerRun hexes = run_optimizer(h, "newton-colour", "mean-ratio", rms, options);
  EXPECT_LT(hexes.summary.final_objective, hexes.summary.initial_objective);
  EXPECT_EQ(hexes.summary.final.tangled, 0);
}

}  // namespace
}  // namespace hexshape::testing
