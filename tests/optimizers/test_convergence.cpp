// The paper's first experiment (Section 5): on a 10 x 10 x 10 structured grid of the unit cube
// the uniform grid is a fixed point (the optimizer halts at once) and a random perturbation of
// the interior nodes converges back to the uniform grid; here for every shape metric, with
// paper-cg and with nlopt:LD_LBFGS, and for the Laplacian smoothers.
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

constexpr int kCells = 10;
constexpr double kH = 1.0 / kCells;

TEST(Convergence, UniformGridIsAFixedPoint) {
  const mesh::HexMesh uniform = mesh::structured_box(kCells, kCells, kCells);
  // The paper's setting: the worst condition is already below p, nothing is culled in.
  {
    optimizers::ProblemOptions o;
    OptimizerRun r = run_optimizer(uniform, "paper-cg", "condition", o);
    EXPECT_EQ(r.summary.status, optimizers::Status::kTargetReached);
    EXPECT_EQ(r.summary.iterations, 0);
    EXPECT_EQ(r.problem->num_variables(), 0);
    EXPECT_EQ(largest_offset(r.problem->points_at(r.x.data()), uniform.points), 0.0);
  }
  // Without the target, the floor and culling the grid is still a stationary point of F for
  // every metric: the optimizers stop at once and nothing moves.
  for (const char* metric : {"condition", "mean-ratio", "modified-winslow", "inverse-condition"})
    for (const char* optimizer : {"paper-cg", "nlopt:LD_LBFGS", "laplace", "smart-laplace"}) {
      optimizers::ProblemOptions o;
      o.cull = false;
      o.floor = 0.0;
      optimizers::OptimizerOptions options;
      options.stop_at_target = false;
      OptimizerRun r = run_optimizer(uniform, optimizer, metric, o, options);
      const std::string what = std::string(optimizer) + " " + metric + ": " + r.summary.reason;
      EXPECT_LE(r.summary.iterations, 1) << what;
      // At most one step of the rounding of the gradient (modified-winslow with paper-cg: 2e-12 h
      // since F's sums are exact, under 1e-12 h before).
      EXPECT_LT(largest_offset(r.problem->points_at(r.x.data()), uniform.points), 1e-11 * kH) << what;
      EXPECT_NE(r.summary.status, optimizers::Status::kFailed) << what;
    }
}

TEST(Convergence, PerturbedGridReturnsToTheUniformGrid) {
  const mesh::HexMesh uniform = mesh::structured_box(kCells, kCells, kCells);
  const mesh::HexMesh perturbed = perturbed_box(kCells, 0.3, 7);
  ASSERT_GT(largest_offset(perturbed.points, uniform.points), 0.3 * kH);
  for (const char* metric : {"condition", "mean-ratio", "modified-winslow", "inverse-condition"})
    for (const char* optimizer : {"paper-cg", "nlopt:LD_LBFGS"}) {
      optimizers::ProblemOptions o;
      o.cull = false;
      o.floor = 0.0;
      o.threads = 1;
      optimizers::OptimizerOptions options;
      options.stop_at_target = false;
      OptimizerRun r = run_optimizer(perturbed, optimizer, metric, o, options);
      const std::string what = std::string(optimizer) + " " + metric + ": " + optimizers::to_string(r.summary.status) +
                               " (" + r.summary.reason + "), " + std::to_string(r.summary.iterations) + " iterations";
      EXPECT_LT(largest_offset(r.problem->points_at(r.x.data()), uniform.points), 1e-3 * kH) << what;
      EXPECT_LT(r.summary.final.max_worst_corner, 1.001) << what;
      EXPECT_EQ(r.summary.final.tangled, 0) << what;
    }
}

// Laplacian smoothing's fixed point on a structured box is the uniform grid too (each node is
// the centroid of its six neighbours there): both schemes get back to it.
TEST(Convergence, LaplaceSmoothsAPerturbedGridBackToUniform) {
  const mesh::HexMesh uniform = mesh::structured_box(kCells, kCells, kCells);
  const mesh::HexMesh perturbed = perturbed_box(kCells, 0.3, 7);
  for (const char* scheme : {"gauss-seidel", "jacobi"}) {
    optimizers::ProblemOptions o;
    o.cull = false;
    optimizers::OptimizerOptions options;
    options.stop_at_target = false;
    options.settings = {{"scheme", scheme}, {"tolerance", 1e-8}};
    OptimizerRun r = run_optimizer(perturbed, "laplace", "condition", o, options);
    EXPECT_EQ(r.summary.status, optimizers::Status::kConverged) << scheme << ": " << r.summary.reason;
    EXPECT_LT(largest_offset(r.problem->points_at(r.x.data()), uniform.points), 1e-4 * kH) << scheme;
  }
}

}  // namespace
}  // namespace hexshape::testing
