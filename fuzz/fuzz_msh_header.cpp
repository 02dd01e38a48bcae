// libFuzzer target: mesh::parse_msh_version, the only bytes of a .msh file hexshape parses itself
// (gmsh parses the rest). Accepted: a version in [2, 3) or [4, 5); anything else must be one
// InputError line naming the file.
#include "mesh/error.hpp"
#include "mesh/gmsh_msh.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const double v = hexshape::mesh::parse_msh_version("fuzz.in", std::string_view(reinterpret_cast<const char*>(data), size));
    if (!((v >= 2.0 && v < 3.0) || (v >= 4.0 && v < 5.0))) {
      std::fprintf(stderr, "fuzz check failed: version %g accepted\n", v);
      std::abort();
    }
  } catch (const hexshape::InputError& e) {
    if (std::strchr(e.what(), '\n') != nullptr || std::strncmp(e.what(), "fuzz.in: ", 9) != 0) {
      std::fprintf(stderr, "fuzz check failed: bad message: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
