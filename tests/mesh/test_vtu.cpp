// VTU: exact round trips of every shared mesh (ASCII and base64), hand-written files in the
// forms VTK writes (UInt32 headers, Float32 points, self-closing sections), and one-line errors
// naming the line for bad input, including sizes announced in attributes and base64 headers.
#include "mesh/base64.hpp"
#include "mesh/generators.hpp"
#include "mesh/vtu.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <chrono>

namespace hexshape::testing {
namespace {

const std::string kLabel = "test.vtu";

mesh::MeshFile parse(const std::string& text) { return mesh::parse_vtu(kLabel, text); }

std::string reject(const std::string& text, const std::string& what = "") {
  const std::string message = expect_input_error([&] { parse(text); }, kLabel, Place::kLine);
  EXPECT_NE(message.find(what), std::string::npos) << message;
  return message;
}

void expect_error_at(const std::string& text, int line, const std::string& what) {
  expect_line_error([&] { parse(text); }, kLabel, line, what);
}

mesh::HexMesh two_hexes() {
  mesh::HexMesh m = mesh::structured_box(2, 1, 1, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 1, 1));
  m.fixed = {1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0};
  return m;
}

// Line 6: the fixed array; 10: the points; 13-15: connectivity, offsets, types.
const std::string kTwoHexes =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    "  <UnstructuredGrid>\n"
    "    <Piece NumberOfPoints=\"12\" NumberOfCells=\"2\">\n"
    "      <PointData Scalars=\"fixed\">\n"
    "        <DataArray type=\"Int32\" Name=\"fixed\" format=\"ascii\">1 0 0 1 0 0 1 0 0 1 0 0</DataArray>\n"
    "      </PointData>\n"
    "      <CellData/>\n"
    "      <Points>\n"
    "        <DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0 "
    "0 0 1 1 0 1 2 0 1 0 1 1 1 1 1 2 1 1</DataArray>\n"
    "      </Points>\n"
    "      <Cells>\n"
    "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10</DataArray>\n"
    "        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">8 16</DataArray>\n"
    "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">12 12</DataArray>\n"
    "      </Cells>\n"
    "    </Piece>\n"
    "  </UnstructuredGrid>\n"
    "</VTKFile>\n";

template <class T>
std::string raw_bytes(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

// A base64 DataArray body: the byte count (UInt32 or UInt64) then the data, each encoded on
// its own as VTK does.
template <class Header = std::uint32_t>
std::string base64_block(const std::string& bytes, std::uint64_t announced) {
  std::string text;
  const Header h = static_cast<Header>(announced);
  mesh::base64_encode(std::string_view(reinterpret_cast<const char*>(&h), sizeof h), text);
  mesh::base64_encode(bytes, text);
  return text;
}
template <class Header = std::uint32_t>
std::string base64_block(const std::string& bytes) {
  return base64_block<Header>(bytes, bytes.size());
}

std::string binary_two_hexes(const std::string& connectivity_body) {
  std::string text = kTwoHexes;
  text = replaced(text, "format=\"ascii\">0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10<", "format=\"binary\">" + connectivity_body + "<");
  return text;
}

std::string binary_connectivity(std::vector<std::int32_t> ids) { return binary_two_hexes(base64_block(raw_bytes(ids))); }

const std::vector<std::int32_t> kConnectivity{0, 1, 4, 3, 6, 7, 10, 9, 1, 2, 5, 4, 7, 8, 11, 10};

TEST(Vtu, ReadsAHandWrittenFile) {
  expect_same_mesh(two_hexes(), parse(kTwoHexes), true, "ascii");
  expect_same_mesh(two_hexes(), parse(binary_connectivity(kConnectivity)), true, "base64, UInt32 header");
  // Everything in base64 with a UInt64 header, Float64 points, Int64 cells.
  std::vector<double> points;
  for (Eigen::Index i = 0; i < 12; ++i)
    for (int d = 0; d < 3; ++d) points.push_back(two_hexes().points(d, i));
  std::string text = replaced(kTwoHexes, "byte_order=", "header_type=\"UInt64\" byte_order=");
  text = replaced(text, "type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0 0 0 1 1 0 1 2 0 1 0 1 1 1 1 1 2 1 1",
                  "type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">\n          " +
                      base64_block<std::uint64_t>(raw_bytes(points)) + "\n        ");
  std::vector<std::int64_t> conn(kConnectivity.begin(), kConnectivity.end());
  text = replaced(text, "type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10",
                  "type=\"Int64\" Name=\"connectivity\" format=\"binary\">" + base64_block<std::uint64_t>(raw_bytes(conn)));
  text = replaced(text, "type=\"UInt8\" Name=\"types\" format=\"ascii\">12 12",
                  "type=\"UInt8\" Name=\"types\" format=\"binary\">" + base64_block<std::uint64_t>(std::string("\x0c\x0c")));
  expect_same_mesh(two_hexes(), parse(text), true, "base64, UInt64 header");
}

TEST(Vtu, SharedMeshesRoundTrip) {
  ScratchDir dir;
  for (const auto& path : shared_meshes()) {
    const SomeMesh m = some_mesh(mesh::read_mesh_file(path));
    for (const bool binary : {false, true}) {
      const auto out = dir / (path.stem().string() + (binary ? ".bin.vtu" : ".txt.vtu"));
      mesh::WriteOptions options;
      options.binary = binary;
      const int cells = m.hex ? m.hexes.num_cells() : m.quads.num_cells();
      options.cell_fields.push_back({"fixed", std::vector<double>(cells, 1.0), 1});  // a cell array, not the flag
      options.cell_fields.push_back({"quality", std::vector<double>(cells, 0.5), 1});
      if (m.hex) mesh::write_vtu(out, m.hexes, options);
      else mesh::write_vtu(out, m.quads, options);
      const mesh::MeshFile back = mesh::read_vtu(out);
      if (m.hex) expect_same_mesh(m.hexes, back, true, out.string());
      else expect_same_mesh(m.quads, back, true, out.string());
    }
  }
}

TEST(Vtu, SectionsAndArraysAreFoundByNameAndPlace) {
  // No point flags; a cell array named fixed; a self-closing PointData; a FieldData block and
  // a comment-like attribute order.
  std::string text = replaced(kTwoHexes,
                              "      <PointData Scalars=\"fixed\">\n        <DataArray type=\"Int32\" Name=\"fixed\" "
                              "format=\"ascii\">1 0 0 1 0 0 1 0 0 1 0 0</DataArray>\n      </PointData>\n      <CellData/>\n",
                              "      <PointData/>\n      <CellData>\n        <DataArray format=\"ascii\" Name=\"fixed\" "
                              "type=\"Int8\">1 1</DataArray>\n      </CellData>\n");
  text = replaced(text, "  <UnstructuredGrid>\n", "  <UnstructuredGrid>\n    <FieldData>\n      <DataArray type=\"Float64\" "
                                                  "Name=\"TIME\" NumberOfTuples=\"1\" format=\"ascii\">0.5</DataArray>\n    </FieldData>\n");
  const mesh::MeshFile f = parse(text);
  mesh::HexMesh expected = two_hexes();
  expected.fixed.clear();
  expect_same_mesh(expected, f, true, "no point flags");
  // Cells listed in another order inside <Cells>.
  const std::string reordered = replaced(
      kTwoHexes, "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10</DataArray>\n",
      "");
  expect_same_mesh(two_hexes(),
                   parse(replaced(reordered, "      </Cells>",
                                  "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 4 3 6 7 10 9 1 "
                                  "2 5 4 7 8 11 10</DataArray>\n      </Cells>")),
                   true, "reordered");
}

TEST(Vtu, MixedAndOtherCells) {
  std::string text = replaced(kTwoHexes, "NumberOfCells=\"2\"", "NumberOfCells=\"4\"");
  text = replaced(text, ">0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10<", ">0 1 4 3 0 1 3 6 0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10<");
  text = replaced(text, ">8 16<", ">4 8 16 24<");
  text = replaced(text, ">12 12<", ">9 10 12 12<");
  const mesh::MeshFile f = parse(text);
  EXPECT_EQ(f.hexes, two_hexes().cells);
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 4, 3}}));
  EXPECT_EQ(f.other_cells, 1u);
  const std::string tets_only = replaced(replaced(replaced(kTwoHexes, ">0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10<", ">0 1 3 6 1 2 4 7<"),
                                                  ">8 16<", ">4 8<"),
                                         ">12 12<", ">10 10<");
  mesh::MeshFile t = parse(tets_only);
  EXPECT_EQ(t.other_cells, 2u);
  expect_input_error([&] { mesh::take_hex_mesh(std::move(t)); }, kLabel, Place::kFile);
}

