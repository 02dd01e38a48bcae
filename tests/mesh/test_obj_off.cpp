// OBJ and OFF: exact round trips, the statement forms real files use, and one-line errors
// naming the line for bad input.
#include "mesh/generators.hpp"
#include "mesh/obj_off.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace hexshape::testing {
namespace {

mesh::MeshFile obj(const std::string& text) { return mesh::parse_obj("t.obj", text); }
mesh::MeshFile off(const std::string& text) { return mesh::parse_off("t.off", text); }

void expect_obj_error(const std::string& text, int line, const std::string& what) {
  const std::string m = expect_input_error([&] { obj(text); }, "t.obj", Place::kLine);
  EXPECT_EQ(m.rfind("t.obj:" + std::to_string(line) + ": ", 0), 0u) << m;
  EXPECT_NE(m.find(what), std::string::npos) << m;
}

void expect_off_error(const std::string& text, int line, const std::string& what) {
  const std::string m = expect_input_error([&] { off(text); }, "t.off", Place::kLine);
  EXPECT_EQ(m.rfind("t.off:" + std::to_string(line) + ": ", 0), 0u) << m;
  EXPECT_NE(m.find(what), std::string::npos) << m;
}

const std::string kSquareObj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
const std::string kSquareOff = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

TEST(ObjOff, RoundTripIsExact) {
  mesh::QuadMesh m = mesh::structured_rectangle(6, 5, Eigen::Vector2d(0.1, -0.3), Eigen::Vector2d(0.7, 1e-9));
  mesh::PerturbOptions o;
  o.amplitude = 0.45;
  mesh::perturb_free_nodes(m, o);
  m.points(2, 3) = 0.1 + 0.2;
  m.points(2, 4) = -0.0;
  m.points(2, 5) = 5e-324;
  m.points(2, 6) = 1.7976931348623157e308;
  ScratchDir dir;
  mesh::write_obj(dir / "m.obj", m);
  mesh::write_off(dir / "m.off", m);
  expect_same_mesh(m, mesh::read_obj(dir / "m.obj"), false, "obj");
  expect_same_mesh(m, mesh::read_off(dir / "m.off"), false, "off");
  EXPECT_TRUE(mesh::read_obj(dir / "m.obj").fixed.empty());
}

TEST(ObjOff, ObjStatementForms) {
  const std::string text =
      "# comment\r\nmtllib m.mtl\r\no thing\r\nv 0 0 0 1\r\nv 1 0 0\r\nv 1 1 0 0.5 0.5 0.5\r\nv 0 1 0\r\nvt 0 0\r\nvn 0 0 1\r\n"
      "g group\r\nusemtl red\r\ns off\r\nf 1/1/1 2/1/1 3/1/1 4/1/1\r\nf -4//1 -3//1 -2//1 -1//1 # same quad\r\nf 1/1 2/1 3/1\r\n"
      "f 1 2 3 4 1\r\nl 1 2\r\np 3\r\n\r\n";
  const mesh::MeshFile f = obj(text);
  ASSERT_EQ(f.points.cols(), 4);
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 2, 3}, {0, 1, 2, 3}}));
  EXPECT_EQ(f.other_cells, 4u);  // triangle, pentagon, line, point
  EXPECT_EQ(f.points(0, 2), 1.0);
}

TEST(ObjOff, OffForms) {
  const mesh::MeshFile f = off("# header comment\nOFF 5 2 0\n0 0 0\n1 0 0\n# inside\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3 255 0 0\n3 1 4 2\n");
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 2, 3}}));
  EXPECT_EQ(f.other_cells, 1u);
  EXPECT_EQ(off(kSquareOff).quads.size(), 1u);
  EXPECT_EQ(off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3").quads.size(), 1u);  // no final newline
}

TEST(ObjOff, ObjErrors) {
  expect_obj_error(kSquareObj + "f 1 2 3 5\n", 6, "out of range");
  expect_obj_error(kSquareObj + "f 1 2 3 0\n", 6, "bad vertex reference");
  expect_obj_error(kSquareObj + "f 1 2 3 -5\n", 6, "out of range");
  expect_obj_error(kSquareObj + "f 1 2 3 -9223372036854775808\n", 6, "out of range");
  expect_obj_error(kSquareObj + "f 1 2 3 99999999999999999999\n", 6, "bad vertex reference");
  expect_obj_error(kSquareObj + "f 1 2 3 x\n", 6, "bad vertex reference");
  expect_obj_error(kSquareObj + "f 1 2\n", 6, "at least three");
  expect_obj_error(kSquareObj + "f 1 2 3 1\n", 6, "twice");
  expect_obj_error("v 0 0\n", 1, "three coordinates");
  expect_obj_error("v 0 nan 0\n", 1, "not a finite number");
  expect_obj_error("v 0 1e999 0\n", 1, "");
  expect_obj_error("v 0 0 zero\n", 1, "expected a number");
  expect_obj_error(kSquareObj + "curv 0 1 2\n", 6, "unknown OBJ statement 'curv'");
  expect_obj_error("f 1 2 3 4\nv 0 0 0\n", 1, "out of range");
}

TEST(ObjOff, OffErrors) {
  expect_off_error("OFFX\n", 1, "not an OFF file");
  expect_off_error("COFF\n4 1 0\n", 1, "only plain OFF");
  expect_off_error("OFF BINARY\n", 1, "binary OFF");
  expect_off_error("OFF\n-4 1 0\n", 2, "negative");
  expect_off_error(replaced(kSquareOff, "4 1 0", "5 1 0"), 2, "too short");
  expect_off_error(replaced(kSquareOff, "4 1 0", "3 1 0"), 6, "face 0 has 0 vertices");
  expect_off_error(replaced(kSquareOff, "4 0 1 2 3", "4 0 1 2 4"), 7, "out of range");
  expect_off_error(replaced(kSquareOff, "4 0 1 2 3", "4 0 1 2 0"), 7, "twice");
  expect_off_error(replaced(kSquareOff, "4 0 1 2 3", "2 0 1"), 7, "has 2 vertices");
  expect_off_error(replaced(kSquareOff, "1 1 0\n", "1 inf 0\n"), 5, "not a finite number");
  expect_off_error(kSquareOff + "4 0 1 2 3\n", 8, "more data");
  expect_off_error(replaced(kSquareOff, "4 1 0", "4 2 0"), 2, "too short");
  expect_off_error("OFF\n# counts next\n\n4 1 0\n0 0 0\n", 4, "too short");
}

TEST(ObjOff, HugeCountsFailFast) {
  const auto start = std::chrono::steady_clock::now();
  expect_off_error("OFF\n1000000000000 1 0\n0 0 0\n", 2, "too many vertices");
  expect_off_error("OFF\n1000000000 1 0\n0 0 0\n", 2, "too short");
  expect_off_error("OFF\n0 9223372036854775807 0\n", 2, "too large");
  expect_off_error("OFF\n0 1000000000000 0\n", 2, "too short");
  expect_off_error(replaced(kSquareOff, "4 0 1 2 3", "4000000000000 0 1 2 3"), 7, "too short");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(ObjOff, EveryPrefix) {
  for (const auto& [text, parse] : {std::pair{kSquareObj, &obj}, std::pair{kSquareOff, &off}}) {
    for (std::size_t n = 0; n < text.size(); ++n) {
      try {
        parse(text.substr(0, n));
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      }
    }
  }
}

}  // namespace
}  // namespace hexshape::testing
