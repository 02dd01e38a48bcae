// Integer point and cell arrays in VTU files (read and write, every integer type VTK writes), and
// the .pvtu index: ParaView's layout (PPointData, PCellData, PPoints, Piece sources), one piece
// read alone, all pieces joined by GlobalNodeIds with the ghosts dropped, and one-line errors
// naming the index line and the piece.
#include "mesh/generators.hpp"
#include "mesh/pvtu.hpp"
#include "mesh/vtu.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using Type = mesh::IntegerField::Type;

mesh::IntegerField field(const std::string& name, Type type, std::vector<std::int64_t> values) {
  mesh::IntegerField f;
  f.name = name;
  f.type = type;
  f.values = std::move(values);
  return f;
}

void expect_field(const std::vector<mesh::IntegerField>& fields, const mesh::IntegerField& expected) {
  const mesh::IntegerField* f = mesh::find_field(fields, expected.name);
  ASSERT_NE(f, nullptr) << expected.name;
  EXPECT_EQ(f->type, expected.type) << expected.name;
  EXPECT_EQ(f->values, expected.values) << expected.name;
}

TEST(VtuIntegerArrays, RoundTripInEveryTypeAsciiAndBase64) {
  mesh::HexMesh box = mesh::structured_box(2, 1, 1);  // 12 points, 2 cells
  box.fixed.assign(12, 0);
  box.fixed[3] = 1;
  mesh::WriteOptions options;
  options.point_integers = {field("GlobalNodeIds", Type::kInt64, {0, 5, 9, 1LL << 40, 3, 4, 6, 7, 8, 10, 11, -12}),
                            field("vtkGhostType", Type::kUInt8, {0, 1, 0, 0, 1, 1, 0, 0, 255, 0, 0, 0}),
                            field("OwnerRank", Type::kInt32, {0, 1, 2, 3, -4, 5, 6, 7, 8, 9, 2147483647, -2147483647})};
  options.cell_integers = {field("GlobalCellIds", Type::kInt64, {7, 3}), field("vtkGhostType", Type::kUInt8, {0, 1})};
  options.cell_fields = {{"quality", {0.5, 0.25}, 1}};
  ScratchDir dir;
  for (bool binary : {true, false}) {
    options.binary = binary;
    const auto path = dir / (binary ? "b.vtu" : "a.vtu");
    mesh::write_vtu(path, box, options);
    const mesh::MeshFile file = mesh::read_vtu(path);
    expect_same_mesh(box, file, true, path.string());
    ASSERT_EQ(file.point_integers.size(), 3u) << "`fixed` is a flag, not an integer array";
    for (const auto& f : options.point_integers) expect_field(file.point_integers, f);
    ASSERT_EQ(file.cell_integers.size(), 2u) << "a Float64 array is not an integer array";
    for (const auto& f : options.cell_integers) expect_field(file.cell_integers, f);
    const std::string text = read_text(path);
    EXPECT_NE(text.find("<DataArray type=\"UInt8\" Name=\"vtkGhostType\""), std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Int64\" Name=\"GlobalNodeIds\""), std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"Int32\" Name=\"OwnerRank\""), std::string::npos);
  }
  options.cell_integers[0].values.pop_back();
  EXPECT_THROW(mesh::write_vtu(dir / "c.vtu", box, options), std::invalid_argument);
}

// A VTU as VTK writes it: 16-bit and unsigned 32-bit arrays, a two-component integer array
// (skipped), a Float32 array (not an integer array).
const std::string kTwoQuads =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    "  <UnstructuredGrid>\n"
    "    <Piece NumberOfPoints=\"6\" NumberOfCells=\"2\">\n"
    "      <PointData>\n"
    "        <DataArray type=\"Int16\" Name=\"level\" format=\"ascii\">-3 0 1 2 3 32767</DataArray>\n"
    "        <DataArray type=\"Int32\" Name=\"pair\" NumberOfComponents=\"2\" format=\"ascii\">1 2 3 4 5 6 7 8 9 10 11 12</DataArray>\n"
    "        <DataArray type=\"Float32\" Name=\"t\" format=\"ascii\">0 0 0 0 0 0</DataArray>\n"
    "      </PointData>\n"
    "      <CellData>\n"
    "        <DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">4294967295 0</DataArray>\n"
    "      </CellData>\n"
    "      <Points>\n"
    "        <DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0</DataArray>\n"
    "      </Points>\n"
    "      <Cells>\n"
    "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 4 3 1 2 5 4</DataArray>\n"
    "        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4 8</DataArray>\n"
    "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">9 9</DataArray>\n"
    "      </Cells>\n"
    "    </Piece>\n"
    "  </UnstructuredGrid>\n"
    "</VTKFile>\n";

