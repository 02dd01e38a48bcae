// One assessment per mesh state (metrics::QualityAssessment, Problem::assessment): optimize()
// measures the input once and the result once, and the monitor's first and last rows, the
// before/after summaries and the per-cell output arrays all read those assessments. Counted with
// metrics::assessment_passes(), so a second pass over the same state fails the test.
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"
#include "tests/optimizers/test_untangle_meshes.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace hexshape::testing {
namespace {

optimizers::OptimizeRequest request_for(const std::string& optimizer) {
  optimizers::OptimizeRequest request;
  request.optimizer = optimizer;
  request.problem.threads = 1;
  request.problem.cull = false;
  request.problem.floor = 0.0;
  request.options.max_iterations = 20;
  request.keep_input_cells = true;
  return request;
}

void expect_equal_cells(const std::vector<metrics::ElementQuality>& a, const std::vector<metrics::ElementQuality>& b,
                        const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t c = 0; c < a.size(); ++c) {
    EXPECT_EQ(a[c].worst_condition, b[c].worst_condition) << what << " cell " << c;
    EXPECT_EQ(a[c].scaled_jacobian, b[c].scaled_jacobian) << what << " cell " << c;
    EXPECT_EQ(a[c].tangled, b[c].tangled) << what << " cell " << c;
  }
}

// paper-cg and lbfgs measure every accepted iterate with its gradient evaluation, so the only
// passes are the input's and the result's.
TEST(Assessment, GradientOptimizersAssessInputAndResultOnceEach) {
  for (const std::string optimizer : {"paper-cg", "lbfgs"}) {
    mesh::HexMesh m = perturbed_box(5, 0.3, 4);
    const mesh::HexMesh input = m;
    const long before = metrics::assessment_passes();
    const optimizers::OptimizeResult r = optimizers::optimize(m, request_for(optimizer));
    EXPECT_EQ(metrics::assessment_passes() - before, 2) << optimizer;
    ASSERT_TRUE(r.shape_stage) << optimizer;
    EXPECT_GT(r.summary.iterations, 0) << optimizer;
    // The reports are those of the meshes: measured again here, they agree bit for bit.
    expect_equal_cells(r.before_cells, metrics::cell_qualities(input), optimizer + " before");
    expect_equal_cells(r.after_cells, metrics::cell_qualities(m), optimizer + " after");
    EXPECT_EQ(r.after.condition.max, metrics::summarize(m).condition.max) << optimizer;
    EXPECT_EQ(r.summary.initial.max_worst_corner, r.before.condition.max) << optimizer;
    EXPECT_EQ(r.summary.final.max_worst_corner, r.after.condition.max) << optimizer;
    EXPECT_EQ(r.summary.final.min_scaled_jacobian, r.after.scaled_jacobian.min) << optimizer;
  }
}

// The input's cells are held through the run only when the caller asks (the CLI does not).
TEST(Assessment, InputCellsAreKeptOnlyWhenAsked) {
  const mesh::HexMesh input = perturbed_box(4, 0.3, 5);
  optimizers::OptimizeRequest request = request_for("paper-cg");
  request.keep_input_cells = false;
  mesh::HexMesh m = input;
  EXPECT_TRUE(optimizers::optimize(m, request).before_cells.empty());
  request.keep_input_cells = true;
  m = input;
  expect_equal_cells(optimizers::optimize(m, request).before_cells, metrics::cell_qualities(input), "kept");
}

// Every registered optimizer: whatever it measures per iterate, optimize() adds no pass of its
// own over a state the optimizer measured already, and its reports are the returned mesh's.
TEST(Assessment, EveryOptimizersReportsAreTheReturnedMeshs) {
  const auto optimizers =
      registered_optimizers([](const optimizers::OptimizerInfo&) { return true; }, {{"nlopt:", {"nlopt:LD_LBFGS"}}});
  for (const std::string& optimizer : optimizers) {
    mesh::HexMesh m = perturbed_box(4, 0.3, 5);
    const optimizers::OptimizeResult r = optimizers::optimize(m, request_for(optimizer));
    expect_equal_cells(r.after_cells, metrics::cell_qualities(m), optimizer);
    EXPECT_EQ(r.after.scaled_jacobian.min, metrics::summarize(m).scaled_jacobian.min) << optimizer;
    if (r.after.tangled == 0) {
      EXPECT_EQ(r.summary.final.max_worst_corner, r.after.condition.max) << optimizer;
    }
  }
}

