// hexshape optimize stopped by Ctrl-C (SIGINT) and by its time limit: both write the best
// untangled mesh reached; SIGINT exits 130 and marks the run interrupted, the time limit is a
// normal stop (exit 0, status time-limit).
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace hexshape::testing {
namespace {

// Starts hexshape with stdout and stderr redirected to files; returns its pid.
pid_t start_hexshape(const std::vector<std::string>& args, const std::filesystem::path& out,
                     const std::filesystem::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::string binary = HEXSHAPE_BINARY;
    std::vector<std::string> copy = args;
    std::vector<char*> argv{binary.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!std::freopen(out.c_str(), "w", stdout) || !std::freopen(err.c_str(), "w", stderr)) _exit(127);
    ::execv(binary.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The CPU seconds (user + system) the process has used so far, from /proc/PID/stat.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
  std::istringstream rest(stat.substr(stat.rfind(')') + 2));
  std::string field;
  double ticks = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i)
    if (i >= 14) ticks += std::stod(field);
  return ticks / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// A 40^3 perturbed grid: paper-cg with --converge takes well over a second on it.
std::filesystem::path big_mesh(const ScratchDir& scratch) {
  const auto path = scratch / "grid40.vtk";
  const RunResult r = run_hexshape({"generate", path.string(), "--cells", "40", "--perturb", "0.3", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

void expect_untangled_mesh(const std::filesystem::path& path) {
  ASSERT_TRUE(std::filesystem::exists(path));
  const mesh::HexMesh m = mesh::take_hex_mesh(mesh::read_mesh_file(path));
  EXPECT_EQ(m.num_cells(), 64000);
  EXPECT_EQ(metrics::summarize(m).tangled, 0);
}

TEST(OptimizeInterrupt, SigintWritesTheBestMeshAndExits130) {
  ScratchDir scratch;
  const auto input = big_mesh(scratch);
  const auto output = scratch / "out.vtk";
  const pid_t pid = start_hexshape({"optimize", input.string(), output.string(), "--optimizer", "paper-cg", "--converge", "--json"},
                                   scratch / "stdout", scratch / "stderr");
  // Reading the input takes a few milliseconds of CPU; after half a CPU second the optimizer is
  // running, however loaded the machine (a fixed sleep could interrupt the reading).
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (cpu_seconds(pid) < 0.5 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const int code = wait_exit_code(pid);
  EXPECT_EQ(code, 130) << read_text(scratch / "stderr");
  expect_untangled_mesh(output);
  const nlohmann::json j = nlohmann::json::parse(read_text(scratch / "stdout"));
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["output"], output.string());
  EXPECT_EQ(j["after"]["tangled"], 0);
  // Nothing half-written is left beside the output.
  for (const auto& entry : std::filesystem::directory_iterator(scratch.path()))
    EXPECT_EQ(entry.path().filename().string().rfind(".hexshape-tmp", 0), std::string::npos) << entry.path();
}

TEST(OptimizeInterrupt, TimeLimitIsANormalStop) {
  ScratchDir scratch;
  const auto input = big_mesh(scratch);
  const auto output = scratch / "out.vtk";
  const RunResult r = run_hexshape({"optimize", input.string(), output.string(), "--optimizer", "paper-cg", "--converge",
                                    "--time-limit", "0.5", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  expect_untangled_mesh(output);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "time-limit");
  EXPECT_EQ(j["interrupted"], false);
}

}  // namespace
}  // namespace hexshape::testing
