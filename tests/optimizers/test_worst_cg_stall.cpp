// worst-cg's stopping rule: the IterationMonitor's stall test (the worst condition's excess over
// 1 not lowered by a fraction in K iterations), the end of the stage sequence after stages that
// did not lower the best, and the best iterate kept.
#include "optimizer_test_util.hpp"

#include "optimizers/iteration_monitor.hpp"

#include <algorithm>

namespace hexshape {
namespace {

using optimizers::Status;
using testing::perturbed_box;
using testing::run_optimizer;

optimizers::ProblemOptions plain() {
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  return o;
}

TEST(WorstCgStall, MonitorStopsWhenTheWorstConditionStalls) {
  const mesh::HexMesh m = perturbed_box(4, 0.3, 7);
  auto problem = optimizers::make_problem(m, "condition", plain());
  Eigen::VectorXd x = problem->initial_point(), g(x.size());
  const double f = problem->value_and_gradient(x.data(), g.data());
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  options.stall_iterations = 3;
  options.stall_tolerance = 1e-3;
  optimizers::IterationMonitor monitor(*problem, options, "test");
  // The same iterate again and again: its worst condition never improves.
  EXPECT_FALSE(monitor.record(0, x.data(), f, g.data()).has_value());
  EXPECT_FALSE(monitor.record(1, x.data(), f, g.data()).has_value());
  EXPECT_FALSE(monitor.record(2, x.data(), f, g.data()).has_value());
  const auto stop = monitor.record(3, x.data(), f, g.data());
  ASSERT_TRUE(stop.has_value());
  EXPECT_EQ(*stop, Status::kConverged);
  const optimizers::Summary s = monitor.finish(*stop, "", x.data(), f);
  EXPECT_NE(s.reason.find("stalled"), std::string::npos) << s.reason;

  options.stall_iterations = 0;  // off
  optimizers::IterationMonitor off(*problem, options, "test");
  for (int i = 0; i < 20; ++i) EXPECT_FALSE(off.record(i, x.data(), f, g.data()).has_value()) << i;
}

TEST(WorstCgStall, SequenceEndsAfterStallStagesStagesWithoutGain) {
  // The uniform grid: worst condition exactly 1, which no stage can lower.
  const mesh::HexMesh m = perturbed_box(4, 0.0, 1);
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  testing::OptimizerRun on = run_optimizer(m, "worst-cg", "condition", plain(), options);
  EXPECT_EQ(on.summary.status, Status::kConverged);
  EXPECT_NE(on.summary.reason.find("stalled"), std::string::npos) << on.summary.reason;
  options.settings = {{"stall_iterations", 0}};
  testing::OptimizerRun off = run_optimizer(m, "worst-cg", "condition", plain(), options);
  EXPECT_NE(off.summary.reason.find("all stages done"), std::string::npos) << off.summary.reason;
}

TEST(WorstCgStall, KeepsTheBestIterateAndStopsNoLaterThanWithoutTheRule) {
  const mesh::HexMesh m = perturbed_box(6, 0.35, 3);
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  testing::OptimizerRun with = run_optimizer(m, "worst-cg", "condition", plain(), options);
  options.settings = {{"stall_iterations", 0}};
  testing::OptimizerRun without = run_optimizer(m, "worst-cg", "condition", plain(), options);
  EXPECT_LE(with.summary.iterations, without.summary.iterations);
  // The returned mesh is the lowest-worst iterate of the run (the trace's rows are the gradient
  // evaluations' statistics, the final one the assessment: equal to rounding).
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& row : with.summary.trace) lowest = std::min(lowest, row.max_condition);
  EXPECT_LE(with.summary.final.max_condition, lowest * (1.0 + 1e-12));
  EXPECT_EQ(with.summary.final.tangled, 0);
}

}  // namespace
}  // namespace hexshape
