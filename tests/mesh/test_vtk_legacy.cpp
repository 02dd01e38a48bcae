// Legacy VTK: exact round trips of every shared mesh (ASCII and binary), the variants real files
// use (5.1 OFFSETS/CONNECTIVITY, CRLF, bit and float flags, FIELD data, mixed cells, other
// attributes), and one-line errors naming the line (or byte) for every kind of bad input.
#include "mesh/generators.hpp"
#include "mesh/vtk_legacy.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/mesh/vtk_test_text.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <chrono>

namespace hexshape::testing {
namespace {

const std::string kLabel = "test.vtk";

mesh::MeshFile parse(const std::string& text) { return mesh::parse_vtk_legacy(kLabel, text); }

std::string reject(const std::string& text, Place place = Place::kLineOrByte) {
  return expect_input_error([&] { parse(text); }, kLabel, place);
}

// The error names line `line` and says `what`.
void expect_error_at(const std::string& text, int line, const std::string& what) {
  expect_line_error([&] { parse(text); }, kLabel, line, what);
}

void expect_byte_error(const std::string& data, const std::string& what) {
  const std::string message = reject(data, Place::kByte);
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

mesh::HexMesh two_hexes() { return mesh::structured_box(2, 1, 1, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 1)); }

std::string fixed_values(int n, const std::string& one = "1", const std::string& zero = "0") {
  std::string s;
  for (int i = 0; i < n; ++i) s += (i % 3 == 0 ? one : zero) + "\n";
  return s;
}

std::vector<std::uint8_t> expected_fixed(int n) {
  std::vector<std::uint8_t> f(n);
  for (int i = 0; i < n; ++i) f[i] = i % 3 == 0;
  return f;
}

TEST(VtkLegacy, ReadsAHandWrittenFile) {
  const mesh::MeshFile f = parse(kTwoHexes);
  expect_same_mesh(two_hexes(), f, true, "two hexes");
  EXPECT_EQ(f.source, kLabel);
  EXPECT_TRUE(f.fixed.empty());
}

TEST(VtkLegacy, ReadsBinary) {
  expect_same_mesh(two_hexes(), parse(BinaryTwoHexes().str()), true, "binary");
}

// Every shared mesh through the ASCII and binary writers and back: connectivity and fixed flags
// exactly, coordinates bit for bit; extra point and cell arrays are skipped on the way back.
TEST(VtkLegacy, SharedMeshesRoundTrip) {
  ScratchDir dir;
  for (const auto& path : shared_meshes()) {
    const SomeMesh m = some_mesh(mesh::read_mesh_file(path));
    for (const bool binary : {false, true}) {
      const auto out = dir / (path.stem().string() + (binary ? ".bin.vtk" : ".txt.vtk"));
      mesh::WriteOptions options;
      options.binary = binary;
      const int cells = m.hex ? m.hexes.num_cells() : m.quads.num_cells();
      const int points = m.hex ? m.hexes.num_points() : m.quads.num_points();
      options.cell_fields.push_back({"quality", std::vector<double>(cells, 0.25), 1});
      options.point_fields.push_back({"velocity", std::vector<double>(3 * points, -1.5), 3});
      if (m.hex) mesh::write_vtk_legacy(out, m.hexes, options);
      else mesh::write_vtk_legacy(out, m.quads, options);
      const mesh::MeshFile back = mesh::read_vtk_legacy(out);
      if (m.hex) expect_same_mesh(m.hexes, back, true, out.string());
      else expect_same_mesh(m.quads, back, true, out.string());
      EXPECT_EQ(back.source, out.string());
    }
  }
}

TEST(VtkLegacy, Version51OffsetsAndConnectivity) {
  const std::string text =
      "# vtk DataFile Version 5.1\n"
      "vtk output\n"
      "ASCII\n"
      "DATASET UNSTRUCTURED_GRID\n"
      "POINTS 12 float\n"
      "0 0 0 1 0 0 2 0 0\n0 1 0 1 1 0 2 1 0\n0 0 1 1 0 1 2 0 1\n0 1 1 1 1 1 2 1 1\n"
      "METADATA\nINFORMATION 0\n\n"
      "CELLS 5 24\n"
      "OFFSETS vtktypeint64\n"
      "0 8 16 20 24\n"
      "CONNECTIVITY vtktypeint64\n"
      "0 1 4 3 6 7 10 9\n1 2 5 4 7 8 11 10\n0 1 4 3\n0 1 3 6\n"
      "CELL_TYPES 4\n12\n12\n9\n10\n";
  const mesh::MeshFile f = parse(text);
  ASSERT_EQ(f.hexes.size(), 2u);
  EXPECT_EQ(f.hexes, two_hexes().cells);
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 4, 3}}));
  EXPECT_EQ(f.other_cells, 1u);
  EXPECT_TRUE((f.points.array() == two_hexes().points.array()).all());

  BigEndian b;
  b.text("# vtk DataFile Version 5.1\nvtk output\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 12 double\n");
  for (Eigen::Index i = 0; i < 12; ++i)
    for (int d = 0; d < 3; ++d) b.put(two_hexes().points(d, i));
  b.text("\nCELLS 3 16\nOFFSETS vtktypeint64\n");
  for (std::int64_t o : {0, 8, 16}) b.put(o);
  b.text("\nCONNECTIVITY vtktypeint64\n");
  for (const auto& cell : two_hexes().cells)
    for (int v : cell) b.put(std::int64_t{v});
  b.text("\nCELL_TYPES 2\n");
  b.put(std::int32_t{12}).put(std::int32_t{12});
  b.text("\n");
  expect_same_mesh(two_hexes(), parse(b.str()), true, "binary 5.1");
}