// After the scaled-Jacobian polish only the cells with a moved node are measured again: the
// result's cells and summary are still those of the polished mesh measured in full.
TEST(Assessment, ThePolishedMeshsReportsAreItsOwn) {
  mesh::HexMesh m = perturbed_box(8, 0.35, 6);
  optimizers::OptimizeRequest request;
  optimizers::apply(optimizers::preset("fast"), request);
  request.problem.threads = 2;
  // Stopped at p (within the fast preset's budget this small box converges to the grid, and
  // the polish of an ideal mesh moves nothing).
  request.options.target_budget = 0;
  const optimizers::OptimizeResult r = optimizers::optimize(m, request);
  ASSERT_TRUE(r.sj_polish);
  ASSERT_GT(r.sj_polish->moves, 0);
  const metrics::QualityAssessment full = metrics::assess(m);
  ASSERT_EQ(r.after_cells.size(), full.cells.size());
  for (std::size_t c = 0; c < full.cells.size(); ++c) {
    const metrics::ElementQuality &a = r.after_cells[c], &b = full.cells[c];
    ASSERT_TRUE(a.worst_condition == b.worst_condition && a.rms_condition == b.rms_condition &&
                a.scaled_jacobian == b.scaled_jacobian && a.shape == b.shape && a.tangled == b.tangled)
        << "cell " << c;
  }
  EXPECT_EQ(metrics::to_json(r.after).dump(), metrics::to_json(full.summary).dump());
}

// A tangled input: three states (input, untangled, result), three passes.
TEST(Assessment, UntangledStartIsAssessedOnce) {
  mesh::HexMesh m = tangled_box(5, 0.45, 3);
  ASSERT_GT(metrics::summarize(m).tangled, 0);
  optimizers::OptimizeRequest request = request_for("paper-cg");
  request.options.stop_at_target = false;  // so that the result is another state than the start
  const long before = metrics::assessment_passes();
  const optimizers::OptimizeResult r = optimizers::optimize(m, request);
  ASSERT_TRUE(r.untangle.has_value());
  ASSERT_TRUE(r.shape_stage);
  ASSERT_GT(r.summary.iterations, 0);
  EXPECT_EQ(metrics::assessment_passes() - before, 3);
  expect_equal_cells(r.after_cells, metrics::cell_qualities(m), "after untangling");
}

// The problem's assessment: built from the caller's qualities it measures nothing at the start,
// and asked twice at the same point it measures once.
TEST(Assessment, ProblemReusesAnAssessmentAtTheSamePoint) {
  const mesh::HexMesh m = perturbed_box(4, 0.3, 6);
  const metrics::QualityAssessment start = metrics::assess(m);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.threads = 1;
  const long before = metrics::assessment_passes();
  const auto problem = optimizers::make_problem(m, "condition", o, start.cells);
  Eigen::VectorXd x = problem->initial_point();
  EXPECT_EQ(problem->assessment(x.data()).summary.condition.max, start.summary.condition.max);
  EXPECT_EQ(metrics::assessment_passes() - before, 0);
  x *= 1.0 + 1e-3;
  const double moved = problem->assessment(x.data()).summary.condition.max;
  problem->quality(x.data());
  EXPECT_EQ(problem->assessment(x.data()).summary.condition.max, moved);
  EXPECT_EQ(metrics::assessment_passes() - before, 1);
  EXPECT_NE(moved, start.summary.condition.max);
}

// One copy of x serves the gradient evaluation's statistics and the assessment (Problem::hold):
// a gradient evaluation at another point drops the assessment, which is then measured again
// (the same bits), and the statistics of that evaluation are still the monitor's at its point.
TEST(Assessment, ProblemAssessesAgainAfterAGradientEvaluationElsewhere) {
  const mesh::HexMesh m = perturbed_box(4, 0.3, 7);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  const auto problem = optimizers::make_problem(m, "condition", o);
  const Eigen::VectorXd x0 = problem->initial_point();
  const Eigen::VectorXd a = x0 * (1.0 + 1e-3), b = x0 * (1.0 - 1e-3);
  const metrics::QualitySummary at_a = problem->assessment(a.data()).summary;
  const optimizers::IterateQuality assessed_a = problem->assessed_quality(a.data());
  Eigen::VectorXd g(b.size());
  ASSERT_LT(problem->value_and_gradient(b.data(), g.data()), std::numeric_limits<double>::infinity());
  const long before = metrics::assessment_passes();
  const optimizers::IterateQuality fused_b = problem->quality(b.data());  // from the evaluation: no pass
  EXPECT_EQ(metrics::assessment_passes() - before, 0);
  const metrics::QualitySummary again = problem->assessment(a.data()).summary;  // measured again
  EXPECT_EQ(metrics::assessment_passes() - before, 1);
  EXPECT_EQ(again.condition.max, at_a.condition.max);
  EXPECT_EQ(again.scaled_jacobian.min, at_a.scaled_jacobian.min);
  EXPECT_EQ(problem->assessed_quality(a.data()).max_worst_corner, assessed_a.max_worst_corner);
  EXPECT_EQ(metrics::assessment_passes() - before, 1);
  // Measured directly, the mesh at b has the evaluation's worst condition.
  EXPECT_NEAR(fused_b.max_worst_corner, problem->assessed_quality(b.data()).max_worst_corner, 1e-12);
  EXPECT_NE(fused_b.max_worst_corner, assessed_a.max_worst_corner);
}

}  // namespace
}  // namespace hexshape::testing
