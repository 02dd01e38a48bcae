// The fast preset's budget past the target p (OptimizerOptions::target_budget): a small mesh
// goes on converging past p, a mesh that spent the budget on its way to p stops there exactly as
// without it, and the result does not depend on the thread count.
#include "optimizer_test_util.hpp"

#include "optimizers/line_search.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "tests/support/test_support.hpp"

namespace hexshape::testing {
namespace {

optimizers::OptimizeRequest fast(int threads) {
  optimizers::OptimizeRequest request;
  optimizers::apply(optimizers::preset("fast"), request);
  request.problem.threads = threads;
  return request;
}

mesh::HexMesh biased_block() {
  return mesh::take_hex_mesh(mesh::read_mesh_file(shared_mesh("mesquite/1000hex-block-internal-bias.vtk")));
}

TEST(TargetBudget, TheFastPresetSetsItAndThePaperPresetDoesNot) {
  EXPECT_GT(optimizers::preset("fast").target_budget, 0);
  EXPECT_EQ(optimizers::preset("paper").target_budget, 0);
}

// Mesquite's biased block (1 000 hexes, boundary fixed: the optimum is the uniform grid) reaches
// p = 2 after 63 evaluations; stopped there and polished it was 1.310 / 0.723. Within the
// budget it converges to the grid.
TEST(TargetBudget, TheBiasedMesquiteBlockConvergesUnderTheFastPreset) {
  mesh::HexMesh m = biased_block();
  const optimizers::OptimizeResult r = optimizers::optimize(m, fast(2));
  EXPECT_LT(r.after.condition.max, 1.0 + 1e-6);
  EXPECT_GT(r.after.scaled_jacobian.min, 1.0 - 1e-6);
  // The budget is looked at once per iteration, so the run may pass it by one iteration's line
  // search at most: its trials, its extrapolations and the gradient at the accepted point.
  const optimizers::LineSearchOptions search;
  const long one_search = search.max_trials + search.max_extrapolations + 1;
  EXPECT_LE(r.summary.evaluations * r.active_cells, optimizers::preset("fast").target_budget + one_search * r.active_cells);

  optimizers::OptimizeRequest at_p = fast(2);
  at_p.options.target_budget = 0;
  mesh::HexMesh stopped = biased_block();
  const optimizers::OptimizeResult s = optimizers::optimize(stopped, at_p);
  EXPECT_EQ(s.summary.status, optimizers::Status::kTargetReached);
  EXPECT_GT(s.after.condition.max, 1.1) << "without the budget the run stops at p";
  EXPECT_LT(s.summary.evaluations, r.summary.evaluations);
}

TEST(TargetBudget, TheResultDoesNotDependOnTheThreadCount) {
  mesh::HexMesh one = biased_block(), two = biased_block();
  const optimizers::OptimizeResult a = optimizers::optimize(one, fast(1)), b = optimizers::optimize(two, fast(2));
  EXPECT_TRUE(one.points == two.points);
  EXPECT_EQ(a.summary.evaluations, b.summary.evaluations);
}

// A budget spent before p is reached (here: less than one evaluation of the mesh) changes
// nothing: the run stops at the first iterate below p, bit for bit as with no budget.
TEST(TargetBudget, ABudgetSpentOnTheWayToTheTargetStopsThereAsWithout) {
  const mesh::HexMesh input = perturbed_box(6, 0.3, 5);
  optimizers::OptimizeRequest none = fast(1), spent = fast(1);
  none.options.target_budget = 0;
  spent.options.target_budget = input.num_cells() - 1;
  mesh::HexMesh a = input, b = input;
  const optimizers::OptimizeResult ra = optimizers::optimize(a, none), rb = optimizers::optimize(b, spent);
  ASSERT_EQ(ra.summary.status, optimizers::Status::kTargetReached);
  EXPECT_TRUE(a.points == b.points);
  EXPECT_EQ(ra.summary.evaluations, rb.summary.evaluations);
  EXPECT_EQ(rb.summary.status, optimizers::Status::kTargetReached);

  // The whole budget: it goes on past p (more evaluations, a lower worst condition).
  mesh::HexMesh c = input;
  const optimizers::OptimizeResult rc = optimizers::optimize(c, fast(1));
  EXPECT_GT(rc.summary.evaluations, ra.summary.evaluations);
  EXPECT_LT(rc.after.condition.max, ra.after.condition.max);
}

}  // namespace
}  // namespace hexshape::testing
