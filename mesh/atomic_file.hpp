#pragma once
// Writes a file under a temporary name beside the target and renames it into place on commit(),
// so a failed or interrupted run never leaves a half-written file under the final name.
#include <filesystem>
#include <fstream>
#include <string>

namespace hexshape::mesh {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target, bool binary = false);
  ~AtomicFile();  // removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  void commit();  // flush, check, rename; throws InputError naming the target on failure
  const std::filesystem::path& temporary() const { return temporary_; }

  // A hidden name beside the target that keeps its extension (writers that pick the format by
  // extension, like OpenMesh's, write there).
  static std::filesystem::path temporary_path(const std::filesystem::path& target);

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

// Convenience: the whole content at once.
void write_file_atomically(const std::filesystem::path& target, const std::string& content);

}  // namespace hexshape::mesh
