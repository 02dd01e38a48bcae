// Laplacian smoothing, the paper's comparison (Section 5): converged Laplace makes the worst
// element of an unstructured mesh worse where condition-number optimization makes it better,
// and it tangles a valid mesh of a concave domain (reported, never hidden); smart Laplace does
// neither.
#include "mesh/error.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using optimizers::Status;

mesh::HexMesh cube_subdiv() { return mesh::take_hex_mesh(mesh::read_mesh_file(shared_mesh("gmsh/cube_subdiv.vtk"))); }

// Converged smoothing of the whole mesh, as the paper ran it.
optimizers::ProblemOptions whole_mesh() {
  optimizers::ProblemOptions o;
  o.cull = false;
  o.threads = 1;
  return o;
}

optimizers::OptimizerOptions to_convergence() {
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  return options;
}

// gmsh/cube_subdiv.vtk (1548 hexes, a tet mesh split into hexes): Mesquite's Laplacian smoother
// also takes its worst corner condition from about 4.5 to about 5.7.
TEST(Laplace, MakesTheWorstElementOfCubeSubdivWorse) {
  const mesh::HexMesh m = cube_subdiv();
  OptimizerRun laplace = run_optimizer(m, "laplace", "condition", whole_mesh(), to_convergence());
  EXPECT_EQ(laplace.summary.status, Status::kConverged) << laplace.summary.reason;
  const auto& before = laplace.summary.initial;
  const auto& after = laplace.summary.final;
  EXPECT_EQ(after.tangled, 0);
  EXPECT_GT(after.max_worst_corner, 1.15 * before.max_worst_corner);
  EXPECT_LT(after.min_scaled_jacobian, 0.8 * before.min_scaled_jacobian);
  EXPECT_LT(after.mean_worst_corner, before.mean_worst_corner);  // the average does get better

  optimizers::ProblemOptions paper;
  paper.p = 2.4;
  paper.threads = 1;
  optimizers::OptimizerOptions options;
  options.max_iterations = 20;
  OptimizerRun cg = run_optimizer(m, "paper-cg", "condition", paper, options);
  EXPECT_LT(cg.summary.final.max_worst_corner, before.max_worst_corner);
  EXPECT_LT(cg.summary.final.max_worst_corner, 0.8 * after.max_worst_corner);
  EXPECT_GT(cg.summary.final.min_scaled_jacobian, after.min_scaled_jacobian);

  OptimizerRun smart = run_optimizer(m, "smart-laplace", "condition", whole_mesh(), to_convergence());
  EXPECT_EQ(smart.summary.status, Status::kConverged) << smart.summary.reason;
  EXPECT_LE(smart.summary.final.max_worst_corner, before.max_worst_corner);
  EXPECT_LT(smart.summary.final.max_worst_corner, after.max_worst_corner);
  EXPECT_EQ(smart.summary.final.tangled, 0);
}

