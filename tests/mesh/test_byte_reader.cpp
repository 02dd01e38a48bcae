// ByteReader: tokens, lines and line counts, number parsing, room checks at their exact
// boundaries, and error places (line, or byte once binary data was read); the parallel number
// runs against reading the same tokens one by one, on texts large enough to be cut into blocks.
#include "mesh/byte_reader.hpp"
#include "mesh/generators.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <optional>

namespace hexshape::testing {
namespace {

TEST(ByteReader, TokensLinesAndLineNumbers) {
  mesh::ByteReader in("f", "a  b\r\n\n\tc d \r\nlast");
  EXPECT_EQ(in.token(), "a");
  EXPECT_EQ(in.peek_token(), "b");
  EXPECT_EQ(in.line_number(), 1);
  EXPECT_EQ(in.token(), "b");
  EXPECT_EQ(in.line(), "");  // the rest of line 1, CR stripped
  EXPECT_EQ(in.line_number(), 2);
  EXPECT_EQ(in.token(), "c");
  EXPECT_EQ(in.line_number(), 3);
  EXPECT_EQ(in.line(), " d");
  EXPECT_EQ(in.line(), "last");
  EXPECT_TRUE(in.at_end());
  EXPECT_EQ(in.line_number(), 4);
  EXPECT_EQ(in.peek_token(), "");
  EXPECT_THROW(in.token(), InputError);
}

TEST(ByteReader, Numbers) {
  mesh::ByteReader in("f", "1.5 +2 -3e2 0x10 1e400 12abc 7 +-5 -9223372036854775808 9223372036854775808 5e-324");
  EXPECT_EQ(in.real(), 1.5);
  EXPECT_EQ(in.integer(), 2);
  EXPECT_EQ(in.real(), -300.0);
  EXPECT_THROW(in.real(), InputError);   // no hex floats
  EXPECT_THROW(in.real(), InputError);   // out of range
  EXPECT_THROW(in.integer(), InputError);
  EXPECT_EQ(in.integer(), 7);
  EXPECT_THROW(in.integer(), InputError);
  EXPECT_EQ(in.integer(), INT64_MIN);
  EXPECT_THROW(in.integer(), InputError);
  EXPECT_EQ(in.real(), 5e-324);
}

TEST(ByteReader, RoomChecksAtTheirBoundaries) {
  mesh::ByteReader in("f", "1 2 3");  // 5 bytes: 3 tokens fit, 4 do not
  EXPECT_TRUE(in.has_tokens(3));
  EXPECT_FALSE(in.has_tokens(4));
  EXPECT_NO_THROW(in.require_tokens(3, "x"));
  EXPECT_THROW(in.require_tokens(4, "x"), InputError);
  EXPECT_THROW(in.require_tokens(SIZE_MAX, "x"), InputError);
  EXPECT_TRUE(in.has_room(5, 1));
  EXPECT_FALSE(in.has_room(6, 1));
  EXPECT_FALSE(in.has_room(SIZE_MAX / 2 + 1, 2));
  EXPECT_TRUE(in.has_room(SIZE_MAX, 0));
  EXPECT_EQ(in.product(3, 4, "x"), 12u);
  EXPECT_THROW(in.product(SIZE_MAX / 2, 3, "x"), InputError);
  mesh::ByteReader empty("f", "");
  EXPECT_TRUE(empty.has_tokens(0));
  EXPECT_FALSE(empty.has_tokens(1));
}

TEST(ByteReader, ErrorPlaces) {
  mesh::ByteReader in("data.vtk", "line one\nline two\n\x01\x02\x03\x04rest");
  in.line();
  expect_input_error([&] { in.fail("x"); }, "data.vtk", Place::kLine);
  try {
    in.fail_at(12, "y");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "data.vtk:2: y");
  }
  in.line();
  EXPECT_EQ(in.big_endian<std::uint16_t>(), 0x0102);
  EXPECT_EQ(in.little_endian<std::uint16_t>(), 0x0403);
  try {
    in.fail("z");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "data.vtk: byte 22: z");
  }
  EXPECT_THROW(in.skip_bytes(5), InputError);
  EXPECT_THROW(in.big_endian<std::uint64_t>(), InputError);
  in.skip_bytes(4);
  EXPECT_EQ(in.remaining(), 0u);
  // A reader that starts at a later line of a file counts from there.
  mesh::ByteReader body("f", "a\nb\nc", 40);
  try {
    body.fail_at(4, "w");
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "f:42: w");
  }
  body.seek(4);
  EXPECT_EQ(body.line_number(), 42);
  body.seek(0);
  EXPECT_EQ(body.line_number(), 40);
}

