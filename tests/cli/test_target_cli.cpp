// `hexshape optimize --target ideal|initial`: ideal is the default bit for bit (the same output
// bytes), initial is reported in --json, and a bad value is one line.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace hexshape::testing {
namespace {

TEST(TargetCli, IdealIsTheDefaultBitForBit) {
  ScratchDir scratch;
  const auto in = shared_mesh("gmsh/cube_subdiv.vtk").string();
  const std::vector<std::string> common = {"--json", "--quiet", "--max-iterations", "15", "--threads", "1"};
  auto run = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args = {"optimize", in, (scratch / out).string()};
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), extra.begin(), extra.end());
    return run_hexshape(args);
  };
  const RunResult a = run("default.vtk", {}), b = run("ideal.vtk", {"--target", "ideal"});
  const RunResult c = run("initial.vtk", {"--target", "initial"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(read_text(scratch / "default.vtk"), read_text(scratch / "ideal.vtk"));
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out), jc = nlohmann::json::parse(c.out);
  EXPECT_EQ(ja.at("target"), "ideal");
  EXPECT_EQ(jc.at("target"), "initial");
  EXPECT_EQ(ja.at("after"), jb.at("after"));
  EXPECT_EQ(ja.at("iterations"), jb.at("iterations"));
  // The initial target asks for something else: another result.
  EXPECT_NE(read_text(scratch / "default.vtk"), read_text(scratch / "initial.vtk"));
  EXPECT_EQ(jc.at("after").at("tangled"), 0);
}

TEST(TargetCli, ABadTargetIsOneLine) {
  ScratchDir scratch;
  const auto in = shared_mesh("gmsh/cube_subdiv.vtk").string();
  const auto out = (scratch / "o.vtk").string();
  expect_one_line_error(run_hexshape({"optimize", in, out, "--target", "reference"}), 2, "--target");
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace hexshape::testing