TEST(VtkLegacy, CrlfLineEndings) {
  std::string crlf;
  for (char c : kTwoHexes + "POINT_DATA 12\nSCALARS fixed int 1\nLOOKUP_TABLE default\n" + fixed_values(12)) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  mesh::HexMesh expected = two_hexes();
  expected.fixed = expected_fixed(12);
  expect_same_mesh(expected, parse(crlf), true, "CRLF");
}

TEST(VtkLegacy, FixedFlagVariants) {
  mesh::HexMesh expected = two_hexes();
  expected.fixed = expected_fixed(12);
  const std::string point_data = "POINT_DATA 12\n";
  expect_same_mesh(expected, parse(kTwoHexes + point_data + "SCALARS fixed bit\nLOOKUP_TABLE default\n" + fixed_values(12)),
                   true, "bit");
  expect_same_mesh(expected, parse(kTwoHexes + point_data + "SCALARS fixed float\nLOOKUP_TABLE default\n" +
                                   fixed_values(12, "1.0", "0.0")),
                   true, "float without component count");
  expect_same_mesh(expected, parse(kTwoHexes + point_data + "SCALARS fixed double 1\n" + fixed_values(12)), true,
                   "no LOOKUP_TABLE line");
  // Binary: an int array, and a bit array packed eight flags to a byte, most significant first.
  BinaryTwoHexes b;
  BigEndian ints;
  for (int i = 0; i < 12; ++i) ints.put(std::int32_t{i % 3 == 0});
  b.extra = point_data + "SCALARS fixed int 1\nLOOKUP_TABLE default\n" + ints.str() + "\n";
  expect_same_mesh(expected, parse(b.str()), true, "binary int");
  b.extra = point_data + "SCALARS fixed bit\nLOOKUP_TABLE default\n" + std::string("\x92\x40", 2) + "\n";
  expect_same_mesh(expected, parse(b.str()), true, "binary bit");
  // A cell array called fixed is not the point flag.
  const mesh::MeshFile cell_flag = parse(kTwoHexes + "CELL_DATA 2\nSCALARS fixed int 1\nLOOKUP_TABLE default\n1\n1\n");
  EXPECT_TRUE(cell_flag.fixed.empty());
}

