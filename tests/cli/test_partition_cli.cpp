// hexshape partition: the summary (table and --json) agrees with the pieces on disk, the .pvtu
// it writes is read back as the mesh by quality, convert and optimize, and bad input, a missing
// piece or a failed write are one-line errors that leave no index under the final name.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/pvtu.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <csignal>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace hexshape::testing {
namespace {

std::filesystem::path perturbed_box(const ScratchDir& scratch, const std::string& name, int cells = 6) {
  const auto path = scratch / name;
  const RunResult r =
      run_hexshape({"generate", path.string(), "--cells", std::to_string(cells), "--perturb", "0.3", "--seed", "4", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

TEST(PartitionCli, JsonSummaryMatchesThePiecesOnDisk) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "box.vtk");
  const RunResult r = run_hexshape({"partition", input.string(), (scratch / "out").string(), "--parts", "4", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["parts"], 4);
  EXPECT_EQ(j["cells"], 216);
  EXPECT_EQ(j["nodes"], 343);
  EXPECT_EQ(j["index"], (scratch / "out" / "box.pvtu").string());
  int sum = 0;
  long halo = 0;
  for (int k = 0; k < 4; ++k) {
    const auto& part = j["per_part"][k];
    sum += part["own_cells"].get<int>();
    halo += part["halo_bytes_per_exchange"].get<long>();
    EXPECT_EQ(j["elements_per_part"][k], part["own_cells"]);
    EXPECT_EQ(j["ghost_cells_per_part"][k], part["ghost_cells"]);
    const mesh::MeshFile piece = mesh::read_mesh_file(j["pieces"][k].get<std::string>());
    EXPECT_EQ(static_cast<int>(piece.hexes.size()), part["own_cells"].get<int>() + part["ghost_cells"].get<int>());
    EXPECT_EQ(piece.points.cols(), part["nodes"].get<int>());
    EXPECT_GT(part["ghost_cells"].get<int>(), 0);
  }
  EXPECT_EQ(sum, 216);
  EXPECT_EQ(j["halo_bytes_per_exchange"], halo);
  EXPECT_GT(j["edge_cut"].get<int>(), 0);
  EXPECT_GT(j["shared_nodes"].get<int>(), 0);
  EXPECT_FALSE(std::filesystem::exists(scratch / "out" / "box_4.vtu"));

  const RunResult table = run_hexshape({"partition", input.string(), (scratch / "out").string(), "--parts", "2"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const char* expected : {"edge cut: ", "shared nodes: ", "own cells", "ghosts", "halo bytes", "total"})
    EXPECT_NE(table.out.find(expected), std::string::npos) << expected << " not in\n" << table.out;
  EXPECT_EQ(mesh::read_pvtu_index(scratch / "out" / "box.pvtu").pieces.size(), 2u);
}

TEST(PartitionCli, TheIndexIsReadAsTheWholeMeshByOtherCommands) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "box.vtk");
  ASSERT_EQ(run_hexshape({"partition", input.string(), scratch.path().string(), "--parts", "3", "--quiet"}).exit_code, 0);
  const auto index = scratch / "box.pvtu";
  const RunResult whole = run_hexshape({"quality", input.string(), "--json"});
  const RunResult pieced = run_hexshape({"quality", index.string(), "--json"});
  ASSERT_EQ(pieced.exit_code, 0) << pieced.err;
  auto a = nlohmann::json::parse(whole.out), b = nlohmann::json::parse(pieced.out);
  a.erase("mesh");
  b.erase("mesh");
  EXPECT_EQ(a, b) << "the joined pieces are not the mesh";

  ASSERT_EQ(run_hexshape({"convert", index.string(), (scratch / "joined.vtk").string(), "--quiet"}).exit_code, 0);
  const mesh::HexMesh original = mesh::take_hex_mesh(mesh::read_mesh_file(input));
  expect_same_mesh(original, mesh::read_mesh_file(scratch / "joined.vtk"), true, "convert from .pvtu");

  const RunResult opt = run_hexshape({"optimize", index.string(), (scratch / "opt.pvtu").string(), "--quiet", "--json"});
  ASSERT_EQ(opt.exit_code, 0) << opt.err;
  EXPECT_TRUE(std::filesystem::exists(scratch / "opt_0.vtu"));
  const RunResult after = run_hexshape({"quality", (scratch / "opt.pvtu").string(), "--json"});
  ASSERT_EQ(after.exit_code, 0) << after.err;
  EXPECT_LT(nlohmann::json::parse(after.out)["condition"]["max"].get<double>(),
            a["condition"]["max"].get<double>());
}

TEST(PartitionCli, BadUsageAndBadInputAreOneLine) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "box.vtk", 2);
  const std::string out = (scratch / "out").string();
  expect_one_line_error(run_hexshape({"partition", input.string(), out}), 2, "--parts");
  expect_one_line_error(run_hexshape({"partition", input.string(), out, "--parts", "0"}), 2, "--parts");
  expect_one_line_error(run_hexshape({"partition", input.string(), out, "--parts", "9"}), 1, "parts");
  expect_one_line_error(run_hexshape({"partition", (scratch / "none.vtk").string(), out, "--parts", "2"}), 1, "none.vtk");
  write_text(scratch / "file", "x");
  expect_one_line_error(run_hexshape({"partition", input.string(), (scratch / "file").string(), "--parts", "2"}), 1, "file");
  EXPECT_FALSE(std::filesystem::exists(out + "/box.pvtu"));
}

TEST(PartitionCli, AMissingPieceIsOneLineNamingTheIndexLineAndThePiece) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "box.vtk", 4);
  ASSERT_EQ(run_hexshape({"partition", input.string(), scratch.path().string(), "--parts", "3", "--quiet"}).exit_code, 0);
  std::filesystem::remove(scratch / "box_2.vtu");
  const std::string index = (scratch / "box.pvtu").string();
  const RunResult r = run_hexshape({"quality", index});
  expect_one_line_error(r, 1, index + ":");
  EXPECT_NE(r.err.find("piece 2 (box_2.vtu)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;
}

// With files limited in size (SIGXFSZ ignored, as on a full disk), writing fails part-way: the
// command fails with one line and no index (old or new) names a mix of pieces.
TEST(PartitionCli, AFailedWriteLeavesNoIndex) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "box.vtk", 12);
  const auto out = scratch / "out";
  ASSERT_EQ(run_hexshape({"partition", input.string(), out.string(), "--parts", "2", "--quiet"}).exit_code, 0);
  ASSERT_TRUE(std::filesystem::exists(out / "box.pvtu"));
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{60000, 60000};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    const RunResult r = run_hexshape({"partition", input.string(), out.string(), "--parts", "3", "--quiet"});
    std::_Exit(r.exit_code == 1 && lines_in(r.err) == 1 ? 0 : 10 + r.exit_code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "expected exit 1 with one line";
  EXPECT_FALSE(std::filesystem::exists(out / "box.pvtu"));
  for (const auto& entry : std::filesystem::directory_iterator(out))
    EXPECT_EQ(entry.path().filename().string().rfind(".hexshape-tmp", 0), std::string::npos) << entry.path();
}

}  // namespace
}  // namespace hexshape::testing
