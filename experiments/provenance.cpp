#include "experiments/provenance.hpp"

#include <omp.h>
#include <sys/utsname.h>

#include <array>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#ifndef HEXSHAPE_VERSION
#define HEXSHAPE_VERSION "unknown"
#endif
#ifndef HEXSHAPE_SOURCE_ROOT
#define HEXSHAPE_SOURCE_ROOT "."
#endif
#ifndef HEXSHAPE_BUILD_TYPE
#define HEXSHAPE_BUILD_TYPE "unknown"
#endif

namespace hexshape::experiments {
namespace {

// The first line a shell command prints, "" when it fails.
std::string first_line_of(const std::string& command) {
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return "";
  std::array<char, 256> buffer{};
  std::string line;
  if (std::fgets(buffer.data(), buffer.size(), pipe)) line = buffer.data();
  const int status = ::pclose(pipe);
  if (status != 0) return "";
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

}  // namespace

Json build_info() {
  const std::string git = "git -C '" + std::string(HEXSHAPE_SOURCE_ROOT) + "' ";
  const std::string commit = first_line_of(git + "rev-parse HEAD 2>/dev/null");
  Json j = {{"version", HEXSHAPE_VERSION}, {"build_type", HEXSHAPE_BUILD_TYPE}};
  j["git_commit"] = commit.empty() ? Json(nullptr) : Json(commit);
  j["git_dirty"] = commit.empty() ? Json(nullptr)
                                  : Json(!first_line_of(git + "status --porcelain --untracked-files=no 2>/dev/null").empty());
#if defined(__clang__)
  j["compiler"] = "clang " __clang_version__;
#elif defined(__GNUC__)
  j["compiler"] = "gcc " __VERSION__;
#else
  j["compiler"] = "unknown";
#endif
  return j;
}

Json machine_info() {
  Json j;
  j["cores"] = std::thread::hardware_concurrency();
  j["openmp_max_threads"] = omp_get_max_threads();
  std::string model;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(line.find_first_not_of(" \t", colon + 1));
      break;
    }
  }
  j["cpu_model"] = model.empty() ? Json(nullptr) : Json(model);
  struct utsname u {};
  if (::uname(&u) == 0) j["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
  return j;
}

std::string utc_timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

}  // namespace hexshape::experiments