TEST(Vtu, MissingDirectoryAndEmptyFiles) {
  ScratchDir dir;
  write_text(dir / "empty.vtu", "");
  std::filesystem::create_directory(dir / "folder.vtu");
  for (const char* name : {"missing.vtu", "folder.vtu", "empty.vtu"}) {
    const std::string path = (dir / name).string();
    expect_input_error([&] { mesh::read_vtu(path); }, path, Place::kFile);
  }
}

TEST(Vtu, NotASupportedVtu) {
  reject("garbage\n", "not a VTK XML file");
  reject(std::string("\x89PNG\r\n\x1a\n\0\0\0", 11), "not a VTK XML file");
  expect_error_at(replaced(kTwoHexes, "UnstructuredGrid\" version", "PolyData\" version"), 2, "not UnstructuredGrid");
  expect_error_at(replaced(kTwoHexes, "byte_order=", "compressor=\"vtkZLibDataCompressor\" byte_order="), 2, "compressed");
  expect_error_at(replaced(kTwoHexes, "LittleEndian", "BigEndian"), 2, "big-endian");
  expect_error_at(replaced(kTwoHexes, "byte_order=", "header_type=\"UInt16\" byte_order="), 2, "header_type");
  reject(replaced(kTwoHexes, "</VTKFile>", "<AppendedData encoding=\"raw\">_abc</AppendedData></VTKFile>"), "appended");
  reject(replaced(kTwoHexes, "  </UnstructuredGrid>", "    <Piece NumberOfPoints=\"0\" NumberOfCells=\"0\"/>\n  </UnstructuredGrid>"),
         "more than one Piece");
  expect_error_at(replaced(kTwoHexes, "format=\"ascii\">8 16", "format=\"raw\">8 16"), 14, "not supported");
  expect_error_at(replaced(kTwoHexes, "type=\"Int32\" Name=\"offsets\"", "type=\"Int128\" Name=\"offsets\""), 14, "unknown DataArray type");
  reject(replaced(kTwoHexes, "0 1 1 1 1 1 2 1 1</DataArray>", "0 1 1 1 1 1 2 1 1</Array>"), "");
  reject(replaced(kTwoHexes, "<DataArray type=\"Float32\"", "<Array type=\"Float32\""), "no DataArray in <Points>");
  reject(replaced(kTwoHexes, "<Points>", "<Pts>"), "no <Points>");
  reject(replaced(kTwoHexes, "Name=\"types\"", "Name=\"kinds\""), "no DataArray 'types'");
  reject(replaced(kTwoHexes, "</Cells>", ""), "not closed");
  reject(kTwoHexes.substr(0, kTwoHexes.find("12 12</DataArray>") + 5), "");
}

