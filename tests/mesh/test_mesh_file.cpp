// Format dispatch by extension, taking one cell kind out of a file, and what is written where.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <set>

namespace hexshape::testing {
namespace {

TEST(MeshFile, EveryExtensionReadsBackTheSameMesh) {
  ScratchDir dir;
  mesh::HexMesh hexes = mesh::structured_box(2, 3, 1);
  hexes.fixed.assign(hexes.num_points(), 0);
  hexes.fixed[5] = 1;
  mesh::QuadMesh quads = mesh::structured_rectangle(3, 2, Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 2));
  for (const char* name : {"h.vtk", "h.VTK", "h.vtu", "h.mesh"}) {
    mesh::write_mesh(dir / name, hexes);
    expect_same_mesh(hexes, mesh::read_mesh_file(dir / name), true, name);
  }
  for (const char* name : {"q.vtk", "q.vtu", "q.mesh", "q.obj", "q.OFF"}) {
    mesh::write_mesh(dir / name, quads);
    expect_same_mesh(quads, mesh::read_mesh_file(dir / name), false, name);
  }
  // PLY goes through OpenMesh, whose coordinates are float: these small integers are exact.
  for (const char* name : {"q.ply"}) {
    mesh::write_mesh(dir / name, quads);
    const mesh::MeshFile f = mesh::read_mesh_file(dir / name);
    EXPECT_EQ(f.quads, quads.cells) << name;
    EXPECT_TRUE((f.points.array() == quads.points.array()).all()) << name;
  }
}

TEST(MeshFile, UnknownExtensionsWriteNothing) {
  ScratchDir dir;
  const mesh::HexMesh hexes = mesh::structured_box(1, 1, 1);
  for (const char* name : {"out.xyz", "out", "out.obj", "out.meshb"}) {
    const std::string path = (dir / name).string();
    expect_input_error([&] { mesh::write_mesh(path, hexes); }, path, Place::kFile);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  write_text(dir / "in.xyz", "1 2 3\n");
  const std::string m = expect_input_error([&] { mesh::read_mesh_file(dir / "in.xyz"); }, (dir / "in.xyz").string(), Place::kFile);
  EXPECT_NE(m.find("unknown mesh format"), std::string::npos) << m;
}

TEST(MeshFile, OneRegistryEntryPerFormatWithItsExtensions) {
  std::set<std::string> extensions;
  for (const auto& e : mesh::mesh_formats().entries()) {
    SCOPED_TRACE(e.name);
    EXPECT_FALSE(e.description.empty());
    EXPECT_EQ(e.description.find('\n'), std::string::npos);
    EXPECT_FALSE(e.value.extensions.empty());
    EXPECT_TRUE(e.value.read || !e.value.refusal.empty());
    for (const auto& x : e.value.extensions) {
      EXPECT_TRUE(extensions.insert(x).second) << x << " belongs to two formats";
      EXPECT_EQ(mesh::format_of("m" + x)->name, e.name);
    }
  }
  for (const char* name : {"vtk", "vtu", "medit", "exodus", "gmsh", "openmesh"}) EXPECT_TRUE(mesh::mesh_formats().contains(name));
  EXPECT_EQ(mesh::format_of("m.EXO")->name, "exodus");
  EXPECT_FALSE(mesh::format_of("m.xyz"));
}

TEST(MeshFile, TakeOneKind) {
  mesh::MeshFile f;
  f.source = "m.vtk";
  f.points = mesh::structured_box(1, 1, 1).points;
  f.quads.push_back({0, 1, 3, 2});
  f.other_cells = 3;
  EXPECT_EQ(mesh::describe(f), "8 points, 0 hexes, 1 quads, 3 other cells skipped");
  const std::string m = expect_input_error([&] { mesh::take_hex_mesh(mesh::MeshFile(f)); }, "m.vtk", Place::kFile);
  EXPECT_NE(m.find("no hexahedra"), std::string::npos);
  const mesh::QuadMesh q = mesh::take_quad_mesh(std::move(f));
  EXPECT_EQ(q.num_cells(), 1);
  EXPECT_EQ(q.num_points(), 8);
}

}  // namespace
}  // namespace hexshape::testing
