// libFuzzer target: mesh::parse_vtu on arbitrary bytes (see fuzz_check.hpp for what counts as
// a finding).
#include "fuzz/fuzz_check.hpp"
#include "mesh/vtu.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hexshape::fuzz::run([](std::string bytes) { return hexshape::mesh::parse_vtu("fuzz.in", std::move(bytes)); }, data, size);
}