TEST(VtuIntegerArrays, ReadsTheTypesVtkWrites) {
  const mesh::MeshFile file = mesh::parse_vtu("q.vtu", kTwoQuads);
  ASSERT_EQ(file.point_integers.size(), 1u);
  expect_field(file.point_integers, field("level", Type::kInt32, {-3, 0, 1, 2, 3, 32767}));
  ASSERT_EQ(file.cell_integers.size(), 1u);
  expect_field(file.cell_integers, field("id", Type::kInt64, {4294967295LL, 0}));
}

TEST(VtuIntegerArrays, BadValuesAndDuplicateNamesAreOneLineErrors) {
  expect_line_error([&] { mesh::parse_vtu("q.vtu", replaced(kTwoQuads, "-3 0 1", "-3 0.5 1")); }, "q.vtu", 6, "level");
  expect_line_error([&] { mesh::parse_vtu("q.vtu", replaced(kTwoQuads, "4294967295 0<", "4294967295<")); }, "q.vtu", 11,
                    "id");
  const std::string twice = replaced(kTwoQuads, "<DataArray type=\"Float32\" Name=\"t\"", "<DataArray type=\"Int8\" Name=\"level\"");
  expect_line_error([&] { mesh::parse_vtu("q.vtu", twice); }, "q.vtu", 8, "two DataArrays named 'level'");
}

// Two pieces of a 2x1 strip of quads written by hand the way hexshape partition writes them:
// piece 0 owns cell 0 (global nodes 0 1 3 4), piece 1 owns cell 1 (1 2 4 5); each has the other
// as a ghost. Points are numbered by global id within each piece.
std::string quad_piece(int part) {
  const std::string own = part == 0 ? "0 1 4 3" : "1 2 5 4";
  const std::string ghost = part == 0 ? "1 2 5 4" : "0 1 4 3";
  return "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <UnstructuredGrid>\n"
         "    <Piece NumberOfPoints=\"6\" NumberOfCells=\"2\">\n"
         "      <PointData>\n"
         "        <DataArray type=\"Int64\" Name=\"GlobalNodeIds\" format=\"ascii\">0 1 2 3 4 5</DataArray>\n"
         "      </PointData>\n"
         "      <CellData>\n"
         "        <DataArray type=\"Int64\" Name=\"GlobalCellIds\" format=\"ascii\">" +
         std::string(part == 0 ? "0 1" : "1 0") +
         "</DataArray>\n"
         "        <DataArray type=\"UInt8\" Name=\"vtkGhostType\" format=\"ascii\">0 1</DataArray>\n"
         "      </CellData>\n"
         "      <Points>\n"
         "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0</DataArray>\n"
         "      </Points>\n"
         "      <Cells>\n"
         "        <DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">" +
         own + " " + ghost +
         "</DataArray>\n"
         "        <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">4 8</DataArray>\n"
         "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">9 9</DataArray>\n"
         "      </Cells>\n"
         "    </Piece>\n"
         "  </UnstructuredGrid>\n"
         "</VTKFile>\n";
}

// Line 10 and 11: the two pieces.
const std::string kIndex =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    "  <PUnstructuredGrid GhostLevel=\"1\">\n"
    "    <PPointData><PDataArray type=\"Int64\" Name=\"GlobalNodeIds\"/></PPointData>\n"
    "    <PCellData>\n"
    "      <PDataArray type=\"Int64\" Name=\"GlobalCellIds\"/> <PDataArray type=\"UInt8\" Name=\"vtkGhostType\"/>\n"
    "    </PCellData>\n"
    "    <PPoints><PDataArray type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
    "    <!-- the pieces -->\n"
    "    <Piece Source=\"strip_0.vtu\"/>\n"
    "    <Piece Source='sub/strip&amp;1.vtu' />\n"
    "  </PUnstructuredGrid>\n"
    "</VTKFile>\n";

