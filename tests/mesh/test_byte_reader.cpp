// ByteReader: tokens, lines and line counts, number parsing, room checks at their exact
// boundaries, and error places (line, or byte once binary data was read).
#include "mesh/byte_reader.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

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

TEST(ByteReader, CaseInsensitiveEquality) {
  EXPECT_TRUE(mesh::iequals("POINTS", "points"));
  EXPECT_FALSE(mesh::iequals("POINTS", "POINT"));
  EXPECT_FALSE(mesh::iequals("a", "b"));
}

}  // namespace
}  // namespace hexshape::testing
