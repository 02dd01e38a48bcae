// hexshape: sets the variables that libgomp and glibc read only when a process starts
// (startup_environment.hpp), then runs the program itself, hexshape-core, from the same folder
// (same process, same arguments). The program could set them and start itself again (it does
// when started directly), but loading it costs ~0.15 s of CPU (its 137 shared libraries, most of
// them gmsh's: bench/README.md, "Issue 15, fifth round"), paid twice that way; this launcher
// loads only the C and C++ runtime.
#include "cli/startup_environment.hpp"

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <unistd.h>

int main(int, char** argv) {
  for (const auto& [name, value] : hexshape::cli::startup_environment([](const char* n) { return std::getenv(n); }))
    setenv(name.c_str(), value.c_str(), 1);
  char self[PATH_MAX];
  const ssize_t length = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string program = "hexshape-core";
  if (length > 0) {
    const std::string path(self, static_cast<std::size_t>(length));
    program = path.substr(0, path.rfind('/') + 1) + program;
  }
  execv(program.c_str(), argv);
  std::fprintf(stderr, "hexshape: error: cannot start %s: %s\n", program.c_str(), std::strerror(errno));
  return 127;
}
