// MEDIT .mesh: exact round trips of every shared mesh (fixed flags as RequiredVertices), the
// sections real files carry, and one-line errors naming the line for bad input.
#include "mesh/generators.hpp"
#include "mesh/medit.hpp"
#include "mesh/mesh_groups.hpp"
#include "mesh/topology.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/mesh/python_tool.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>

namespace hexshape::testing {
namespace {

const std::string kLabel = "test.mesh";

mesh::MeshFile parse(const std::string& text) { return mesh::parse_medit(kLabel, text); }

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
  m.fixed = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1};
  return m;
}

// Vertices on lines 6-17 (1-based ids 1..12), hexahedra on 20-21, RequiredVertices on 23-25.
const std::string kTwoHexes =
    "MeshVersionFormatted 2\n"
    "# two unit hexes\n"
    "Dimension 3\n"
    "Vertices\n"
    "12\n"
    "0 0 0 0\n"
    "1 0 0 0\n"
    "2 0 0 0\n"
    "0 1 0 0\n"
    "1 1 0 0\n"
    "2 1 0 0\n"
    "0 0 1 0\n"
    "1 0 1 0\n"
    "2 0 1 0\n"
    "0 1 1 0\n"
    "1 1 1 0\n"
    "2 1 1 0\n"
    "Hexahedra\n"
    "2\n"
    "1 2 5 4 7 8 11 10 1\n"
    "2 3 6 5 8 9 12 11 1\n"
    "RequiredVertices\n"
    "2\n"
    "1\n"
    "12\n"
    "End\n";

TEST(Medit, ReadsAHandWrittenFile) {
  expect_same_mesh(two_hexes(), parse(kTwoHexes), true, "two hexes");
  // Without RequiredVertices there are no flags; with an empty one every node is free.
  const std::string no_required = replaced(kTwoHexes, "RequiredVertices\n2\n1\n12\n", "");
  EXPECT_TRUE(parse(no_required).fixed.empty());
  EXPECT_EQ(parse(replaced(kTwoHexes, "RequiredVertices\n2\n1\n12\n", "RequiredVertices\n0\n")).fixed,
            std::vector<std::uint8_t>(12, 0));
}

TEST(Medit, SharedMeshesRoundTrip) {
  ScratchDir dir;
  for (const auto& path : shared_meshes()) {
    const SomeMesh m = some_mesh(mesh::read_mesh_file(path));
    const auto out = dir / (path.stem().string() + ".mesh");
    if (m.hex) mesh::write_medit(out, m.hexes);
    else mesh::write_medit(out, m.quads);
    const mesh::MeshFile back = mesh::read_medit(out);
    if (m.hex) expect_same_mesh(m.hexes, back, true, out.string());
    else expect_same_mesh(m.quads, back, true, out.string());
  }
}

TEST(Medit, SkippedSectionsCommentsAndLayout) {
  const std::string text =
      "# written by hand\nMeshVersionFormatted\n1\n\nDimension\n2\n# 2D: z is zero\nVertices\n4\n"
      "0 0 1\n1 0 1\n1 1 1\n# a comment between entries\n0 1 1\n"
      "Edges\n2\n1 2 0\n2 3 0\nCorners\n1\n1\nRidges\n1\n1\nTriangles\n1\n1 2 3 7\n"
      "Quadrilaterals\n1\n1 2 3 4 5\nTetrahedra\n0\nNormals\n1\n0 0 1\nNormalAtVertices\n1\n1 1\nIdentifier\nEnd\n";
  const mesh::MeshFile f = parse(text);
  ASSERT_EQ(f.points.cols(), 4);
  EXPECT_EQ(f.points(0, 2), 1.0);
  EXPECT_EQ(f.points(2, 2), 0.0);
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 2, 3}}));
  EXPECT_TRUE(f.hexes.empty());
  EXPECT_EQ(f.other_cells, 3u);  // two edges and a triangle
  // Anything after End is ignored; a missing End is fine.
  EXPECT_EQ(parse(kTwoHexes + "garbage after the end\n").hexes.size(), 2u);
  EXPECT_EQ(parse(replaced(kTwoHexes, "End\n", "")).hexes.size(), 2u);
  // No final newline.
  EXPECT_EQ(parse(replaced(kTwoHexes, "12\nEnd\n", "12")).fixed, two_hexes().fixed);
}