TEST(Vtu, CountsAndIndices) {
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\"", "NumberOfPoints=\"13\""), 10, "too short");
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\"", "NumberOfPoints=\"11\""), 10, "more values than expected");
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\"", "NumberOfPoints=\"-12\""), 4, "NumberOfPoints");
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\"", "NumberOfPoints=\"twelve\""), 4, "NumberOfPoints");
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\" ", ""), 4, "NumberOfPoints is missing");
  expect_error_at(replaced(kTwoHexes, "NumberOfCells=\"2\"", "NumberOfCells=\"3\""), 14, "too short");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 17<"), 13, "holds 16 values, expected 17");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 15<"), 13, "more values");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">9 16<"), 14, "has 9 nodes");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">16 8<"), 13, "more values");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 7 16<"), 14, "more values");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 1e300<"), 14, "");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 nan<"), 14, "integer");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 -16<"), 14, "negative cell offset");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">-8 16<"), 14, "out of order");
  expect_error_at(replaced(kTwoHexes, ">12 12<", ">12 1.5<"), 15, "integer");
  expect_error_at(replaced(kTwoHexes, "1 2 5 4 7 8 11 10<", "1 2 5 4 7 8 11 12<"), 13, "out of range");
  expect_error_at(replaced(kTwoHexes, "1 2 5 4 7 8 11 10<", "1 2 5 4 7 8 11 -1<"), 13, "out of range");
  expect_error_at(replaced(kTwoHexes, "1 2 5 4 7 8 11 10<", "1 2 5 4 7 8 11 1<"), 13, "uses node 1 twice");
  EXPECT_NO_THROW(parse(replaced(kTwoHexes, "Int32\" Name=\"connectivity\"", "Float64\" Name=\"connectivity\"")));
  expect_error_at(replaced(replaced(kTwoHexes, "Int32\" Name=\"connectivity\"", "Float64\" Name=\"connectivity\""), " 11 10<", " 11 9.5<"),
                  13, "integer");
  expect_error_at(replaced(kTwoHexes, "NumberOfComponents=\"3\"", "NumberOfComponents=\"2\""), 10, "expected 3 components");
  expect_error_at(replaced(kTwoHexes, "NumberOfComponents=\"3\"", "NumberOfComponents=\"4294967299\""), 10, "");
  expect_error_at(replaced(kTwoHexes, ">1 0 0 1 0 0 1 0 0 1 0 0<", ">1 0 0 1 0 0 1 0 0 1 0<"), 6, "too short");
}

