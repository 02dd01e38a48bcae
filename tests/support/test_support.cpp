#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace hexshape::testing {

std::filesystem::path shared_dir() {
  const std::filesystem::path dir = HEXSHAPE_SHARED_DIR;
  if (!std::filesystem::is_directory(dir / "meshes")) {
    ADD_FAILURE() << "the shared folder " << dir
                  << " is missing (expected ../shared beside the project root with meshes/ inside; "
                     "configure with -DHEXSHAPE_SHARED_DIR=... to point elsewhere)";
    throw std::runtime_error("shared folder missing: " + dir.string());
  }
  return dir;
}

std::filesystem::path shared_mesh(const std::string& relative) { return shared_dir() / "meshes" / relative; }

std::vector<std::filesystem::path> shared_meshes() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(shared_dir() / "meshes"))
    if (entry.path().extension() == ".vtk") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() /
          ("hexshape-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  std::filesystem::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

int lines_in(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n')) + (!text.empty() && text.back() != '\n');
}

void expect_one_line_error(const RunResult& r, int code, const std::string& mention) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(lines_in(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::filesystem::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

RunResult run_hexshape(const std::vector<std::string>& args) {
  ScratchDir scratch;
  const auto out_path = scratch / "stdout", err_path = scratch / "stderr";
  RunResult result;
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string binary = HEXSHAPE_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!std::freopen(out_path.c_str(), "w", stdout) || !std::freopen(err_path.c_str(), "w", stderr)) _exit(127);
    ::execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = read_text(out_path);
  result.err = read_text(err_path);
  return result;
}

}  // namespace hexshape::testing
