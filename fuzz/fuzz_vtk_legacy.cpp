// libFuzzer target: mesh::parse_vtk_legacy on arbitrary bytes (see fuzz_check.hpp for what counts as
// a finding).
#include "fuzz/fuzz_check.hpp"
#include "mesh/vtk_legacy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexshape::fuzz::run([](std::string bytes) { return hexshape::mesh::parse_vtk_legacy("fuzz.in", std::move(bytes)); }, data, size);
}
