// Table III's checks table on made-up values: the cutoff claim is judged on the worst-element
// method alone (the paper's method beside it never fails it), the Laplace comparison needs
// Laplace clearly worse than both condition-number runs, F and the mean are not judged on meshes
// with many bad elements; trace agreement and the floored objective's lower bound p^2 - 1.
#include "mesh/generators.hpp"
#include "reproductions/table3/table3.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

using nlohmann::json;
using reproductions::Outcome;

json run(const std::string& optimizer, const std::string& status, double before, double after, int tangled = 0) {
  return {{"label", "m"}, {"optimizer", optimizer}, {"status", status}, {"reason", "why it stopped"}, {"iterations", 10},
          {"worst_before", before}, {"worst_after", after}, {"tangled", tangled}};
}

// One mesh "m": the paper's method `paper`, the worst-element method `worst` (or null), Laplace
// `laplace` (or null), with every figure the table's templates read.
json values(const json& paper, const json& worst, const json& laplace = nullptr) {
  json m = paper;
  m.update({{"mesh_id", "m"}, {"worst", worst}, {"laplace_run", laplace}, {"laplace_compared", !worst.is_null() && !laplace.is_null()},
            {"sj_before", 0.1}, {"sj_after", 0.2}, {"initial_objective", 4.0}, {"final_objective", 3.9},
            {"objective_change", 0.025}, {"mean", {1.6, 1.5}}, {"mean_change", 0.0625}, {"few_bad", true},
            {"share", 0.05}, {"paper_share", 0.06}, {"facts", {{"structured", false}}}, {"cutoff_data", json::object()},
            {"laplace_data", json::object()}});
  return {{"cutoff", 2.4}, {"margin", 1.1}, {"margin_excess", 0.1}, {"paper_factor", 4.9 / 2.2}, {"agreement_rows", 20},
          {"agreement", nullptr}, {"agreement_data", json::object()}, {"laplace_available", true}, {"laplace_name", "laplace"},
          {"claims", {{"cutoff", "c"}, {"untangled", "u"}, {"objective", "o"}, {"mean", "m"}, {"scaled-jacobian", "s"}}},
          {"laplace_paper", {{"text", "l"}, {"laplace_worst_condition", 4.9}, {"condition_number_optimization_worst_condition", 2.2}}},
          {"meshes", {m}}};
}

reproductions::Check check(const json& v, const std::string& id) {
  for (const auto& c : reproductions::evaluate_checks(reproductions::table3_checks(), v, "test"))
    if (c.id == id) return c;
  ADD_FAILURE() << "no check " << id;
  return {};
}

TEST(Table3Checks, CutoffPassesOnTheWorstElementMethodWhateverThePaperMethodDoes) {
  const auto c = check(values(run("paper-cg", "local-minimum", 6.0, 2.73), run("worst-cg", "target-reached", 6.0, 2.3996)),
                       "table3.m.cutoff");
  EXPECT_EQ(c.outcome, Outcome::kPass);
  EXPECT_EQ(c.claim, "c");
  EXPECT_NE(c.criterion.find("worst-cg"), std::string::npos) << c.criterion;
  EXPECT_NE(c.measured.find("2.3996"), std::string::npos) << c.measured;
  EXPECT_NE(c.measured.find("paper-cg as written"), std::string::npos) << c.measured;
  EXPECT_NE(c.measured.find("2.73"), std::string::npos) << c.measured;
  EXPECT_NE(c.note.find("findings"), std::string::npos) << c.note;
}

TEST(Table3Checks, CutoffFailsWhenTheWorstElementMethodMissesIt) {
  const json paper = run("paper-cg", "target-reached", 6.0, 2.3);
  // Above the cutoff, stopped short of the target, or tangled: each fails, even when the
  // paper's method reached the cutoff.
  for (const json& worst : {run("worst-cg", "converged", 6.0, 2.5), run("worst-cg", "time-limit", 6.0, 2.3),
                            run("worst-cg", "target-reached", 6.0, 2.3, 1)}) {
    const auto c = check(values(paper, worst), "table3.m.cutoff");
    EXPECT_EQ(c.outcome, Outcome::kFail) << worst.dump();
    EXPECT_EQ(c.note, "why it stopped");
  }
  const auto missing = check(values(paper, nullptr), "table3.m.cutoff");
  EXPECT_EQ(missing.outcome, Outcome::kFail);
  EXPECT_EQ(missing.measured, "–");
  EXPECT_NE(missing.note.find("no worst-cg run on m"), std::string::npos) << missing.note;
}

