// Base64 as VTU uses it: the RFC 4648 test vectors, whitespace, separately padded blocks, and
// invalid input.
#include "mesh/base64.hpp"
#include "mesh/generators.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <string>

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

// The decoder as it reads text: whitespace skipped, '=' ending a block, 6 bits per character, a
// byte per 8 bits; the library's decoder takes groups of four at once and must agree with it.
std::optional<std::string> decode_char_by_char(std::string_view text) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::uint32_t buffer = 0;
  int bits = 0, padding = 0;
  for (char c : text) {
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
    if (c == '=') {
      ++padding;
      continue;
    }
    if (padding > 0) padding = bits = 0;
    const auto v = alphabet.find(c);
    if (v == std::string::npos) return std::nullopt;
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

TEST(Base64, LongTextsWithWhitespaceAndBlocksAgreeWithCharByChar) {
  mesh::SplitMix64 rng(4);
  std::string bytes(1000001, '\0');  // over 2^17 groups of four: decoded in parallel pieces
  for (char& c : bytes) c = static_cast<char>(rng.next());
  const std::string plain = encoded(bytes);
  EXPECT_EQ(mesh::base64_decode(plain), std::optional<std::string>(bytes));
  // One line break late in the run, inside a group: the pieces after it are redone.
  for (std::size_t at : {plain.size() * 3 / 4 + 1, plain.size() / 5 + 2, plain.size() - 3}) {
    std::string broken = plain;
    broken.insert(at, "\n");
    EXPECT_EQ(mesh::base64_decode(broken), std::optional<std::string>(bytes)) << at;
  }
  // Line breaks and blanks at random places (some inside groups of four), a header block before.
  std::string text = encoded("12345678");
  for (std::size_t i = 0; i < plain.size(); ++i) {
    text += plain[i];
    if (rng.next() % 61 == 0) text += (rng.next() % 2 ? "\n      " : " ");
  }
  const auto decoded = mesh::base64_decode(text);
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(*decoded, "12345678" + bytes);
  EXPECT_EQ(decoded, decode_char_by_char(text));
  // Blocks of every length run together, each padded.
  std::string blocks;
  for (std::size_t n = 0; n < 40; ++n) blocks += encoded(bytes.substr(n, n));
  EXPECT_EQ(mesh::base64_decode(blocks), decode_char_by_char(blocks));
  // An invalid character late in a long text.
  std::string bad = plain;
  bad[bad.size() - 5] = '*';
  EXPECT_EQ(mesh::base64_decode(bad), std::nullopt);
}

TEST(Base64, InvalidInput) {
  EXPECT_EQ(mesh::base64_decode("Zm9v!"), std::nullopt);
  EXPECT_EQ(mesh::base64_decode("Zm\x80v"), std::nullopt);
  EXPECT_EQ(mesh::base64_decode(std::string("Zm\0v", 4)), std::nullopt);
}

}  // namespace
}  // namespace hexshape::testing