TEST(Medit, MixedCells) {
  const std::string text = replaced(kTwoHexes, "RequiredVertices",
                                    "Quadrilaterals\n1\n1 2 5 4 0\nTetrahedra\n2\n1 2 4 7 0\n2 3 5 8 0\nRequiredVertices");
  mesh::MeshFile f = parse(text);
  EXPECT_EQ(f.hexes, two_hexes().cells);
  EXPECT_EQ(f.quads, (std::vector<std::array<int, 4>>{{0, 1, 4, 3}}));
  EXPECT_EQ(f.other_cells, 2u);
  const std::string tets = replaced(kTwoHexes, "Hexahedra\n2\n1 2 5 4 7 8 11 10 1\n2 3 6 5 8 9 12 11 1\n", "Tetrahedra\n1\n1 2 4 7 0\n");
  mesh::MeshFile t = parse(tets);
  EXPECT_EQ(t.other_cells, 1u);
  expect_input_error([&] { mesh::take_hex_mesh(std::move(t)); }, kLabel, Place::kFile);
}

TEST(Medit, MissingDirectoryAndEmptyFiles) {
  ScratchDir dir;
  write_text(dir / "empty.mesh", "");
  std::filesystem::create_directory(dir / "folder.mesh");
  for (const char* name : {"missing.mesh", "folder.mesh", "empty.mesh"}) {
    const std::string path = (dir / name).string();
    expect_input_error([&] { mesh::read_medit(path); }, path, Place::kFile);
  }
  write_text(dir / "binary.meshb", std::string("\x01\0\0\0\x02\0\0\0", 8));
  expect_input_error([&] { mesh::read_mesh_file(dir / "binary.meshb"); }, (dir / "binary.meshb").string(), Place::kFile);
}

TEST(Medit, Garbage) {
  reject("hello\n", "not a MEDIT mesh");
  reject(std::string("\x01\0\0\0\x02\0\0\0\x03\0\0\0", 12), "binary MEDIT");
  reject("MeshVersionFormatted 2\nDimension 3\nEnd\n", "no Vertices");
  expect_error_at(replaced(kTwoHexes, "Dimension 3", "Dimension 4"), 3, "Dimension must be 2 or 3");
  expect_error_at(replaced(kTwoHexes, "Hexahedra\n", "Hexahedrons\n"), 18, "unknown MEDIT section 'Hexahedrons'");
  expect_error_at(kTwoHexes.substr(0, kTwoHexes.find("End")) + "Polyhedra\n1\n", 26, "unknown MEDIT section");
  expect_error_at(replaced(kTwoHexes, "Dimension 3\n", "Dimension 3\nHexahedra\n1\n1 2 5 4 7 8 11 10 1\n"), 6,
                  "before Vertices");
  expect_error_at(replaced(kTwoHexes, "Hexahedra", "Vertices\n0\nHexahedra"), 18, "a second Vertices");
}

TEST(Medit, IndicesOutOfRange) {
  for (const char* bad : {"13", "0", "-1", "-9223372036854775808", "9223372036854775807"})
    expect_error_at(replaced(kTwoHexes, "2 3 6 5 8 9 12 11 1", std::string("2 3 6 5 8 9 ") + bad + " 11 1"), 21, "out of range");
  expect_error_at(replaced(kTwoHexes, "2 3 6 5 8 9 12 11 1", "2 3 6 5 8 9 99999999999999999999 11 1"), 21, "out of range");
  expect_error_at(replaced(kTwoHexes, "1\n12\nEnd", "1\n13\nEnd"), 25, "out of range");
}

TEST(Medit, NonFiniteCoordinates) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999"})
    expect_error_at(replaced(kTwoHexes, "1 0 0 0\n", std::string("1 ") + bad + " 0 0\n"), 7, "");
}

TEST(Medit, CellUsingANodeTwice) {
  expect_error_at(replaced(kTwoHexes, "2 3 6 5 8 9 12 11 1", "2 3 6 5 8 9 12 2 1"), 21, "element 2 uses vertex 2 twice");
}