TEST(Table3Checks, LaplaceMustBeClearlyWorseThanBothConditionNumberRuns) {
  const json paper = run("paper-cg", "local-minimum", 6.0, 2.73), worst = run("worst-cg", "target-reached", 6.0, 2.39);
  auto outcome = [&](const json& laplace) { return check(values(paper, worst, laplace), "table3.m.laplace").outcome; };
  EXPECT_EQ(outcome(run("laplace", "converged", 6.0, 5.709)), Outcome::kPass);
  // Worse than worst-cg by 10% but not than the paper's method: not clearly worse than both.
  EXPECT_EQ(outcome(run("laplace", "converged", 6.0, 2.8)), Outcome::kFail);
  EXPECT_EQ(outcome(run("laplace", "converged", 6.0, 2.0, 3)), Outcome::kPass);  // tangles
  EXPECT_EQ(check(values(paper, worst, nullptr), "table3.m.laplace").outcome, Outcome::kFail);
  json structured = values(paper, worst, run("laplace", "converged", 6.0, 2.0));
  structured["meshes"][0]["facts"]["structured"] = true;
  EXPECT_EQ(check(structured, "table3.m.laplace").outcome, Outcome::kSkip);
  json unavailable = values(paper, worst, run("laplace", "converged", 6.0, 5.0));
  unavailable["laplace_available"] = false;
  EXPECT_EQ(check(unavailable, "table3.m.laplace").outcome, Outcome::kFail);
}

TEST(Table3Checks, ObjectiveAndMeanAreJudgedOnlyWhereFewElementsAreBad) {
  json v = values(run("paper-cg", "local-minimum", 6.0, 2.73), run("worst-cg", "target-reached", 6.0, 2.39));
  EXPECT_EQ(check(v, "table3.m.objective").outcome, Outcome::kPass);
  EXPECT_EQ(check(v, "table3.m.mean").outcome, Outcome::kPass);
  v["meshes"][0]["mean"] = {1.5, 1.6};  // the mean rises
  EXPECT_EQ(check(v, "table3.m.mean").outcome, Outcome::kFail);
  v["meshes"][0]["few_bad"] = false;
  for (const std::string id : {"table3.m.objective", "table3.m.mean"}) {
    const auto c = check(v, id);
    EXPECT_EQ(c.outcome, Outcome::kSkip) << id;
    EXPECT_NE(c.note.find("5% of the elements are above p"), std::string::npos) << c.note;
    EXPECT_FALSE(c.measured.empty());
  }
}

TEST(Table3Checks, EveryCheckOfTheFirstMeshComesBeforeTheSecondsAndTheGradientCheckBetween) {
  json v = values(run("paper-cg", "local-minimum", 6.0, 2.73), run("worst-cg", "target-reached", 6.0, 2.39));
  json second = v["meshes"][0];
  second["mesh_id"] = "n";
  v["meshes"].push_back(second);
  std::vector<std::string> ids;
  for (const auto& c : reproductions::evaluate_checks(reproductions::table3_checks(), v, "test")) ids.push_back(c.id);
  const std::vector<std::string> expected = {
      "table3.m.cutoff", "table3.m.untangled", "table3.m.objective", "table3.m.mean", "table3.m.scaled-jacobian",
      "table3.n.cutoff", "table3.n.untangled", "table3.n.objective", "table3.n.mean", "table3.n.scaled-jacobian",
      "table3.cube_subdiv.numerical-gradient", "table3.m.laplace", "table3.n.laplace"};
  EXPECT_EQ(ids, expected);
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