TEST(VtkLegacy, FieldData) {
  const std::string text = replaced(kTwoHexes, "POINTS", "FIELD FieldData 2\nTIME 1 1 double\n1.5\nCYCLE 1 1 int\n7\nPOINTS") +
                           "POINT_DATA 12\nFIELD attributes 2\nvelocity 3 12 double\n" + std::string(36 * 2, ' ') +
                           [] {
                             std::string s;
                             for (int i = 0; i < 36; ++i) s += "0.5 ";
                             return s;
                           }() +
                           "\nfixed 1 12 int\n" + fixed_values(12) + "CELL_DATA 2\nFIELD cell_stuff 1\nid 1 2 int\n4 5\n";
  mesh::HexMesh expected = two_hexes();
  expected.fixed = expected_fixed(12);
  expect_same_mesh(expected, parse(text), true, "FIELD");
}

TEST(VtkLegacy, OtherAttributesAreSkipped) {
  std::string vectors, tensors;
  for (int i = 0; i < 12; ++i) vectors += "1 0 0\n";
  for (int i = 0; i < 12; ++i) tensors += "1 0 0 0 1 0 0 0 1\n";
  const std::string text = kTwoHexes + "POINT_DATA 12\nVECTORS v float\n" + vectors + "NORMALS n double\n" + vectors +
                           "TENSORS t float\n" + tensors + "TEXTURE_COORDINATES tc 2 float\n" + vectors.substr(0, 12 * 4) +
                           "COLOR_SCALARS c 3\n" + vectors + "SCALARS fixed int 1\nLOOKUP_TABLE mine\n" + fixed_values(12) +
                           "LOOKUP_TABLE mine 2\n0 0 0 1\n1 1 1 1\nGLOBAL_IDS ids int\n" + fixed_values(12) +
                           "CELL_DATA 2\nSCALARS q double 3\nLOOKUP_TABLE default\n1 2 3\n4 5 6\n";
  mesh::HexMesh expected = two_hexes();
  expected.fixed = expected_fixed(12);
  expect_same_mesh(expected, parse(text), true, "attributes");
}

TEST(VtkLegacy, MixedCellsKeepHexesAndQuadsAndCountTheRest) {
  // A vertex (type 1), a pyramid (14) and a quad (9) before the two hexes.
  const std::string mixed = replaced(replaced(kTwoHexes, "CELLS 2 18\n", "CELLS 5 31\n1 5\n5 0 1 4 3 6\n4 0 1 4 3\n"),
                                     "CELL_TYPES 2\n", "CELL_TYPES 5\n1\n14\n9\n");
  mesh::MeshFile f = parse(mixed);
  EXPECT_EQ(f.hexes, two_hexes().cells);
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 4, 3}}));
  EXPECT_EQ(f.other_cells, 2u);
  const mesh::HexMesh hexes = mesh::take_hex_mesh(std::move(f));
  EXPECT_EQ(hexes.num_cells(), 2);
  EXPECT_EQ(hexes.num_points(), 12);
}

TEST(VtkLegacy, OnlyOtherCellTypes) {
  const std::string tets =
      replaced(replaced(kTwoHexes, "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\n", "CELLS 2 10\n4 0 1 3 6\n4 1 2 4 7\n"),
               "CELL_TYPES 2\n12\n12\n", "CELL_TYPES 2\n10\n10\n");
  mesh::MeshFile f = parse(tets);
  EXPECT_TRUE(f.hexes.empty());
  EXPECT_TRUE(f.quads.empty());
  EXPECT_EQ(f.other_cells, 2u);
  expect_input_error([&] { mesh::take_hex_mesh(mesh::MeshFile(f)); }, kLabel, Place::kFile);
  expect_input_error([&] { mesh::take_quad_mesh(mesh::MeshFile(f)); }, kLabel, Place::kFile);
}

TEST(VtkLegacy, MissingDirectoryAndEmptyFiles) {
  ScratchDir dir;
  write_text(dir / "empty.vtk", "");
  std::filesystem::create_directory(dir / "folder.vtk");
  struct Case {
    std::string name, what;
  };
  for (const Case& c : {Case{"missing.vtk", "no such file"}, Case{"folder.vtk", "directory"}, Case{"empty.vtk", "empty"}}) {
    const std::string path = (dir / c.name).string();
    const std::string message = expect_input_error([&] { mesh::read_vtk_legacy(path); }, path, Place::kFile);
    EXPECT_NE(message.find(c.what), std::string::npos) << message;
    expect_input_error([&] { mesh::read_mesh_file(path); }, path, Place::kFile);
  }
}

