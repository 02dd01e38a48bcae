// Table III's decisions on made-up runs: the cutoff claim is judged on the worst-element method
// alone (the paper's method beside it never fails it), the Laplace comparison needs Laplace
// clearly worse than both condition-number runs, trace agreement, and the floored objective's
// lower bound p^2 - 1.
#include "mesh/generators.hpp"
#include "reproductions/table3_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

using experiments::RunRecord;
using optimizers::Status;

RunRecord run(const std::string& optimizer, Status status, double before, double after, int tangled = 0) {
  RunRecord r;
  r.run.request.optimizer = optimizer;
  r.result.summary.status = status;
  r.result.summary.iterations = 10;
  r.result.before.condition.max = before;
  r.result.after.condition.max = after;
  r.result.after.tangled = tangled;
  return r;
}

TEST(Table3Checks, CutoffPassesOnTheWorstElementMethodWhateverThePaperMethodDoes) {
  const RunRecord worst = run("worst-cg", Status::kTargetReached, 6.0, 2.3996);
  const RunRecord paper = run("paper-cg", Status::kLocalMinimum, 6.0, 2.73);
  const auto c = reproductions::table3_cutoff_check("table3.m.cutoff", "claim", 2.4, worst, &paper);
  EXPECT_EQ(c.outcome, reproductions::Outcome::kPass);
  EXPECT_NE(c.measured.find("2.3996"), std::string::npos) << c.measured;
  EXPECT_NE(c.measured.find("paper-cg as written"), std::string::npos) << c.measured;
  EXPECT_NE(c.measured.find("2.73"), std::string::npos) << c.measured;
  EXPECT_NE(c.note.find("findings"), std::string::npos) << c.note;
  EXPECT_DOUBLE_EQ(c.data["paper_cg"]["worst_after"].get<double>(), 2.73);
  EXPECT_DOUBLE_EQ(c.data["worst_cg"]["worst_after"].get<double>(), 2.3996);
}

TEST(Table3Checks, CutoffFailsWhenTheWorstElementMethodMissesIt) {
  const RunRecord paper = run("paper-cg", Status::kTargetReached, 6.0, 2.3);
  // Above the cutoff, stopped short of the target, or tangled: each fails, even when the
  // paper's method reached the cutoff.
  for (const RunRecord& worst : {run("worst-cg", Status::kConverged, 6.0, 2.5), run("worst-cg", Status::kTimeLimit, 6.0, 2.3),
                                 run("worst-cg", Status::kTargetReached, 6.0, 2.3, 1)})
    EXPECT_EQ(reproductions::table3_cutoff_check("id", "claim", 2.4, worst, &paper).outcome, reproductions::Outcome::kFail);
  EXPECT_EQ(reproductions::table3_cutoff_check("id", "claim", 2.4, run("worst-cg", Status::kTargetReached, 6, 2.3), nullptr).outcome,
            reproductions::Outcome::kPass);
}

TEST(Table3Checks, LaplaceMustBeClearlyWorseThanBothConditionNumberRuns) {
  const RunRecord paper = run("paper-cg", Status::kLocalMinimum, 6.0, 2.73);
  const RunRecord worst = run("worst-cg", Status::kTargetReached, 6.0, 2.39);
  auto outcome = [&](const RunRecord& laplace) {
    return reproductions::table3_laplace_check("id", "claim", "4.9 vs 2.2", 4.9 / 2.2, 1.1, laplace, paper, worst).outcome;
  };
  EXPECT_EQ(outcome(run("laplace", Status::kConverged, 6.0, 5.709)), reproductions::Outcome::kPass);
  // Worse than worst-cg by 10% but not than the paper's method: not clearly worse than both.
  EXPECT_EQ(outcome(run("laplace", Status::kConverged, 6.0, 2.8)), reproductions::Outcome::kFail);
  EXPECT_EQ(outcome(run("laplace", Status::kConverged, 6.0, 2.0, 3)), reproductions::Outcome::kPass);  // tangles
}

TEST(Table3Checks, FiguresNearTheCutoffKeepTheirSide) {
  EXPECT_EQ(reproductions::fmt_vs(2.3996, 2.4), "2.3996");
  EXPECT_EQ(reproductions::fmt_vs(2.39999999, 2.4), "2.39999999");
  EXPECT_EQ(reproductions::fmt_vs(2.73, 2.4), "2.73");
  EXPECT_EQ(reproductions::fmt_vs(2.4, 2.4), "2.4");
  EXPECT_EQ(reproductions::fmt_vs(2.40004, 2.4), "2.4");  // above stays above (2.4 is not below 2.4)
}

TEST(Table3Checks, TraceAgreementComparesTheCommonRows) {
  std::vector<optimizers::TraceRow> a(5), b(3);
  for (int i = 0; i < 5; ++i) a[i].objective = a[i].max_condition = 4.0 - 0.1 * i;
  for (int i = 0; i < 3; ++i) b[i] = a[i];
  b[2].objective *= 1 + 1e-7;
  const auto t = reproductions::trace_agreement(a, b, 10);
  EXPECT_EQ(t.rows, 3);
  EXPECT_NEAR(t.objective, 1e-7, 1e-9);
  EXPECT_EQ(t.max_condition, 0.0);
  EXPECT_EQ(reproductions::trace_agreement(a, b, 2).objective, 0.0);
}

TEST(Table3Checks, FlooredObjectiveIsPSquaredMinusOneExactlyWhenEveryCornerIsBelowP) {
  mesh::HexMesh uniform = mesh::structured_box(3, 3, 3);
  EXPECT_NEAR(reproductions::floored_objective(uniform, 2.4), 2.4 * 2.4 - 1, 1e-12);
  EXPECT_NEAR(reproductions::floored_objective(uniform, 1.01), 1.01 * 1.01 - 1, 1e-12);
  mesh::HexMesh moved = uniform;
  // Move one interior node a little: some corner goes above 1.01 but stays valid, so F is above
  // the bound and finite.
  for (int v = 0; v < moved.num_points(); ++v)
    if ((moved.points.col(v) - Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3)).norm() < 1e-9)
      moved.points.col(v) = Eigen::Vector3d(0.3, 0.3, 0.3);
  const double f = reproductions::floored_objective(moved, 1.01);
  EXPECT_GT(f, 1.01 * 1.01 - 1);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_NEAR(reproductions::floored_objective(moved, 2.4), 2.4 * 2.4 - 1, 1e-12);
}

}  // namespace
}  // namespace hexshape::testing