TEST(ByteReader, Files) {
  ScratchDir dir;
  write_text(dir / "a.vtk", "abc");
  EXPECT_EQ(mesh::ByteReader::read_file(dir / "a.vtk"), "abc");
  EXPECT_EQ(mesh::ByteReader::from_file(dir / "a.vtk").label(), (dir / "a.vtk").string());
  write_text(dir / "empty.vtk", "");
  std::filesystem::create_directory(dir / "d.vtk");
  for (const auto& [path, what] : {std::pair{dir / "missing.vtk", "no such file"}, std::pair{dir / "empty.vtk", "empty file"},
                                   std::pair{dir / "d.vtk", "directory"},
                                   std::pair{std::filesystem::path("/dev/zero"), "not a regular file"}}) {
    const std::string m = expect_input_error([&] { mesh::ByteReader::read_file(path); }, path.string(), Place::kFile);
    EXPECT_NE(m.find(what), std::string::npos) << m;
  }
}

// Reading `count` tokens one by one from `start`, as the readers' slow paths do: the values, and
// where the cursor ends, or nothing when a token throws or fails `accept`.
template <class T>
struct OneByOne {
  std::vector<T> values;
  std::size_t position = 0;
  int line = 0;
};

template <class T, class Accept>
std::optional<OneByOne<T>> one_by_one(const std::string& text, std::size_t start, std::size_t count, const Accept& accept) {
  mesh::ByteReader in("f", text);
  in.seek(start);
  OneByOne<T> r;
  try {
    for (std::size_t i = 0; i < count; ++i) {
      T v;
      if constexpr (std::is_floating_point_v<T>) v = in.real();
      else v = static_cast<T>(in.integer());
      if (!accept(v)) return std::nullopt;
      r.values.push_back(v);
    }
  } catch (const InputError&) {
    return std::nullopt;
  }
  r.position = in.position();
  r.line = in.line_number();
  return r;
}

// parse_reals / parse_integers from `start` agree with one_by_one: the same values bit for bit and
// the same cursor, or false with the cursor left at `start`.
void expect_same_reals(const std::string& text, std::size_t start, std::size_t count, const std::string& what) {
  SCOPED_TRACE(what + ", " + std::to_string(count) + " reals from byte " + std::to_string(start));
  const auto slow = one_by_one<double>(text, start, count, [](double v) { return std::isfinite(v); });
  mesh::ByteReader in("f", text);
  in.seek(start);
  const int line = in.line_number();
  std::vector<double> fast(count, -7.0);
  const bool ok = in.parse_reals(count, fast.data());
  ASSERT_EQ(ok, slow.has_value());
  if (!ok) {
    EXPECT_EQ(in.position(), start);
    EXPECT_EQ(in.line_number(), line);
    return;
  }
  EXPECT_EQ(in.position(), slow->position);
  EXPECT_EQ(in.line_number(), slow->line);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < count; ++i) differing += !same_bits(fast[i], slow->values[i]);
  EXPECT_EQ(differing, 0u);
}

void expect_same_integers(const std::string& text, std::size_t start, std::size_t count, long long lo, long long hi,
                          const std::string& what) {
  SCOPED_TRACE(what + ", " + std::to_string(count) + " integers from byte " + std::to_string(start));
  const auto slow = one_by_one<long long>(text, start, count, [&](long long v) { return v >= lo && v <= hi; });
  mesh::ByteReader in("f", text);
  in.seek(start);
  std::vector<int> fast(count, -7);
  const bool ok = in.parse_integers(count, fast.data(), lo, hi);
  ASSERT_EQ(ok, slow.has_value());
  if (!ok) {
    EXPECT_EQ(in.position(), start);
    return;
  }
  EXPECT_EQ(in.position(), slow->position);
  EXPECT_EQ(in.line_number(), slow->line);
  EXPECT_TRUE(std::equal(fast.begin(), fast.end(), slow->values.begin()));
}