TEST(Laplace, TanglesTheBentChannelAndSaysSo) {
  const mesh::QuadMesh m = bent_channel(6, 10);
  ASSERT_EQ(metrics::summarize(m).tangled, 0);
  ASSERT_EQ(flipped_corners(m.points, m, Eigen::Vector3d::UnitZ()), 0);
  OptimizerRun r = run_optimizer(m, "laplace", "condition", whole_mesh(), to_convergence());
  EXPECT_EQ(r.summary.status, Status::kTangled);
  ASSERT_GT(r.summary.final.tangled, 0);
  EXPECT_NE(r.summary.reason.find(std::to_string(r.summary.final.tangled) + " tangled"), std::string::npos)
      << r.summary.reason;
  EXPECT_NE(r.summary.reason.find("converged"), std::string::npos) << r.summary.reason;
  // The result itself is tangled (the fold near the re-entrant corner), not only by the metric's test.
  const Eigen::Matrix3Xd after = r.problem->points_at(r.x.data());
  EXPECT_GT(flipped_corners(after, m, Eigen::Vector3d::UnitZ()), 0);
  EXPECT_GT(metrics::summarize(mesh::QuadMesh{after, m.cells, {}}).tangled, 0);
  EXPECT_FALSE(r.problem->feasible(r.x.data()));

  // The same when a limit stops it after the fold appeared, and with the Jacobi scheme.
  optimizers::OptimizerOptions limited = to_convergence();
  limited.max_iterations = 150;
  OptimizerRun early = run_optimizer(m, "laplace", "condition", whole_mesh(), limited);
  EXPECT_EQ(early.summary.status, Status::kTangled) << early.summary.reason;
  EXPECT_NE(early.summary.reason.find("iteration limit"), std::string::npos) << early.summary.reason;
  optimizers::OptimizerOptions jacobi = to_convergence();
  jacobi.settings = {{"scheme", "jacobi"}};
  EXPECT_EQ(run_optimizer(m, "laplace", "condition", whole_mesh(), jacobi).summary.status, Status::kTangled);

  // Smart Laplace on the same mesh stays valid and does not make the worst element worse.
  OptimizerRun smart = run_optimizer(m, "smart-laplace", "condition", whole_mesh(), to_convergence());
  EXPECT_EQ(smart.summary.final.tangled, 0) << smart.summary.reason;
  EXPECT_EQ(flipped_corners(smart.problem->points_at(smart.x.data()), m, Eigen::Vector3d::UnitZ()), 0);
  EXPECT_LE(smart.summary.final.max_worst_corner, smart.summary.initial.max_worst_corner);
}

// Converged Laplace solves a linear system with one solution: both schemes find it.
TEST(Laplace, GaussSeidelAndJacobiAgree) {
  const mesh::HexMesh m = cube_subdiv();
  optimizers::OptimizerOptions options = to_convergence();
  options.settings = {{"tolerance", 1e-9}};
  OptimizerRun gs = run_optimizer(m, "laplace", "condition", whole_mesh(), options);
  options.settings = {{"tolerance", 1e-9}, {"scheme", "jacobi"}};
  OptimizerRun jacobi = run_optimizer(m, "laplace", "condition", whole_mesh(), options);
  EXPECT_EQ(gs.summary.status, Status::kConverged);
  EXPECT_EQ(jacobi.summary.status, Status::kConverged);
  EXPECT_LT(gs.summary.iterations, jacobi.summary.iterations);
  const double h = gs.problem->typical_edge();
  EXPECT_LT((gs.x - jacobi.x).cwiseAbs().maxCoeff(), 1e-5 * h);
}

TEST(Laplace, TraceSettingsAndLimits) {
  const mesh::HexMesh m = perturbed_box(6, 0.3, 3);
  optimizers::OptimizerOptions options = to_convergence();
  options.max_iterations = 25;
  options.settings = {{"record_every", 10}};
  OptimizerRun r = run_optimizer(m, "laplace", "condition", whole_mesh(), options);
  EXPECT_EQ(r.summary.status, Status::kIterationLimit);
  ASSERT_EQ(r.summary.trace.size(), 4u);  // sweeps 0, 10, 20 and 25
  EXPECT_EQ(r.summary.trace.back().iteration, 25);
  EXPECT_TRUE(std::isnan(r.summary.trace.back().max_gradient));
  // With the target on it stops as soon as the worst element is below p.
  optimizers::ProblemOptions o = whole_mesh();
  o.p = 1.5;
  for (const char* optimizer : {"laplace", "smart-laplace"}) {
    OptimizerRun t = run_optimizer(m, optimizer, "condition", o);
    EXPECT_EQ(t.summary.status, Status::kTargetReached) << optimizer << ": " << t.summary.reason;
    EXPECT_LT(t.summary.final.max_condition, 1.5) << optimizer;
  }
  options.settings = {{"scheme", "sor"}};
  EXPECT_THROW(run_optimizer(m, "laplace", "condition", whole_mesh(), options), InputError);
  options.settings = {{"relaxation", 1.5}};
  EXPECT_THROW(run_optimizer(m, "smart-laplace", "condition", whole_mesh(), options), InputError);
}

}  // namespace
}  // namespace hexshape::testing