TEST(Medit, CountsThatDoNotMatch) {
  expect_error_at(replaced(kTwoHexes, "Vertices\n12", "Vertices\n13"), 18, "expected a number, found 'Hexahedra'");
  expect_error_at(replaced(kTwoHexes, "Vertices\n12", "Vertices\n11"), 17, "unknown MEDIT section '2'");
  expect_error_at(replaced(kTwoHexes, "Hexahedra\n2", "Hexahedra\n3"), 22, "expected an integer, found 'RequiredVertices'");
  expect_error_at(replaced(kTwoHexes, "Hexahedra\n2", "Hexahedra\n-2"), 19, "negative count");
  expect_error_at(replaced(kTwoHexes, "2 3 6 5 8 9 12 11 1", "2 3 6 5 8 9 12 11"), 22, "expected an integer, found 'RequiredVertices'");
  expect_error_at(replaced(kTwoHexes, "RequiredVertices\n2", "RequiredVertices\n3"), 26, "End");
}

TEST(Medit, HugeCountsFailFast) {
  const auto start = std::chrono::steady_clock::now();
  expect_error_at(replaced(kTwoHexes, "Vertices\n12", "Vertices\n1000000000000"), 5, "too many vertices");
  expect_error_at(replaced(kTwoHexes, "Vertices\n12", "Vertices\n1000000000"), 5, "too short");
  expect_error_at(replaced(kTwoHexes, "Hexahedra\n2", "Hexahedra\n1000000000000"), 19, "too short");
  expect_error_at(replaced(kTwoHexes, "Hexahedra\n2", "Hexahedra\n9223372036854775807"), 19, "too large");
  expect_error_at(replaced(kTwoHexes, "RequiredVertices\n2", "RequiredVertices\n1000000000000"), 23, "too short");
  expect_error_at(replaced(kTwoHexes, "RequiredVertices", "Triangles\n4611686018427387904\n1 2 3 0\nRequiredVertices"), 23,
                  "too large");
  expect_error_at(replaced(kTwoHexes, "RequiredVertices", "Triangles\n1000000000000\n1 2 3 0\nRequiredVertices"), 23, "too short");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(Medit, TruncatedFilesAreRejected) {
  ScratchDir dir;
  for (const auto& path : shared_meshes()) {
    SCOPED_TRACE(path.string());
    const SomeMesh m = some_mesh(mesh::read_mesh_file(path));
    const auto out = dir / "out.mesh";
    if (m.hex) mesh::write_medit(out, m.hexes);
    else mesh::write_medit(out, m.quads);
    const std::string text = read_text(out);
    const std::size_t begin = text.find("Vertices"), end = text.find(m.hex ? "Hexahedra" : "Quadrilaterals");
    const std::size_t cells_end = text.find_first_of("RE", end + 10) - 4;  // before the last reference number
    for (double f : {0.0, 0.001, 0.2, 0.5, 0.9, 0.999}) {
      // At least the last reference number and its newline cut off.
      const std::size_t cut = std::min(begin + static_cast<std::size_t>(f * static_cast<double>(end - begin)), end - 3);
      SCOPED_TRACE("cut at " + std::to_string(cut));
      reject(text.substr(0, cut));
    }
    for (double f : {0.001, 0.3, 0.7, 0.999}) {
      const std::size_t cut = end + 1 + static_cast<std::size_t>(f * static_cast<double>(cells_end - end - 1));
      SCOPED_TRACE("cut at " + std::to_string(cut));
      reject(text.substr(0, cut));
    }
  }
}

TEST(Medit, EveryPrefixOfASmallFile) {
  int accepted = 0;
  for (std::size_t n = 0; n < kTwoHexes.size(); ++n) {
    try {
      parse(kTwoHexes.substr(0, n));
      ++accepted;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  EXPECT_LT(accepted, 40);  // cuts between sections leave valid, shorter files
}


// kTwoHexes with references: vertices 1-12 ref = id mod 3, hexes 4 and 9, three boundary quads
// (the two bottom faces and one end face) with refs 21, 22, 23.
std::string two_hexes_with_references() {
  std::string text = kTwoHexes;
  int id = 0;
  for (const char* v : {"0 0 0", "1 0 0", "2 0 0", "0 1 0", "1 1 0", "2 1 0", "0 0 1", "1 0 1", "2 0 1", "0 1 1", "1 1 1", "2 1 1"}) {
    const std::string from = std::string(v) + " 0\n";
    const std::size_t at = text.find(from, text.find("Vertices"));
    text.replace(at, from.size(), std::string(v) + " " + std::to_string(++id % 3) + "\n");
  }
  text = replaced(text, "1 2 5 4 7 8 11 10 1\n2 3 6 5 8 9 12 11 1\n", "1 2 5 4 7 8 11 10 4\n2 3 6 5 8 9 12 11 9\n");
  return replaced(text, "RequiredVertices", "Quadrilaterals\n3\n1 4 5 2 21\n2 5 6 3 22\n3 6 12 9 23\nRequiredVertices");
}

void expect_same_references(const mesh::MeshFile& expected, const mesh::MeshFile& actual) {
  ASSERT_TRUE(expected.groups && actual.groups);
  EXPECT_EQ(actual.groups->format, "medit");
  EXPECT_EQ(actual.groups->vertex_refs, expected.groups->vertex_refs);
  EXPECT_EQ(actual.groups->hex_refs, expected.groups->hex_refs);
  EXPECT_EQ(actual.groups->quad_refs, expected.groups->quad_refs);
  EXPECT_EQ(actual.points, expected.points);
  EXPECT_EQ(actual.hexes, expected.hexes);
  EXPECT_EQ(actual.quads, expected.quads);
  EXPECT_EQ(actual.fixed, expected.fixed);
}

TEST(Medit, ReadsReferenceNumbers) {
  const mesh::MeshFile f = parse(two_hexes_with_references());
  ASSERT_TRUE(f.groups);
  EXPECT_EQ(f.groups->vertex_refs, (std::vector<int>{1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0}));
  EXPECT_EQ(f.groups->hex_refs, (std::vector<int>{4, 9}));
  EXPECT_EQ(f.groups->quad_refs, (std::vector<int>{21, 22, 23}));
  EXPECT_EQ(f.quads.size(), 3u);
  EXPECT_EQ(parse(replaced(kTwoHexes, "11 10 1\n", "11 10 -7\n")).groups->hex_refs, (std::vector<int>{-7, 1}));
}

TEST(Medit, RoundTripKeepsBoundaryQuadsAndReferences) {
  ScratchDir dir;
  const mesh::MeshFile original = parse(two_hexes_with_references());
  // As a hex mesh (the quads travel in its groups) and as a quad mesh (the hexes do).
  mesh::write_medit(dir / "hex.mesh", mesh::take_hex_mesh(parse(two_hexes_with_references())));
  mesh::write_mesh(dir / "quad.mesh", mesh::take_quad_mesh(parse(two_hexes_with_references())));
  for (const char* name : {"hex.mesh", "quad.mesh"}) {
    SCOPED_TRACE(name);
    const mesh::MeshFile back = mesh::read_medit(dir / name);
    expect_same_references(original, back);
    // Written again from what was read: the same bytes.
    mesh::write_medit(dir / "again.mesh", mesh::take_hex_mesh(mesh::read_medit(dir / name)));
    if (std::string(name) == "hex.mesh") EXPECT_EQ(read_text(dir / "again.mesh"), read_text(dir / name));
  }
}

TEST(Medit, AMeshFromAnotherFormatIsWrittenWithZeroReferences) {
  ScratchDir dir;
  const mesh::HexMesh m = two_hexes();
  mesh::write_mesh(dir / "m.vtk", m);
  mesh::write_mesh(dir / "m.mesh", mesh::take_hex_mesh(mesh::read_mesh_file(dir / "m.vtk")));
  const mesh::MeshFile back = mesh::read_medit(dir / "m.mesh");
  expect_same_mesh(m, back, true, "from vtk");
  EXPECT_EQ(back.groups->vertex_refs, std::vector<int>(12, 0));
  EXPECT_EQ(back.groups->hex_refs, std::vector<int>(2, 0));
  EXPECT_TRUE(back.quads.empty());
  // Exodus blocks become references: each hex gets its block's id.
  mesh::HexMesh blocks = two_hexes();
  auto g = std::make_shared<mesh::MeshGroups>();
  g->format = "exodus";
  g->num_points = 12;
  g->blocks = {{5, "a", "HEX8", 8, 0, 1, {}}, {8, "b", "HEX8", 8, 1, 1, {}}};
  blocks.groups = g;
  mesh::write_medit(dir / "blocks.mesh", blocks);
  EXPECT_EQ(mesh::read_medit(dir / "blocks.mesh").groups->hex_refs, (std::vector<int>{5, 8}));
  // Groups that no longer fit the mesh (points added) are ignored, not misapplied.
  mesh::HexMesh grown = mesh::take_hex_mesh(parse(two_hexes_with_references()));
  grown.points.conservativeResize(3, 13);
  grown.points.col(12) = Eigen::Vector3d(5, 5, 5);
  mesh::write_medit(dir / "grown.mesh", grown);
  const mesh::MeshFile f = mesh::read_medit(dir / "grown.mesh");
  EXPECT_EQ(f.groups->vertex_refs, std::vector<int>(13, 0));
  EXPECT_TRUE(f.quads.empty());
}

TEST(Medit, MeshioReadsWhatWeWrite) {
  if (!python_has("meshio numpy")) GTEST_SKIP() << "no meshio for /usr/bin/python3";
  ScratchDir dir;
  mesh::write_medit(dir / "out.mesh", mesh::take_hex_mesh(parse(two_hexes_with_references())));
  const int status = run_python(dir, "check", R"(
import meshio, numpy as np
m = meshio.read("out.mesh")
assert m.points.shape == (12, 3), m.points.shape
cells = {c.type: c.data for c in m.cells}
assert cells["hexahedron"].tolist() == [[0, 1, 4, 3, 6, 7, 10, 9], [1, 2, 5, 4, 7, 8, 11, 10]], cells
assert cells["quad"].tolist() == [[0, 3, 4, 1], [1, 4, 5, 2], [2, 5, 11, 8]], cells
refs = {m.cells[i].type: m.cell_data["medit:ref"][i].tolist() for i in range(len(m.cells))}
assert refs == {"hexahedron": [4, 9], "quad": [21, 22, 23]}, refs
assert m.point_data["medit:ref"].tolist() == [1, 2, 0] * 4, m.point_data
print("ok")
)");
  EXPECT_EQ(status, 0) << read_text(dir / "check.out");
}

TEST(Medit, BadReferenceNumbersNameTheLine) {
  expect_error_at(replaced(kTwoHexes, "2 3 6 5 8 9 12 11 1", "2 3 6 5 8 9 12 11 99999999999"), 21,
                  "reference number 99999999999 out of range");
  expect_error_at(replaced(kTwoHexes, "1 0 0 0\n", "1 0 0 x\n"), 7, "");
}

TEST(Medit, OptimizeMovesNodesAndKeepsTheBoundaryQuads) {
  ScratchDir dir;
  // A perturbed 4x4x4 box with its boundary faces as Quadrilaterals (refs 1..6 by side) and
  // vertex refs 0/1 (interior/boundary).
  mesh::HexMesh m = mesh::structured_box(4, 4, 4);
  mesh::PerturbOptions po;
  po.amplitude = 0.3;
  mesh::perturb_free_nodes(m, po);
  const mesh::Topology<8> t = mesh::build_topology(m);
  auto g = std::make_shared<mesh::MeshGroups>();
  g->format = "medit";
  g->num_points = static_cast<std::size_t>(m.num_points());
  for (int v = 0; v < m.num_points(); ++v) g->vertex_refs.push_back(t.boundary_node[v]);
  g->hex_refs.assign(m.cells.size(), 3);
  for (const auto& f : t.boundary_faces) {
    g->other_quads.push_back(f);
    g->quad_refs.push_back(static_cast<int>(g->other_quads.size() % 6) + 1);
  }
  m.groups = g;
  mesh::write_medit(dir / "in.mesh", m);
  const RunResult r = run_hexshape({"optimize", (dir / "in.mesh").string(), (dir / "out.mesh").string(), "--quiet",
                                    "--converge", "--max-iterations", "20", "--threads", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const mesh::MeshFile in = mesh::read_medit(dir / "in.mesh"), out = mesh::read_medit(dir / "out.mesh");
  EXPECT_EQ(out.hexes, in.hexes);
  EXPECT_EQ(out.quads, in.quads);  // the same vertex indices: nodes moved, nothing renumbered
  EXPECT_EQ(out.quads.size(), 96u);
  EXPECT_EQ(out.groups->vertex_refs, in.groups->vertex_refs);
  EXPECT_EQ(out.groups->hex_refs, in.groups->hex_refs);
  EXPECT_EQ(out.groups->quad_refs, in.groups->quad_refs);
  EXPECT_GT((out.points - in.points).cwiseAbs().maxCoeff(), 1e-3);  // interior nodes moved
  for (int v = 0; v < m.num_points(); ++v)
    if (t.boundary_node[v]) EXPECT_EQ(out.points.col(v), in.points.col(v));
}
}  // namespace
}  // namespace hexshape::testing