TEST(VtkLegacy, Garbage) {
  mesh::SplitMix64 rng(5);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng.next() & 0xFF);
  reject(noise, Place::kLine);
  reject("hello, world\n", Place::kLine);
  reject("# vtk DataFile Version 3.0\n", Place::kLine);
  reject("# vtk DataFile Version 3.0\ntitle\nUTF8\nDATASET UNSTRUCTURED_GRID\n", Place::kLine);
  expect_error_at(replaced(kTwoHexes, "UNSTRUCTURED_GRID", "STRUCTURED_POINTS"), 4, "not supported");
  expect_error_at(replaced(kTwoHexes, "POINTS 12 double", "POINTS 12 quaternion"), 5, "unknown data type");
  reject("# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET UNSTRUCTURED_GRID\n", Place::kLine);  // no sections
  reject(kTwoHexes.substr(0, kTwoHexes.find("CELL_TYPES")), Place::kLine);
  reject(noise.substr(0, 100) + kTwoHexes);
  reject(kTwoHexes + noise);
}

// Cutting a file anywhere inside its data must fail with an InputError (never crash or hang);
// cutting it between two sections may leave a shorter valid file, so the cuts that must fail
// are chosen inside the POINTS, CELLS and CELL_TYPES data.
TEST(VtkLegacy, TruncatedFilesAreRejected) {
  ScratchDir dir;
  for (const auto& path : shared_meshes()) {
    SCOPED_TRACE(path.string());
    const std::string text = read_text(path);
    const std::size_t points = text.find("POINTS"), types_end = text.find('\n', text.rfind("CELL_TYPES")) + 20;
    ASSERT_NE(points, std::string::npos);
    for (double f : {0.0, 0.001, 0.1, 0.3, 0.5, 0.7, 0.9, 0.999}) {
      const std::size_t cut = points + static_cast<std::size_t>(f * static_cast<double>(types_end - points));
      reject(text.substr(0, cut));
    }
    const std::string tail_cut = text.substr(0, text.size() - 8);
    // Inside the trailing attribute data: too few values.
    if (text.find("POINT_DATA") != std::string::npos || text.find("CELL_DATA") != std::string::npos) reject(tail_cut);
    reject(text.substr(0, 1));
    reject(text.substr(0, text.find('\n') + 1));

    // The binary form: every cut inside the binary data fails.
    const SomeMesh m = some_mesh(mesh::read_mesh_file(path));
    const auto out = dir / "binary.vtk";
    mesh::WriteOptions options;
    if (m.hex) mesh::write_vtk_legacy(out, m.hexes, options);
    else mesh::write_vtk_legacy(out, m.quads, options);
    const std::string binary = read_text(out);
    const std::size_t data = binary.find("double\n") + 7;
    for (double f : {0.0, 0.01, 0.2, 0.4, 0.6, 0.8, 0.95, 0.999})
      reject(binary.substr(0, data + static_cast<std::size_t>(f * static_cast<double>(binary.size() - 2 - data))));
  }
}

// Every prefix of a small file, ASCII and binary: an InputError or a valid mesh, nothing else.
TEST(VtkLegacy, EveryPrefixOfASmallFile) {
  BinaryTwoHexes b;
  BigEndian flags;
  for (int i = 0; i < 12; ++i) flags.put(std::int32_t{i % 3 == 0});
  b.extra = "POINT_DATA 12\nSCALARS fixed int 1\nLOOKUP_TABLE default\n" + flags.str() + "\n";
  for (const std::string& text :
       {kTwoHexes + "POINT_DATA 12\nSCALARS fixed int 1\nLOOKUP_TABLE default\n" + fixed_values(12), b.str()}) {
    int accepted = 0;
    for (std::size_t n = 0; n < text.size(); ++n) {
      try {
        parse(text.substr(0, n));  // a cut inside the last number may still leave a valid file
        ++accepted;
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      }
    }
    EXPECT_LT(accepted, 12) << "only cuts at the very end may still parse";
  }
}

