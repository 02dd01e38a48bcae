// `hexshape optimize --boundary slide`: the JSON report and the per-node distance array, and the
// usage errors (an unknown mode, a feature angle out of range, a quad mesh) as one line each.
#include "mesh/mesh_file.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <string>
#include <vector>

namespace hexshape::testing {
namespace {

TEST(BoundarySlideCli, ReportsTheSurfaceAndTheDeviationAndWritesTheDistanceArray) {
  ScratchDir scratch;
  const auto mesh = shared_mesh("gmsh/cube_subdiv.vtk");
  const auto out = scratch / "out.vtu";
  const RunResult r = run_hexshape({"optimize", mesh.string(), out.string(), "--boundary", "slide", "--json", "--quiet",
                                    "--max-iterations", "30", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& b = j.at("boundary");
  EXPECT_EQ(b.at("mode"), "slide");
  EXPECT_GT(b.at("sliding_nodes").get<int>(), 0);
  EXPECT_GE(b.at("corners").get<int>(), 8);  // the cube's corners at least
  EXPECT_GE(b.at("deviation").at("max").get<double>(), 0.0);
  EXPECT_LT(b.at("deviation").at("max").get<double>(), 0.01);
  EXPECT_EQ(j.at("after").at("tangled"), 0);
  const std::string vtu = read_text(out);
  EXPECT_NE(vtu.find("Name=\"boundary_distance\""), std::string::npos);

  const RunResult fixed = run_hexshape({"optimize", mesh.string(), (scratch / "f.vtk").string(), "--json", "--quiet",
                                        "--max-iterations", "5"});
  ASSERT_EQ(fixed.exit_code, 0) << fixed.err;
  EXPECT_EQ(nlohmann::json::parse(fixed.out).at("boundary").at("mode"), "fixed");
}

TEST(BoundarySlideCli, BadModesAnglesAndQuadMeshesAreOneLine) {
  ScratchDir scratch;
  const auto hex = shared_mesh("gmsh/cube_subdiv.vtk").string();
  const auto out = (scratch / "o.vtk").string();
  expect_one_line_error(run_hexshape({"optimize", hex, out, "--boundary", "sideways"}), 2, "--boundary");
  expect_one_line_error(run_hexshape({"optimize", hex, out, "--boundary", "slide", "--feature-angle", "0"}), 2,
                        "--feature-angle");
  expect_one_line_error(run_hexshape({"optimize", hex, out, "--boundary", "slide", "--feature-angle", "180"}), 2,
                        "--feature-angle");
  const auto quad = shared_mesh("mesquite/quads/horse20x10_2_4.vtk").string();
  expect_one_line_error(run_hexshape({"optimize", quad, out, "--boundary", "slide", "--quiet"}), 1,
                        "quad mesh is a surface itself");
  EXPECT_FALSE(std::filesystem::exists(out));
}


// --max-surface-deviation bounds what the polish does to the reported two-sided distance: within
// the bound, or the shape stage's (the run without the polish) where that is more; with a loose
// bound the polish lifts the cube's surface past it. Out-of-range values are one line.
TEST(BoundarySlideCli, TheSurfaceDeviationBoundHoldsForTheReportedDistance) {
  ScratchDir scratch;
  const auto mesh = shared_mesh("gmsh/cube_subdiv.vtk").string();
  const auto deviation = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"optimize", mesh, (scratch / "o.vtu").string(), "--boundary", "slide", "--json", "--quiet",
                                     "--max-iterations", "30", "--threads", "1"};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run_hexshape(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out).at("boundary").at("deviation").at("max").get<double>();
  };
  const double shape_stage = deviation({"--no-sj-polish"});
  const double cap = 0.002, allowed = std::max(cap, shape_stage);
  EXPECT_GT(deviation({"--max-surface-deviation", "1"}), allowed) << "the polish stays within the cap unbounded: nothing tested";
  EXPECT_LE(deviation({"--max-surface-deviation", "0.002"}), allowed * (1 + 1e-12));
  const auto out = (scratch / "bad.vtk").string();
  expect_one_line_error(run_hexshape({"optimize", mesh, out, "--boundary", "slide", "--max-surface-deviation", "-0.1"}), 2,
                        "--max-surface-deviation");
  expect_one_line_error(run_hexshape({"optimize", mesh, out, "--boundary", "slide", "--max-surface-deviation", "2"}), 2,
                        "--max-surface-deviation");
}

}  // namespace
}  // namespace hexshape::testing
