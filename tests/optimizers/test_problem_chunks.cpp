// The Problem gathers the analytic gradient to the nodes one chunk of cells at a time (65 536
// cells): on a mesh of three chunks (with culling on), it must equal the central
// differences of the local sums (an independent path), and be the same for 1 and 2 threads.
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

TEST(ProblemChunks, GradientOverTwoChunksMatchesDifferences) {
  const mesh::HexMesh m = perturbed_box(51, 0.15, 9);  // 132 651 hexes: three chunks
  optimizers::ProblemOptions o;
  o.cull = true;
  o.floor = 0.0;
  o.p = 1.1;
  o.threads = 2;
  auto analytic = optimizers::make_problem(m, "condition", o);
  ASSERT_GT(analytic->num_active_cells(), 2 * 65536);
  o.gradient = optimizers::GradientMode::kNumerical;
  auto numerical = optimizers::make_problem(m, "condition", o);
  o.gradient = optimizers::GradientMode::kAnalytic;
  o.threads = 1;
  auto one_thread = optimizers::make_problem(m, "condition", o);

  const Eigen::VectorXd x = analytic->initial_point();
  Eigen::VectorXd ga(x.size()), gn(x.size()), g1(x.size());
  const double fa = analytic->value_and_gradient(x.data(), ga.data());
  const double fn = numerical->value_and_gradient(x.data(), gn.data());
  const double f1 = one_thread->value_and_gradient(x.data(), g1.data());
  EXPECT_EQ(fa, fn);
  EXPECT_EQ(fa, f1);
  EXPECT_EQ(ga, g1);
  EXPECT_LT((ga - gn).cwiseAbs().maxCoeff(), 1e-6 * ga.cwiseAbs().maxCoeff());
  EXPECT_GT(ga.cwiseAbs().maxCoeff(), 0.0);
}


}  // namespace
}  // namespace hexshape::testing
