// libFuzzer target: mesh::parse_obj and mesh::parse_off on arbitrary bytes (both, one after
// the other; see fuzz_check.hpp for what counts as a finding).
#include "fuzz/fuzz_check.hpp"
#include "mesh/obj_off.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hexshape::fuzz::run([](std::string bytes) { return hexshape::mesh::parse_obj("fuzz.obj", std::move(bytes)); }, data, size);
  return hexshape::fuzz::run([](std::string bytes) { return hexshape::mesh::parse_off("fuzz.off", std::move(bytes)); }, data,
                             size);
}