TEST(Vtu, NonFiniteCoordinates) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999"})
    expect_error_at(replaced(kTwoHexes, ">0 0 0 1 0 0 2", std::string(">0 0 0 1 ") + bad + " 0 2"), 10, "");
  const std::string multiline = replaced(kTwoHexes, " 0 0 1 1 0 1 2 0 1 ", "\n0 0 1 1 0 1 2 0 1\n0 1 1 1 nan 1 ");
  expect_error_at(multiline, 12, "not a finite number");
  std::vector<float> points(36, 0.0f);
  points[7] = std::numeric_limits<float>::quiet_NaN();
  const std::string binary =
      replaced(kTwoHexes, "format=\"ascii\">0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0 0 0 1 1 0 1 2 0 1 0 1 1 1 1 1 2 1 1",
               "format=\"binary\">" + base64_block(raw_bytes(points)));
  expect_error_at(binary, 10, "not a finite number");
}

TEST(Vtu, Base64Bodies) {
  std::vector<std::int32_t> ids = kConnectivity;
  expect_error_at(binary_two_hexes("!!!!"), 13, "invalid base64");
  expect_error_at(binary_two_hexes("AAA"), 13, "too short");
  expect_error_at(binary_two_hexes(base64_block(raw_bytes(ids), 60)), 13, "header says 60");
  expect_error_at(binary_two_hexes(base64_block(raw_bytes(ids), 0xFFFFFFFFu)), 13, "");
  ids.pop_back();
  expect_error_at(binary_connectivity(ids), 13, "expected 16 values");
  ids.push_back(10);
  ids.push_back(3);
  expect_error_at(binary_connectivity(ids), 13, "expected 16 values");
  ids = kConnectivity;
  ids[15] = 1 << 30;
  expect_error_at(binary_connectivity(ids), 13, "out of range");
  ids[15] = -5;
  expect_error_at(binary_connectivity(ids), 13, "out of range");
  // UInt64 values that do not fit a signed 64-bit integer.
  std::vector<std::uint64_t> huge(2, ~std::uint64_t(0));
  expect_error_at(replaced(kTwoHexes, "type=\"Int32\" Name=\"offsets\" format=\"ascii\">8 16",
                           "type=\"UInt64\" Name=\"offsets\" format=\"binary\">" + base64_block(raw_bytes(huge))),
                  14, "out of range");
}