// Random numbers in the forms files hold (shortest round-trip text, 17 digits, exponents, a
// leading '+'), separated by random runs of blanks, newlines and CRLF; `n` of them (a few MB, so
// the runs are cut into several blocks), then a keyword.
std::string number_text(std::size_t n, bool integers, mesh::SplitMix64& rng) {
  static const char* kSeparators[] = {" ", "\n", "\r\n", "\t", "  ", " \n ", "\n\n"};
  std::string text;
  char buffer[64];
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t r = rng.next();
    if (integers) {
      const long long v = static_cast<long long>(rng.next() % 2000001) - 1000000;
      if (r % 17 == 0 && v >= 0) text += '+';
      text.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
    } else {
      const double v = (rng.uniform() - 0.3) * std::pow(10.0, static_cast<int>(r % 40) - 20);
      if (r % 17 == 0 && v >= 0) text += '+';
      if (r % 3 == 0) text.append(buffer, std::snprintf(buffer, sizeof buffer, "%.17g", v));
      else text.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
    }
    text += kSeparators[(r >> 8) % 7];
  }
  return text + "CELLS 1 2\n";
}

TEST(ByteReader, NumberRunsAgreeWithReadingOneByOne) {
  mesh::SplitMix64 rng(11);
  const std::size_t n = 500000;  // over 10 MB: more than one round of blocks with two threads
  const std::string reals = number_text(n, false, rng);
  ASSERT_GT(reals.size(), 10u << 20);
  for (std::size_t count : {std::size_t{0}, std::size_t{1}, std::size_t{1000}, n / 3, n, n + 1})
    expect_same_reals(reals, 0, count, "reals");
  std::vector<double> all(n);
  EXPECT_TRUE(mesh::ByteReader("f", reals).parse_reals(n, all.data()));  // every token is a number
  const std::size_t middle = reals.find('\n', reals.size() / 2);  // a start in the middle of a line
  expect_same_reals(reals, middle, n / 2 - 10, "reals from the middle");
  expect_same_reals(reals, 1, n - 1, "reals from inside the first token");

  const std::string integers = number_text(n, true, rng);
  ASSERT_GT(integers.size(), 1u << 20);
  for (std::size_t count : {std::size_t{1}, n / 2, n, n + 1})
    expect_same_integers(integers, 0, count, -1000000, 1000000, "integers");
  std::vector<int> all_ints(n);
  EXPECT_TRUE(mesh::ByteReader("f", integers).parse_integers(n, all_ints.data(), -1000000, 1000000));
  expect_same_integers(integers, 0, n, -999999, 1000000, "integers, a narrower range");
  expect_same_integers(integers, 0, n, INT32_MIN, INT32_MAX, "integers, int range");
}

// A bad token deep inside a run (in a late block) refuses the run if it is among the `count`
// tokens and does not matter if it comes after them.
TEST(ByteReader, NumberRunsRefuseABadTokenWhereverItIs) {
  mesh::SplitMix64 rng(12);
  const std::size_t n = 60000;  // over 1 MB: two blocks
  const std::string good = number_text(n, false, rng);
  for (const char* bad : {"nan", "inf", "1e999", "1.5x", "+-2", "+", "0x10", "1e-400"}) {
    for (double where : {0.0, 0.6, 0.999}) {
      const auto k = static_cast<std::size_t>(where * (n - 1));
      // Replace the k-th token.
      mesh::ByteReader in("f", good);
      in.skip_tokens(k);
      in.skip_whitespace();
      const std::size_t at = in.position();
      in.token();
      std::string text = good;
      text.replace(at, in.position() - at, bad);
      expect_same_reals(text, 0, n, std::string("bad token '") + bad + "'");
      expect_same_reals(text, 0, k, std::string("bad token '") + bad + "' just after the run");
      expect_same_reals(text, 0, k + 1, std::string("bad token '") + bad + "' last in the run");
    }
  }
  const std::string ints = number_text(n, true, rng);
  for (const char* bad : {"2147483648", "-2147483649", "99999999999999999999", "7.0", "1e3"}) {
    mesh::ByteReader in("f", ints);
    in.skip_tokens(n - 5);
    in.skip_whitespace();
    const std::size_t at = in.position();
    in.token();
    std::string text = ints;
    text.replace(at, in.position() - at, bad);
    expect_same_integers(text, 0, n, INT32_MIN, INT32_MAX, std::string("bad integer '") + bad + "'");
    expect_same_integers(text, 0, n - 5, INT32_MIN, INT32_MAX, std::string("bad integer '") + bad + "' after the run");
  }
}