struct Strip {
  ScratchDir dir;
  std::filesystem::path index = dir / "strip.pvtu";
  Strip() {
    std::filesystem::create_directory(dir / "sub");
    write_text(dir / "strip_0.vtu", quad_piece(0));
    write_text(dir / "sub" / "strip&1.vtu", quad_piece(1));
    write_text(index, kIndex);
  }
};

TEST(Pvtu, ReadsTheIndexAsParaViewWritesIt) {
  Strip strip;
  const mesh::PvtuIndex index = mesh::read_pvtu_index(strip.index);
  EXPECT_EQ(index.ghost_level, 1);
  ASSERT_EQ(index.sources, (std::vector<std::string>{"strip_0.vtu", "sub/strip&1.vtu"}));
  EXPECT_EQ(index.pieces[1], strip.dir / "sub" / "strip&1.vtu");
  EXPECT_EQ(index.lines, (std::vector<int>{10, 11}));
  ASSERT_EQ(index.point_arrays.size(), 1u);
  EXPECT_EQ(index.point_arrays[0].name, "GlobalNodeIds");
  ASSERT_EQ(index.cell_arrays.size(), 2u);
  EXPECT_EQ(index.cell_arrays[1].name, "vtkGhostType");
  EXPECT_EQ(index.cell_arrays[1].type, "UInt8");

  const mesh::MeshFile piece = mesh::read_pvtu_piece(index, 1);
  EXPECT_EQ(piece.quads.size(), 2u);
  EXPECT_EQ(piece.quads[0], (std::array<int, 4>{1, 2, 5, 4}));
}

TEST(Pvtu, JoinsThePiecesByGlobalIdAndDropsTheGhosts) {
  Strip strip;
  const mesh::MeshFile merged = mesh::read_mesh_file(strip.index);
  EXPECT_EQ(merged.source, strip.index.string());
  ASSERT_EQ(merged.points.cols(), 6);
  ASSERT_EQ(merged.quads.size(), 2u);
  EXPECT_EQ(merged.quads[0], (std::array<int, 4>{0, 1, 4, 3}));
  EXPECT_EQ(merged.quads[1], (std::array<int, 4>{1, 2, 5, 4}));
  EXPECT_EQ(merged.points.col(5), Eigen::Vector3d(2, 1, 0));
  EXPECT_TRUE(merged.hexes.empty());
}

TEST(Pvtu, WritesOnePieceAndTheIndexListingItsArrays) {
  mesh::HexMesh box = mesh::structured_box(3, 2, 2);
  box.fixed.assign(static_cast<std::size_t>(box.num_points()), 0);
  box.fixed[0] = 1;
  mesh::WriteOptions options;
  options.cell_fields = {{"quality", std::vector<double>(12, 0.5), 1}};
  ScratchDir dir;
  mesh::write_mesh(dir / "box.pvtu", box, options);
  const std::string index = read_text(dir / "box.pvtu");
  for (const char* expected :
       {"<VTKFile type=\"PUnstructuredGrid\"", "<PUnstructuredGrid GhostLevel=\"0\">", "<PPointData>",
        "<PDataArray type=\"Int32\" Name=\"fixed\" NumberOfComponents=\"1\"/>", "<PCellData>",
        "<PDataArray type=\"Float64\" Name=\"quality\" NumberOfComponents=\"1\"/>",
        "<PPoints>\n      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>",
        "<Piece Source=\"box_0.vtu\"/>"})
    EXPECT_NE(index.find(expected), std::string::npos) << expected << " not in\n" << index;
  EXPECT_TRUE(std::filesystem::exists(dir / "box_0.vtu"));
  expect_same_mesh(box, mesh::read_mesh_file(dir / "box.pvtu"), true, "one piece");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2u) << "a temporary file was left behind";
}