// Sizes announced in attributes or base64 headers are checked against the data before
// anything is allocated.
TEST(Vtu, HugeCountsFailFast) {
  const auto start = std::chrono::steady_clock::now();
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\"", "NumberOfPoints=\"1000000000000\""), 4, "too large");
  expect_error_at(replaced(kTwoHexes, "NumberOfPoints=\"12\"", "NumberOfPoints=\"2000000000\""), 10, "too short");
  expect_error_at(replaced(kTwoHexes, "NumberOfCells=\"2\"", "NumberOfCells=\"2147483647\""), 14, "too short");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 4000000000000000000<"), 13, "too short");
  expect_error_at(replaced(kTwoHexes, ">8 16<", ">8 9223372036854775807<"), 14, "integer");
  expect_error_at(binary_two_hexes(base64_block(raw_bytes(kConnectivity), 0xFFFFFFF0u)), 13, "");
  // A count whose byte size wraps around 2^64 to exactly what the body holds.
  const std::string wrap = replaced(
      binary_two_hexes(base64_block<std::uint64_t>(raw_bytes(kConnectivity))), "byte_order=", "header_type=\"UInt64\" byte_order=");
  expect_error_at(replaced(wrap, ">8 16<", ">8 4611686018427387920<"), 13, "");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(Vtu, TruncatedFilesAreRejected) {
  ScratchDir dir;
  for (const auto& path : shared_meshes()) {
    SCOPED_TRACE(path.string());
    const SomeMesh m = some_mesh(mesh::read_mesh_file(path));
    for (const bool binary : {false, true}) {
      const auto out = dir / "out.vtu";
      mesh::WriteOptions options;
      options.binary = binary;
      if (m.hex) mesh::write_vtu(out, m.hexes, options);
      else mesh::write_vtu(out, m.quads, options);
      const std::string text = read_text(out);
      const std::size_t end = text.rfind("</Cells>");
      for (double f : {0.0, 0.01, 0.2, 0.4, 0.6, 0.8, 0.95, 0.999})
        expect_input_error([&] { parse(text.substr(0, static_cast<std::size_t>(f * static_cast<double>(end)))); }, kLabel,
                           Place::kLine);
    }
  }
}

TEST(Vtu, EveryPrefixOfASmallFile) {
  for (const std::string& text : {kTwoHexes, binary_connectivity(kConnectivity)}) {
    int accepted = 0;
    for (std::size_t n = 0; n < text.size(); ++n) {
      try {
        parse(text.substr(0, n));
        ++accepted;
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
      }
    }
    EXPECT_LE(accepted, 1) << "only the final newline may be cut";
  }
}

