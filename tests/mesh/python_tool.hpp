#pragma once
// Runs a Python script with Debian's /usr/bin/python3, for tests that check hexshape's files
// against other software (meshio, gmsh) reading or writing them.
#include "tests/support/test_support.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

namespace hexshape::testing {

// True when /usr/bin/python3 can import every module named (space separated).
inline bool python_has(const std::string& modules) {
  std::string code;
  for (std::size_t i = 0, j; i < modules.size(); i = j + 1) {
    j = modules.find(' ', i);
    if (j == std::string::npos) j = modules.size();
    code += "import " + modules.substr(i, j - i) + ";";
  }
  return std::system(("/usr/bin/python3 -c '" + code + "' >/dev/null 2>&1").c_str()) == 0;
}

// Writes `code` to dir/name.py and runs it with dir as its working folder; returns the exit
// status (0 = success) and leaves its output in dir/name.out.
inline int run_python(const ScratchDir& dir, const std::string& name, const std::string& code) {
  write_text(dir / (name + ".py"), code);
  const std::string command = "cd '" + dir.path().string() + "' && /usr/bin/python3 " + name + ".py > " + name +
                              ".out 2>&1";
  const int status = std::system(command.c_str());
  return status == 0 ? 0 : (WIFEXITED(status) ? WEXITSTATUS(status) : 128);
}

}  // namespace hexshape::testing