TEST(VtkLegacy, IndicesOutOfRange) {
  expect_error_at(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 12"), 20, "out of range");
  expect_error_at(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "8 1 2 5 -1 7 8 11 10"), 20, "out of range");
  expect_error_at(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 99999999999999999999"), 20, "out of range");
  BinaryTwoHexes b;
  b.cells[17] = 12;
  expect_byte_error(b.str(), "out of range");
  b.cells[17] = -7;
  expect_byte_error(b.str(), "out of range");
}

TEST(VtkLegacy, NonFiniteCoordinates) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999", "NaN", "infinity"})
    expect_error_at(replaced(kTwoHexes, "1 0 0\n", std::string("1 ") + bad + " 0\n"), 7, "");
  BinaryTwoHexes b;
  b.points[4] = std::numeric_limits<double>::quiet_NaN();
  expect_byte_error(b.str(), "not a finite number");
  b.points[4] = -std::numeric_limits<double>::infinity();
  expect_byte_error(b.str(), "not a finite number");
}

TEST(VtkLegacy, CellUsingANodeTwice) {
  expect_error_at(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 1"), 20, "cell 1 uses node 1 twice");
  const std::string v5 =
      "# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0 1 1 0 0 1 0\n"
      "CELLS 3 8\nOFFSETS vtktypeint64\n0 4 8\nCONNECTIVITY vtktypeint64\n0 1 2 3\n0 1 1 3\nCELL_TYPES 2\n9\n9\n";
  expect_error_at(v5, 12, "cell 1 uses node 1 twice");
  BinaryTwoHexes b;
  b.cells[3] = 0;
  expect_byte_error(b.str(), "cell 0 uses node 0 twice");
  // A repeated node in a cell kind that is skipped anyway is no error.
  const mesh::MeshFile f = parse(replaced(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "8 1 2 5 4 7 8 11 1"), "12\n12\n", "12\n11\n"));
  EXPECT_EQ(f.other_cells, 1u);
}

TEST(VtkLegacy, CountsThatDoNotMatch) {
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 2 17"), 20, "longer than the CELLS size");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 2 19"), 18, "does not match");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 3 27"), 21, "expected an integer");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 3 18"), 20, "");
  expect_error_at(replaced(kTwoHexes, "CELL_TYPES 2", "CELL_TYPES 3"), 21, "does not match CELLS 2");
  expect_error_at(replaced(kTwoHexes, "POINTS 12", "POINTS 13"), 18, "expected a number");
  expect_error_at(replaced(kTwoHexes, "POINTS 12", "POINTS 11"), 17, "unknown section");
  expect_error_at(replaced(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "7 1 2 5 4 7 8 11"), "CELLS 2 18", "CELLS 2 17"), 23,
                  "cell 1 of type 12 has 7 nodes");
  expect_error_at(replaced(kTwoHexes, "8 1 2 5 4 7 8 11 10", "4 1 2 5 4 7 8 11 10"), 18, "does not match");
  expect_error_at(kTwoHexes + "POINT_DATA 11\n", 24, "does not match POINTS 12");
  expect_error_at(kTwoHexes + "CELL_DATA 3\n", 24, "does not match CELLS 2");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nSCALARS fixed int 1\n" + fixed_values(11), 25, "too short");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nSCALARS fixed int 7\n" + fixed_values(12), 25, "components");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nSCALARS fixed int 1\n" + fixed_values(13), 38, "unknown section");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nSCALARS fixed float\n" + fixed_values(11) + "nan\n", 37,
                  "fixed: value 11 is not a finite number");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nFIELD f 1\nfixed 1 11 int\n" + fixed_values(11), 26, "11 tuples");
  expect_error_at(replaced(kTwoHexes, "POINTS 12 double", "POINT_DATA 11\nSCALARS fixed int\n" + fixed_values(11) + "POINTS 12 double"),
                  6, "one value per point");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS -2 18"), 18, "negative");
  BinaryTwoHexes b;
  b.types = {12, 12, 12};
  reject(b.str());
  b = BinaryTwoHexes();
  b.cells[9] = 9;  // the second cell claims nine nodes
  expect_byte_error(b.str(), "");
}