TEST(Pvtu, AMissingPieceNamesTheIndexLineAndThePiece) {
  Strip strip;
  std::filesystem::remove(strip.dir / "sub" / "strip&1.vtu");
  for (int whole : {1, 0}) {
    const std::string message = expect_input_error(
        [&] {
          if (whole) mesh::read_mesh_file(strip.index);
          else mesh::read_pvtu_piece(mesh::read_pvtu_index(strip.index), 1);
        },
        strip.index.string(), Place::kLine);
    EXPECT_NE(message.find(strip.index.string() + ":11: piece 1 (sub/strip&1.vtu): "), std::string::npos) << message;
    EXPECT_NE(message.find("cannot open"), std::string::npos) << message;
  }
  // A broken piece: its own line too.
  write_text(strip.dir / "sub" / "strip&1.vtu", replaced(quad_piece(1), "1 0</DataArray>", "1 x</DataArray>"));
  const std::string message = expect_input_error([&] { mesh::read_mesh_file(strip.index); }, strip.index.string(), Place::kLine);
  EXPECT_NE(message.find("piece 1 (sub/strip&1.vtu): " + (strip.dir / "sub" / "strip&1.vtu").string() + ":9: "),
            std::string::npos)
      << message;
  EXPECT_THROW(mesh::read_pvtu_piece(mesh::read_pvtu_index(strip.index), 2), InputError);
}

TEST(Pvtu, PiecesThatCannotBeJoinedAreOneLineErrors) {
  {
    Strip strip;  // no global ids
    write_text(strip.dir / "strip_0.vtu",
               replaced(quad_piece(0), "Name=\"GlobalNodeIds\"", "Name=\"ids\""));
    const std::string m = expect_input_error([&] { mesh::read_mesh_file(strip.index); }, strip.index.string(), Place::kLine);
    EXPECT_NE(m.find(":10: piece 0 (strip_0.vtu): no point array GlobalNodeIds"), std::string::npos) << m;
  }
  {
    Strip strip;  // a shared node in two places
    write_text(strip.dir / "strip_0.vtu", replaced(quad_piece(0), "1 0 0 2 0 0", "1 0 0.5 2 0 0"));
    const std::string m = expect_input_error([&] { mesh::read_mesh_file(strip.index); }, strip.index.string(), Place::kLine);
    EXPECT_NE(m.find("node GlobalNodeIds 1 is not where piece"), std::string::npos) << m;
  }
  {
    Strip strip;  // a ghost not marked as one
    write_text(strip.dir / "strip_0.vtu", replaced(quad_piece(0), "\"vtkGhostType\" format=\"ascii\">0 1", "\"vtkGhostType\" format=\"ascii\">0 0"));
    const std::string m = expect_input_error([&] { mesh::read_mesh_file(strip.index); }, strip.index.string(), Place::kLine);
    EXPECT_NE(m.find("cell GlobalCellIds 1 is also in piece"), std::string::npos) << m;
  }
}

TEST(Pvtu, BadIndexFilesNameTheirLine) {
  ScratchDir dir;
  const auto index = dir / "x.pvtu";
  const auto reject = [&](const std::string& text, int line, const std::string& what) {
    write_text(index, text);
    expect_line_error([&] { mesh::read_pvtu_index(index); }, index.string(), line, what);
  };
  reject(replaced(kIndex, "PUnstructuredGrid\" version", "UnstructuredGrid\" version"), 2, "not PUnstructuredGrid");
  reject(replaced(kIndex, "<Piece Source=\"strip_0.vtu\"/>", "<Piece/>"), 10, "no Source");
  reject(replaced(kIndex, "<Piece Source=\"strip_0.vtu\"/>", "<Piece Source=\"strip_0.vtu/>"), 10, "not closed");
  reject(replaced(kIndex, "GhostLevel=\"1\"", "GhostLevel=\"one\""), 3, "GhostLevel");
  reject(replaced(replaced(kIndex, "<Piece Source=\"strip_0.vtu\"/>", ""), "<Piece Source='sub/strip&amp;1.vtu' />", ""), 3,
         "no <Piece");
  write_text(index, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\"\n");
  expect_input_error([&] { mesh::read_pvtu_index(index); }, index.string(), Place::kLine);
  expect_input_error([&] { mesh::read_mesh_file(dir / "none.pvtu"); }, (dir / "none.pvtu").string(), Place::kFile);
}

}  // namespace
}  // namespace hexshape::testing
