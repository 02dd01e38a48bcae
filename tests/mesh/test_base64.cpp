// Base64 as VTU uses it: the RFC 4648 test vectors, whitespace, separately padded blocks, and
// invalid input.
#include "mesh/base64.hpp"
#include "mesh/generators.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

std::string encoded(std::string_view bytes) {
  std::string out;
  mesh::base64_encode(bytes, out);
  return out;
}

TEST(Base64, Rfc4648Vectors) {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},          {"f", "Zg=="},         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},   {"foob", "Zm9vYg=="},  {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, code] : vectors) {
    EXPECT_EQ(encoded(plain), code);
    EXPECT_EQ(mesh::base64_decode(code), std::optional<std::string>(plain));
  }
}

TEST(Base64, RoundTripsEveryLength) {
  mesh::SplitMix64 rng(3);
  for (std::size_t n = 0; n < 70; ++n) {
    std::string bytes(n, '\0');
    for (char& c : bytes) c = static_cast<char>(rng.next());
    EXPECT_EQ(mesh::base64_decode(encoded(bytes)), std::optional<std::string>(bytes)) << n;
  }
}

TEST(Base64, WhitespaceAndConcatenatedBlocks) {
  EXPECT_EQ(mesh::base64_decode(" Zm9v\n Ym Fy\r\n\t"), std::optional<std::string>("foobar"));
  EXPECT_EQ(mesh::base64_decode("Zg==Zm8="), std::optional<std::string>("ffo"));
}

TEST(Base64, InvalidInput) {
  EXPECT_EQ(mesh::base64_decode("Zm9v!"), std::nullopt);
  EXPECT_EQ(mesh::base64_decode("Zm\x80v"), std::nullopt);
  EXPECT_EQ(mesh::base64_decode(std::string("Zm\0v", 4)), std::nullopt);
}

}  // namespace
}  // namespace hexshape::testing
