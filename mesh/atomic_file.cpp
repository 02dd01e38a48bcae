#include "mesh/atomic_file.hpp"

#include "mesh/error.hpp"

#include <unistd.h>

namespace hexshape::mesh {

std::filesystem::path AtomicFile::temporary_path(const std::filesystem::path& target) {
  return target.parent_path() /
         (".hexshape-tmp-" + std::to_string(::getpid()) + "-" + target.filename().string());
}

AtomicFile::AtomicFile(std::filesystem::path target, bool binary) : target_(std::move(target)) {
  temporary_ = temporary_path(target_);
  out_.open(temporary_, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
  if (!out_) throw InputError(target_.string() + ": cannot write (does the folder exist?)");
  out_.exceptions(std::ios::goodbit);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) throw InputError(target_.string() + ": write failed (disk full?)");
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) throw InputError(target_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
}

void write_file_atomically(const std::filesystem::path& target, const std::string& content) {
  AtomicFile file(target, true);
  file.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  file.commit();
}

}  // namespace hexshape::mesh
