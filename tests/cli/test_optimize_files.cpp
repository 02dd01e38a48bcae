// hexshape optimize never loses a file: a write that fails leaves nothing under the final name
// (and no temporary beside it), a run that fails leaves an existing output as it was, and the
// input is never overwritten unless --in-place is given.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/optimizers/test_untangle_meshes.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <csignal>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace hexshape::testing {
namespace {

std::filesystem::path perturbed_box(const ScratchDir& scratch, const std::string& name) {
  const auto path = scratch / name;
  const RunResult r = run_hexshape({"generate", path.string(), "--cells", "5", "--perturb", "0.4", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

void expect_no_temporaries(const std::filesystem::path& folder) {
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    EXPECT_EQ(entry.path().filename().string().rfind(".hexshape-tmp", 0), std::string::npos) << entry.path();
}

TEST(OptimizeFiles, WriteIntoAMissingFolderFailsAndLeavesNothing) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "in.vtk");
  const auto output = scratch / "missing" / "out.vtk";
  const RunResult r = run_hexshape({"optimize", input.string(), output.string(), "--quiet"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("out.vtk"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(output));
  EXPECT_FALSE(std::filesystem::exists(scratch / "missing"));
  expect_no_temporaries(scratch.path());
}

// Runs hexshape with files limited to `bytes` (RLIMIT_FSIZE) and SIGXFSZ ignored, so a write past
// the limit fails the way a full disk does; returns the exit code.
int run_with_file_size_limit(const std::vector<std::string>& args, rlim_t bytes) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{bytes, bytes};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(127);
    std::string binary = HEXSHAPE_BINARY;
    std::vector<std::string> copy = args;
    std::vector<char*> argv{binary.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(OptimizeFiles, WriteThatRunsOutOfSpaceLeavesNothing) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "in.vtk");
  const auto output = scratch / "out.vtk";
  ASSERT_GT(std::filesystem::file_size(input), 8000u);
  const int code = run_with_file_size_limit({"optimize", input.string(), output.string(), "--quiet"}, 4000);
  EXPECT_EQ(code, 1);
  EXPECT_FALSE(std::filesystem::exists(output));
  expect_no_temporaries(scratch.path());
  // The same run without the limit works, so the failure was the write.
  EXPECT_EQ(run_hexshape({"optimize", input.string(), output.string(), "--quiet"}).exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(output));
}

TEST(OptimizeFiles, RenameThatFailsLeavesNoTemporary) {
  // OUT names an existing folder: the mesh is written to a temporary beside it, and the rename
  // onto the folder fails.
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "in.vtk");
  const auto output = scratch / "taken.vtk";
  std::filesystem::create_directory(output);
  const RunResult r = run_hexshape({"optimize", input.string(), output.string(), "--quiet"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_TRUE(std::filesystem::is_directory(output));
  expect_no_temporaries(scratch.path());
}

TEST(OptimizeFiles, FailedUntanglingLeavesAnExistingOutputAlone) {
  ScratchDir scratch;
  const auto input = scratch / "impossible.vtk";
  mesh::write_mesh(input, mirrored_boundary_box());
  const auto output = scratch / "out.vtk";
  write_text(output, "previous result\n");
  const RunResult r = run_hexshape({"optimize", input.string(), output.string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_EQ(read_text(output), "previous result\n");
  expect_no_temporaries(scratch.path());
}

TEST(OptimizeFiles, RefusesToOverwriteTheInput) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "in.vtk");
  const std::string before = read_text(input);
  for (const auto& same : {input, scratch.path() / "." / "in.vtk"}) {
    const RunResult r = run_hexshape({"optimize", input.string(), same.string(), "--quiet"});
    EXPECT_EQ(r.exit_code, 2) << same;
    EXPECT_NE(r.err.find("--in-place"), std::string::npos) << r.err;
    EXPECT_EQ(read_text(input), before);
  }
  // Through a hard link too: it is the same file.
  const auto link = scratch / "link.vtk";
  std::filesystem::create_hard_link(input, link);
  EXPECT_EQ(run_hexshape({"optimize", input.string(), link.string(), "--quiet"}).exit_code, 2);
  EXPECT_EQ(read_text(input), before);
}

TEST(OptimizeFiles, InPlaceOverwritesTheInput) {
  ScratchDir scratch;
  const auto input = perturbed_box(scratch, "in.vtk");
  const std::string before = read_text(input);
  const RunResult r = run_hexshape({"optimize", input.string(), input.string(), "--in-place", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_text(input), before);
  const mesh::HexMesh m = mesh::take_hex_mesh(mesh::read_mesh_file(input));
  EXPECT_EQ(m.num_cells(), 125);
  expect_no_temporaries(scratch.path());
}

}  // namespace
}  // namespace hexshape::testing