// Announced sizes are checked against the bytes left before anything is allocated, so these
// fail at once with an InputError (not std::bad_alloc, not after filling memory).
TEST(VtkLegacy, HugeCountsFailFast) {
  const auto start = std::chrono::steady_clock::now();
  const std::string header = "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  expect_error_at(header + "POINTS 1000000000000 double\n0 0 0\n", 5, "too many points");
  expect_error_at(header + "POINTS 1000000000 double\n0 0 0\n", 5, "too short");
  expect_error_at(header + "POINTS 9223372036854775807 float\n0 0 0\n", 5, "too many points");
  expect_error_at(header + "POINTS 99999999999999999999 float\n0 0 0\n", 5, "out of range");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 2 1000000000000"), 18, "too short");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 1000000000000 1000000000000"), 18, "too short");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 1000000000000 18"), 18, "smaller than the number of cells");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18", "CELLS 1000000000000 1000000000000\nOFFSETS int\n"), 19, "too short");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nLOOKUP_TABLE t 4611686018427387904\n0 0 0 0\n", 25, "");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nLOOKUP_TABLE t 1000000000000\n0 0 0 0\n", 25, "too short");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nTEXTURE_COORDINATES t 4611686018427387904 float\n0\n", 25, "");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nFIELD f 1\nbig 1000000 1000000000000 double\n0\n", 26, "");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nFIELD f 1\nbig 4294967296 4294967296 double\n0\n", 26, "");
  expect_error_at(kTwoHexes + "POINT_DATA 12\nFIELD f 1\nfixed 1 12 double\n0\n", 26, "too short");
  reject(kTwoHexes + "POINT_DATA 12\nFIELD f 9223372036854775807\n", Place::kLine);
  BinaryTwoHexes b;
  const std::string binary = b.str();
  reject(replaced(binary, "POINTS 12 double", "POINTS 2000000000 double"));
  reject(replaced(binary, "CELLS 2 18", "CELLS 2 1000000000000"));
  reject(replaced(binary, "CELL_TYPES 2", "CELL_TYPES 1000000000000"));
  b.extra = "POINT_DATA 12\nSCALARS fixed bit\nLOOKUP_TABLE default\n\xff\xff\n";
  reject(replaced(b.str(), "POINT_DATA 12", "POINT_DATA 1000000000000"));
  reject(b.str() + "LOOKUP_TABLE t 1000000000000\n");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

// A mesh large enough that every array is cut into several blocks (points over 1 MB of text):
// 28^3 perturbed hexes, every fifth node fixed, a cell field and a 3-component point field.
struct LargeCase {
  mesh::HexMesh mesh;
  mesh::WriteOptions options;
};

LargeCase large_case() {
  LargeCase c;
  c.mesh = mesh::structured_box(28, 28, 28);
  mesh::PerturbOptions perturb;
  perturb.amplitude = 0.35;
  mesh::perturb_free_nodes(c.mesh, perturb);
  c.mesh.fixed.resize(static_cast<std::size_t>(c.mesh.num_points()));
  for (std::size_t i = 0; i < c.mesh.fixed.size(); ++i) c.mesh.fixed[i] = i % 5 == 0;
  std::vector<double> quality(static_cast<std::size_t>(c.mesh.num_cells()));
  for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = 1.0 / (1.0 + static_cast<double>(i));
  c.options.cell_fields.push_back({"quality", quality, 1});
  c.options.point_fields.push_back({"velocity", std::vector<double>(c.mesh.points.data(), c.mesh.points.data() + c.mesh.points.size()), 3});
  return c;
}