// With an end, only tokens that begin before it count; `exact` also wants nothing but blanks
// between the last of them and the end.
TEST(ByteReader, NumberRunsWithAnEnd) {
  mesh::SplitMix64 rng(13);
  const std::size_t n = 100000;
  std::string text = number_text(n, false, rng);
  const std::size_t end = text.find("CELLS");
  std::vector<double> values(n + 1);
  {
    mesh::ByteReader in("f", text);
    EXPECT_TRUE(in.parse_reals(n, values.data(), false, end, true));
    EXPECT_EQ(in.position(), text.find_last_not_of(" \t\r\n", end - 1) + 1);
  }
  {
    mesh::ByteReader in("f", text);
    EXPECT_FALSE(in.parse_reals(n - 1, values.data(), false, end, true));  // one more before the end
    EXPECT_EQ(in.position(), 0u);
    EXPECT_TRUE(in.parse_reals(n - 1, values.data(), false, end, false));
  }
  {
    mesh::ByteReader in("f", text);
    EXPECT_FALSE(in.parse_reals(n + 1, values.data(), false, end, false));  // "CELLS" is past the end
  }
  // A number cut by the end: the part before the end is the token.
  mesh::ByteReader in("f", "1 2 345");
  std::vector<long long> ints(3);
  EXPECT_TRUE(in.parse_integers(3, ints.data(), 0, 1000, 6, true));
  EXPECT_EQ(ints[2], 34);
  // Whole numbers only.
  mesh::ByteReader w("f", "1 2.0 -3e2 4.5");
  EXPECT_TRUE(w.parse_reals(3, values.data(), true));
  EXPECT_FALSE(w.parse_reals(1, values.data(), true));
  mesh::ByteReader big("f", "9223372036854775808 -9223372036854775808");
  EXPECT_FALSE(big.parse_reals(1, values.data(), true));  // 2^63 is not a long long
  big.token();
  EXPECT_TRUE(big.parse_reals(1, values.data(), true));
}

TEST(ByteReader, TokenPositionsAndSkipping) {
  const std::string text = "  a bb\n\n ccc  d\n";
  mesh::ByteReader in("f", text);
  EXPECT_EQ(in.token_position(0, 0), 2u);
  EXPECT_EQ(in.token_position(0, 1), 4u);
  EXPECT_EQ(in.token_position(0, 2), 9u);
  EXPECT_EQ(in.token_position(5, 1), 9u);  // from inside "bb": the next token
  EXPECT_EQ(in.token_position(0, 4), text.size());
  in.skip_tokens(3);
  EXPECT_EQ(in.position(), 12u);
  EXPECT_EQ(in.line_number(), 3);
  in.skip_tokens(1);
  const std::string m = expect_input_error([&] { in.skip_tokens(1); }, "f", Place::kLine);
  EXPECT_NE(m.find("unexpected end of file"), std::string::npos) << m;
}

TEST(ByteReader, CaseInsensitiveEquality) {
  EXPECT_TRUE(mesh::iequals("POINTS", "points"));
  EXPECT_FALSE(mesh::iequals("POINTS", "POINT"));
  EXPECT_FALSE(mesh::iequals("a", "b"));
}

}  // namespace
}  // namespace hexshape::testing
