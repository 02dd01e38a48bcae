// hexshape optimize on tangled inputs: untangles first by default, refuses with one line under
// --untangle never, and exits 4 with one line (writing nothing unless --write-partial) when the
// mesh cannot be untangled with its boundary fixed.
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "tests/optimizers/test_untangle_meshes.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>

namespace hexshape::testing {
namespace {

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

TEST(OptimizeUntangle, TangledInputIsUntangledThenImproved) {
  ScratchDir scratch;
  for (const std::string relative : {"mesquite/pave2.e.vtk", "mesquite/hex_5_tangled.vtk"}) {
    const auto output = scratch / "out.vtk";
    const RunResult r = run_hexshape({"optimize", shared_mesh(relative).string(), output.string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << relative << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["untangle"]["status"], "untangled") << relative;
    EXPECT_GT(j["before"]["tangled"].get<int>(), 0);
    EXPECT_EQ(j["after"]["tangled"], 0);
    EXPECT_LT(j["after"]["condition"]["max"].get<double>(), 2.0) << relative;  // the default target p
    const mesh::HexMesh m = mesh::take_hex_mesh(mesh::read_mesh_file(output));
    EXPECT_EQ(metrics::summarize(m).tangled, 0);
  }
}

TEST(OptimizeUntangle, TangledQuadMeshes) {
  ScratchDir scratch;
  for (const std::string relative : {"mesquite/quads/tangled_quad.vtk", "mesquite/quads/inverted-hole-1.vtk"}) {
    const RunResult r = run_hexshape({"optimize", shared_mesh(relative).string(), (scratch / "out.vtk").string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << relative << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["untangle"]["status"], "untangled") << relative;
    EXPECT_EQ(j["untangle"]["tangled"]["after"], 0);
    EXPECT_EQ(j["after"]["tangled"], 0);
  }
}

TEST(OptimizeUntangle, NeverOnATangledInputFailsWithOneLine) {
  ScratchDir scratch;
  const auto output = scratch / "out.vtk";
  const RunResult r = run_hexshape(
      {"optimize", shared_mesh("mesquite/hex_5_tangled.vtk").string(), output.string(), "--untangle", "never"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("tangled"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(output));
}

TEST(OptimizeUntangle, ImpossibleMeshExits4WithOneLine) {
  ScratchDir scratch;
  const auto mirrored = scratch / "mirrored.vtk", crossed = scratch / "crossed.vtk";
  mesh::write_mesh(mirrored, mirrored_boundary_box());
  mesh::write_mesh(crossed, crossed_boundary_quads());
  for (const auto& input : {mirrored, crossed}) {
    const auto output = scratch / "out.vtk";
    const RunResult r = run_hexshape({"optimize", input.string(), output.string(), "--quiet"});
    EXPECT_EQ(r.exit_code, 4) << input << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("could not untangle"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("nothing written"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(output));

    const RunResult partial = run_hexshape({"optimize", input.string(), output.string(), "--quiet", "--write-partial"});
    EXPECT_EQ(partial.exit_code, 4) << partial.err;
    EXPECT_EQ(lines(partial.err), 1) << partial.err;
    EXPECT_TRUE(std::filesystem::exists(output));
    std::filesystem::remove(output);
  }
}

TEST(OptimizeUntangle, JsonReportsTheFailure) {
  ScratchDir scratch;
  const auto input = scratch / "crossed.vtk";
  mesh::write_mesh(input, crossed_boundary_quads());
  const RunResult r = run_hexshape({"optimize", input.string(), (scratch / "out.vtk").string(), "--json"});
  EXPECT_EQ(r.exit_code, 4);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["untangle"]["success"], false);
  EXPECT_EQ(j["untangle"]["status"], "stalled");
  EXPECT_EQ(j["output"], nullptr);
  EXPECT_EQ(j["status"], "failed");
}

TEST(OptimizeUntangle, UntangleOnlyAndMethodChoice) {
  ScratchDir scratch;
  const std::string input = shared_mesh("mesquite/hex_5_tangled.vtk").string();
  const auto output = (scratch / "out.vtk").string();
  for (const std::string method : {"knupp", "regularized"}) {
    const RunResult r = run_hexshape({"optimize", input, output, "--optimizer", "untangle", "--untangle-method", method, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["untangle"]["method"], method);
    EXPECT_EQ(j["after"]["tangled"], 0);
    EXPECT_EQ(j["optimizer"], "untangle-" + method);
  }
  const RunResult r = run_hexshape({"optimize", input, output, "--optimizer", "untangle-knupp", "--json",
                                    "--untangle-settings", "{\"beta\": 0.05, \"exponent\": 1}"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["untangle"]["method"], "knupp");
}

TEST(OptimizeUntangle, BadOptionsAreUsageErrors) {
  ScratchDir scratch;
  const std::string input = shared_mesh("mesquite/hex_5_tangled.vtk").string();
  const auto output = (scratch / "out.vtk").string();
  EXPECT_EQ(run_hexshape({"optimize", input, output, "--untangle", "sometimes"}).exit_code, 2);
  EXPECT_EQ(run_hexshape({"optimize", input, output, "--untangle-method", "laplace"}).exit_code, 2);
  EXPECT_EQ(run_hexshape({"optimize", input, output, "--untangle-settings", "{oops"}).exit_code, 2);
  const RunResult unknown = run_hexshape({"optimize", input, output, "--untangle-settings", "{\"betta\": 1}"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("betta"), std::string::npos) << unknown.err;
  EXPECT_FALSE(std::filesystem::exists(output));
}

}  // namespace
}  // namespace hexshape::testing