// Many broken tags: each is rejected where it is, not by searching the rest of the file for
// its end (which made a hostile file quadratic).
TEST(Vtu, ManyBrokenTagsAreFast) {
  std::string many;
  for (int i = 0; i < 20000; ++i) many += "<DataArray type=\"Int32\" ";
  const auto start = std::chrono::steady_clock::now();
  reject(replaced(kTwoHexes, "      <Points>\n", "      <Points>\n" + many + ">\n"), "unterminated tag");
  reject(replaced(kTwoHexes, "<Piece NumberOfPoints", "<Piece <Piece NumberOfPoints"), "unterminated tag");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

// 28^3 perturbed hexes (every array cut into several blocks), every fifth node fixed, a cell field.
mesh::HexMesh large_mesh() {
  mesh::HexMesh m = mesh::structured_box(28, 28, 28);
  mesh::PerturbOptions perturb;
  perturb.amplitude = 0.35;
  mesh::perturb_free_nodes(m, perturb);
  m.fixed.resize(static_cast<std::size_t>(m.num_points()));
  for (std::size_t i = 0; i < m.fixed.size(); ++i) m.fixed[i] = i % 5 == 0;
  return m;
}

// One DataArray as the writer has always formatted it, value by value: base64 of the byte count
// and then of all the bytes, or text six reals (twelve integers) to a line.
template <class T, class Value>
std::string reference_array(const char* type, const std::string& name, int components, std::size_t n, bool binary,
                            const Value& value) {
  std::string s = std::string("        <DataArray type=\"") + type + "\" Name=\"" + name + "\" NumberOfComponents=\"" +
                  std::to_string(components) + "\" format=\"" + (binary ? "binary" : "ascii") + "\">\n";
  if (binary) {
    std::vector<T> values(n);
    for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<T>(value(i));
    s += base64_block<std::uint64_t>(raw_bytes(values));
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      char buffer[32];
      char* end = std::is_floating_point_v<T> ? std::to_chars(buffer, buffer + 31, static_cast<double>(value(i))).ptr
                                              : std::to_chars(buffer, buffer + 31, static_cast<long long>(value(i))).ptr;
      *end++ = (i + 1) % (std::is_floating_point_v<T> ? 6 : 12) == 0 ? '\n' : ' ';
      s.append(buffer, end);
    }
  }
  return s + "\n        </DataArray>\n";
}

std::string reference_vtu(const mesh::HexMesh& m, const std::vector<double>& quality, bool binary) {
  const std::size_t n = static_cast<std::size_t>(m.num_points()), c = static_cast<std::size_t>(m.num_cells());
  return "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(n) +
         "\" NumberOfCells=\"" + std::to_string(c) + "\">\n      <PointData Scalars=\"fixed\">\n" +
         reference_array<std::int32_t>("Int32", "fixed", 1, n, binary, [&](std::size_t i) { return m.fixed[i]; }) +
         "      </PointData>\n      <CellData Scalars=\"quality\">\n" +
         reference_array<double>("Float64", "quality", 1, c, binary, [&](std::size_t i) { return quality[i]; }) +
         "      </CellData>\n      <Points>\n" +
         reference_array<double>("Float64", "Points", 3, 3 * n, binary, [&](std::size_t i) { return m.points.data()[i]; }) +
         "      </Points>\n      <Cells>\n" +
         reference_array<std::int64_t>("Int64", "connectivity", 1, 8 * c, binary, [&](std::size_t i) { return m.cells[i / 8][i % 8]; }) +
         reference_array<std::int64_t>("Int64", "offsets", 1, c, binary, [&](std::size_t i) { return 8 * (i + 1); }) +
         reference_array<std::uint8_t>("UInt8", "types", 1, c, binary, [&](std::size_t) { return 12; }) +
         "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
}

TEST(Vtu, LargeFilesAreWrittenAsAlwaysAndReadBackExactly) {
  ScratchDir dir;
  const mesh::HexMesh m = large_mesh();
  std::vector<double> quality(static_cast<std::size_t>(m.num_cells()));
  for (std::size_t i = 0; i < quality.size(); ++i) quality[i] = 1.0 / (3.0 + static_cast<double>(i));
  for (const bool binary : {false, true}) {
    mesh::WriteOptions options;
    options.binary = binary;
    options.cell_fields.push_back({"quality", quality, 1});
    const auto out = dir / (binary ? "large.bin.vtu" : "large.txt.vtu");
    mesh::write_vtu(out, m, options);
    EXPECT_TRUE(read_text(out) == reference_vtu(m, quality, binary)) << out;
    expect_same_mesh(m, mesh::read_vtu(out), true, out.string());
  }
}