// The legacy file as the writer has always formatted it, one value at a time: shortest
// round-trip text (or big-endian bytes), one point, cell or value per line.
std::string reference_vtk(const mesh::HexMesh& m, const mesh::WriteOptions& o) {
  const bool bin = o.binary;
  BigEndian b;
  auto real = [&](double v, char separator) {
    char buffer[32];
    if (bin) return void(b.put(v));
    char* end = std::to_chars(buffer, buffer + 31, v).ptr;
    *end++ = separator;
    b.text(std::string(buffer, end));
  };
  auto integer = [&](int v, const char* separator) {
    if (bin) return void(b.put(std::int32_t{v}));
    b.text(std::to_string(v) + separator);
  };
  const std::string n = std::to_string(m.num_points()), cells = std::to_string(m.num_cells());
  b.text(std::string("# vtk DataFile Version 3.0\nhexshape\n") + (bin ? "BINARY" : "ASCII") +
         "\nDATASET UNSTRUCTURED_GRID\nPOINTS " + n + " double\n");
  for (int i = 0; i < m.num_points(); ++i)
    for (int d = 0; d < 3; ++d) real(m.points(d, i), d == 2 ? '\n' : ' ');
  b.text(std::string(bin ? "\n" : "") + "CELLS " + cells + " " + std::to_string(9 * m.num_cells()) + "\n");
  for (const auto& cell : m.cells) {
    integer(8, " ");
    for (int k = 0; k < 8; ++k) integer(cell[k], k == 7 ? "\n" : " ");
  }
  b.text(std::string(bin ? "\n" : "") + "CELL_TYPES " + cells + "\n");
  for (int c = 0; c < m.num_cells(); ++c) integer(12, "\n");
  if (bin) b.text("\n");
  auto fields = [&](const std::vector<mesh::Field>& fs) {
    for (const auto& f : fs) {
      b.text("SCALARS " + f.name + " double " + std::to_string(f.components) + "\nLOOKUP_TABLE default\n");
      for (double v : f.values) real(v, '\n');
      if (bin) b.text("\n");
    }
  };
  b.text("POINT_DATA " + n + "\nSCALARS fixed int 1\nLOOKUP_TABLE default\n");
  for (auto f : m.fixed) integer(f, "\n");
  if (bin) b.text("\n");
  fields(o.point_fields);
  b.text("CELL_DATA " + cells + "\n");
  fields(o.cell_fields);
  return b.str();
}

TEST(VtkLegacy, LargeFilesAreWrittenAsAlwaysAndReadBackExactly) {
  ScratchDir dir;
  LargeCase c = large_case();
  for (const bool binary : {false, true}) {
    c.options.binary = binary;
    const auto out = dir / (binary ? "large.bin.vtk" : "large.txt.vtk");
    mesh::write_vtk_legacy(out, c.mesh, c.options);
    const std::string written = read_text(out);
    if (!binary) {
      ASSERT_GT(written.find("CELLS"), 1u << 20);
    }
    EXPECT_TRUE(written == reference_vtk(c.mesh, c.options)) << out;
    expect_same_mesh(c.mesh, mesh::read_vtk_legacy(out), true, out.string());
  }
}

// Where line `line` (1-based) of `text` begins.
std::size_t line_start(const std::string& text, int line) {
  std::size_t at = 0;
  for (int l = 1; l < line; ++l) at = text.find('\n', at) + 1;
  return at;
}

