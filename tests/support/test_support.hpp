#pragma once
// Helpers shared by the tests: where the shared meshes are, scratch folders, running the CLI.
#include <filesystem>
#include <string>
#include <vector>

namespace hexshape::testing {

// ../shared (or HEXSHAPE_SHARED_DIR); fails the calling test with a clear message if missing.
std::filesystem::path shared_dir();
std::filesystem::path shared_mesh(const std::string& relative);
// Every .vtk file under shared/meshes.
std::vector<std::filesystem::path> shared_meshes();

// A fresh, empty folder for one test, removed when the object goes away.
class ScratchDir {
 public:
  ScratchDir();
  ~ScratchDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs build/bin/hexshape with the arguments (no shell quoting issues: arguments are passed
// through a temporary argv file).
RunResult run_hexshape(const std::vector<std::string>& args);

// Lines in `text` (a last line without '\n' counts).
int lines_in(const std::string& text);
// Exit `code`, nothing on stdout, exactly one line on stderr that mentions `mention`.
void expect_one_line_error(const RunResult& r, int code, const std::string& mention);

std::string read_text(const std::filesystem::path& path);
void write_text(const std::filesystem::path& path, const std::string& content);

}  // namespace hexshape::testing