// Where byte `at` of `text` is: its line (1-based).
int line_of(const std::string& text, std::size_t at) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Errors deep inside a large file's arrays (past the first blocks) name the line the
// value-by-value reader always named.
TEST(Vtu, ErrorsDeepInALargeFileNameTheirLine) {
  ScratchDir dir;
  const mesh::HexMesh m = large_mesh();
  mesh::WriteOptions options;
  options.binary = false;
  mesh::write_vtu(dir / "large.vtu", m, options);
  const std::string text = read_text(dir / "large.vtu");
  const std::size_t points_at = text.find("Name=\"Points\"");
  // A coordinate late in the points: the line it is on.
  const std::size_t late = text.rfind('\n', text.find("</DataArray>", points_at) - 200) + 1;
  std::string bad = text;
  bad.replace(late, 1, "nan ");
  expect_error_at(bad, line_of(text, late), "not a finite number");
  bad = text;
  bad.replace(late, 1, "1..");
  expect_error_at(bad, line_of(text, late), "expected a number");
  // A node index out of range late in the connectivity: the line of its <DataArray>.
  const std::size_t conn_at = text.find("Name=\"connectivity\"");
  const std::size_t conn_late = text.rfind('\n', text.find("</DataArray>", conn_at) - 100) + 1;
  bad = text;
  bad.replace(conn_late, 0, std::to_string(m.num_points()) + " ");
  std::string moved = text;  // the same count, one index changed
  const std::size_t token_end = moved.find_first_of(" \n", conn_late);
  moved.replace(conn_late, token_end - conn_late, std::to_string(m.num_points()));
  expect_error_at(moved, line_of(text, text.rfind('<', conn_at)), "out of range");
  // One value too many: the line where the values left over are (the array's last line).
  const std::size_t bad_end = bad.find("</DataArray>", bad.find("Name=\"connectivity\""));
  expect_error_at(bad, line_of(bad, bad.find_last_not_of(" \n", bad_end - 1)), "more values than expected");
  // Binary: a NaN in the points names the line of their <DataArray> (where the base64 begins).
  options.binary = true;
  mesh::write_vtu(dir / "large.bin.vtu", m, options);
  std::string binary = read_text(dir / "large.bin.vtu");
  const std::size_t body = binary.find('\n', binary.find("Name=\"Points\"")) + 1;
  std::vector<double> coordinates(m.points.data(), m.points.data() + m.points.size());
  coordinates[coordinates.size() - 7] = std::numeric_limits<double>::quiet_NaN();
  binary.replace(body, binary.find('\n', body) - body, base64_block<std::uint64_t>(raw_bytes(coordinates)));
  expect_error_at(binary, line_of(binary, binary.rfind('<', body)), "not a finite number");
}

// Inputs found by fuzz/fuzz_vtu (see fuzz/README.md), reduced by hand.
TEST(Vtu, FuzzFindings) {
  // An attribute value running over several lines was quoted whole in the message, which then
  // spanned several lines.
  const std::string m = reject(replaced(kTwoHexes, "<DataArray type=\"Float32\" NumberOfComponents=\"3\"",
                                        "<DataArray type=\"Float32\" Name=\"multi\nline\r\n" + std::string(200, 'x') +
                                            "\" NumberOfComponents=\"2\""),
                               "DataArray multi?line??xxx");
  EXPECT_LT(m.size(), 200u) << m;
}

}  // namespace
}  // namespace hexshape::testing