// Errors deep inside a large file (past the first blocks of a run) name the same line, or byte,
// as the value-by-value reader always did.
TEST(VtkLegacy, ErrorsDeepInALargeFileNameTheirPlace) {
  LargeCase c = large_case();
  c.options.binary = false;
  ScratchDir dir;
  mesh::write_vtk_legacy(dir / "large.vtk", c.mesh, c.options);
  const std::string text = read_text(dir / "large.vtk");
  const int points = c.mesh.num_points(), cells = c.mesh.num_cells();
  const int point_line = 6 + points - 40, cells_line = 6 + points, types_line = cells_line + cells + 1;
  auto with_line = [&](int line, const std::string& replacement) {
    const std::size_t at = line_start(text, line);
    return std::string(text).replace(at, text.find('\n', at) - at, replacement);
  };
  expect_error_at(with_line(point_line, "0.5 nan 0.5"), point_line, "coordinate is not a finite number");
  expect_error_at(with_line(point_line, "0.5 0.5x 0.5"), point_line, "expected a number, found '0.5x'");
  const int cell = cells - 300;
  const auto& ids = c.mesh.cells[cell];
  auto cell_text = [&](int last) {
    std::string t = "8";
    for (int k = 0; k < 7; ++k) (t += ' ') += std::to_string(ids[k]);
    return (t += ' ') += std::to_string(last);
  };
  expect_error_at(with_line(cells_line + 1 + cell, cell_text(points)), cells_line + 1 + cell, "out of range");
  expect_error_at(with_line(cells_line + 1 + cell, cell_text(ids[2])), cells_line + 1 + cell,
                  "cell " + std::to_string(cell) + " uses node " + std::to_string(ids[2]) + " twice");
  expect_error_at(with_line(types_line + 1 + cell, "9"), types_line + 1 + cell,
                  "cell " + std::to_string(cell) + " of type 9 has 8 nodes");
  expect_error_at(with_line(types_line + 1 + cell, "12x"), types_line + 1 + cell, "expected an integer");

  // Binary: the byte offset, exactly.
  c.options.binary = true;
  mesh::write_vtk_legacy(dir / "large.bin.vtk", c.mesh, c.options);
  const std::string binary = read_text(dir / "large.bin.vtk");
  const std::size_t points_at = binary.find(" double\n") + 8;
  const std::size_t cells_at = binary.find('\n', binary.find("\nCELLS ") + 1) + 1;
  auto expect_byte = [&](std::string data, std::size_t at, const std::string& bytes, std::size_t byte, const std::string& what) {
    data.replace(at, bytes.size(), bytes);
    const std::string m = expect_input_error([&] { parse(data); }, kLabel, Place::kByte);
    EXPECT_EQ(m, kLabel + ": byte " + std::to_string(byte) + ": " + what);
  };
  const std::size_t coordinate = 3 * static_cast<std::size_t>(points - 40) + 1;
  expect_byte(binary, points_at + 8 * coordinate, BigEndian().put(std::numeric_limits<double>::infinity()).str(),
              points_at + 8 * (coordinate + 1), "coordinate is not a finite number");
  const std::size_t entry = cells_at + 4 * (9 * static_cast<std::size_t>(cell));
  expect_byte(binary, entry + 4 * 8, BigEndian().put(std::int32_t{ids[2]}).str(), entry,
              "cell " + std::to_string(cell) + " uses node " + std::to_string(ids[2]) + " twice");
  expect_byte(binary, entry + 4 * 8, BigEndian().put(std::int32_t{points}).str(), entry + 4 * 9,
              "node index " + std::to_string(points) + " out of range [0, " + std::to_string(points) + ")");
}

TEST(VtkLegacy, UnknownAndRepeatedSections) {
  expect_error_at(kTwoHexes + "FOO 12\n", 24, "unknown section 'FOO'");
  expect_error_at(kTwoHexes + "DATASET UNSTRUCTURED_GRID\n", 24, "unknown section");
  expect_error_at(kTwoHexes + "POINTS 1 double\n0 0 0\n", 24, "a second POINTS");
  expect_error_at(kTwoHexes + "CELLS 1 9\n8 0 1 2 3 4 5 6 7\n", 24, "a second CELLS");
  expect_error_at(kTwoHexes + "CELL_TYPES 2\n12\n12\n", 24, "a second CELL_TYPES");
  expect_error_at(replaced(kTwoHexes, "CELLS 2 18\n8 0 1 4 3 6 7 10 9\n8 1 2 5 4 7 8 11 10\n", ""), 18, "before CELLS");
  expect_error_at(replaced(kTwoHexes, "POINTS 12 double", "VERTICES 12 double"), 5, "unknown section 'VERTICES'");
}

}  // namespace
}  // namespace hexshape::testing
