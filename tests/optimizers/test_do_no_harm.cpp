// Do no harm (OptimizeRequest::do_no_harm, the fast preset's): a result with a lower min scaled
// Jacobian or a higher worst kappa/n than the start is cut back along the optimizer's move to
// the largest fraction that is no worse on both; a result that is better is returned as it is.
#include "mesh/mesh_file.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

// Converged Laplacian smoothing of cube_subdiv makes both measures worse (worst 4.50 -> 5.71,
// min SJ 0.137 -> 0.079; the Table III comparison).
TEST(DoNoHarm, CutsBackAResultThatIsWorseOnEitherMeasure) {
  const mesh::HexMesh input = mesh::take_hex_mesh(mesh::read_mesh_file(shared_mesh("gmsh/cube_subdiv.vtk")));
  optimizers::OptimizeRequest request;
  request.optimizer = "laplace";
  request.problem.threads = 1;
  request.options.stop_at_target = false;

  mesh::HexMesh harmed = input;
  const optimizers::OptimizeResult h = optimizers::optimize(harmed, request);
  ASSERT_LT(h.after.scaled_jacobian.min, h.before.scaled_jacobian.min);
  EXPECT_FALSE(h.no_harm.has_value());

  request.do_no_harm = true;
  mesh::HexMesh kept = input;
  const optimizers::OptimizeResult k = optimizers::optimize(kept, request);
  ASSERT_TRUE(k.no_harm.has_value());
  EXPECT_TRUE(k.no_harm->applied);
  EXPECT_GE(k.after.scaled_jacobian.min, k.before.scaled_jacobian.min);
  EXPECT_LE(k.after.condition.max, k.before.condition.max);
  EXPECT_EQ(k.after.tangled, 0);
  EXPECT_NE(k.summary.reason.find("do no harm"), std::string::npos) << k.summary.reason;
  // The report is the mesh's: measured again from the points returned.
  const metrics::QualitySummary again = metrics::summarize(kept);
  EXPECT_EQ(again.scaled_jacobian.min, k.after.scaled_jacobian.min);
  EXPECT_EQ(again.condition.max, k.after.condition.max);
  // Some of the move survives when it can: the points are the start moved by t of the way.
  if (k.no_harm->t > 0) EXPECT_NE(kept.points, input.points);
}

TEST(DoNoHarm, LeavesABetterResultAlone) {
  const mesh::HexMesh input = perturbed_box(5, 0.3, 2);
  optimizers::OptimizeRequest request;
  optimizers::apply(optimizers::preset("fast"), request);
  ASSERT_TRUE(request.do_no_harm);
  request.problem.threads = 1;
  mesh::HexMesh m = input;
  const optimizers::OptimizeResult r = optimizers::optimize(m, request);
  ASSERT_TRUE(r.no_harm.has_value());
  EXPECT_FALSE(r.no_harm->applied);
  EXPECT_EQ(r.no_harm->t, 1.0);
  EXPECT_LT(r.after.condition.max, r.before.condition.max);
  optimizers::OptimizeRequest paper;
  optimizers::apply(optimizers::preset("paper"), paper);
  EXPECT_FALSE(paper.do_no_harm);
}

TEST(DoNoHarm, TheCliDoesNoHarmUnlessAllowedWorse) {
  ScratchDir scratch;
  const auto in = shared_mesh("gmsh/cube_subdiv.vtk").string();
  const RunResult kept = run_hexshape({"optimize", in, (scratch / "k.vtk").string(), "--optimizer", "laplace",
                                       "--converge", "--json", "--quiet", "--threads", "1"});
  ASSERT_EQ(kept.exit_code, 0) << kept.err;
  const auto k = nlohmann::json::parse(kept.out);
  EXPECT_TRUE(k.at("do_no_harm").at("applied").get<bool>());
  EXPECT_GE(k.at("after").at("scaled_jacobian").at("min").get<double>(), k.at("before").at("scaled_jacobian").at("min").get<double>());
  const RunResult worse = run_hexshape({"optimize", in, (scratch / "w.vtk").string(), "--optimizer", "laplace",
                                        "--converge", "--json", "--quiet", "--threads", "1", "--allow-worse",
                                        "--no-sj-polish"});  // the polish would raise the min SJ again
  ASSERT_EQ(worse.exit_code, 0) << worse.err;
  const auto w = nlohmann::json::parse(worse.out);
  EXPECT_TRUE(w.at("do_no_harm").is_null());
  EXPECT_LT(w.at("after").at("scaled_jacobian").at("min").get<double>(), w.at("before").at("scaled_jacobian").at("min").get<double>());
}

}  // namespace
}  // namespace hexshape::testing
