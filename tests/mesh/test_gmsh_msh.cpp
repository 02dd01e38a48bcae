// gmsh .msh through libgmsh: 2.2 and 4.1, ASCII and binary, written by meshio and by gmsh itself,
// round trips keeping entities and physical groups, the `fixed` physical group, refusals, and
// the header check hexshape does itself.
#include "mesh/generators.hpp"
#include "mesh/gmsh_msh.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/mesh_groups.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/mesh/python_tool.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace hexshape::testing {
namespace {

#define REQUIRE_MESHIO()                                                                   \
  if (!python_has("meshio")) GTEST_SKIP() << "no meshio for /usr/bin/python3 (apt-get install python3-meshio)"

// Two hexes in physical volume 1 "solid", a boundary quad in physical surface 2 "fixed", a line
// (skipped) in physical curve 3 "edge"; written as 2.2 ASCII and binary by meshio, then as 4.1
// ASCII and binary by gmsh itself when /usr/bin/gmsh is there.
const char* kWriter = R"(
import meshio, numpy as np, os, subprocess
pts = np.array([[x, y, z] for z in range(3) for y in range(2) for x in range(2)], float)
pts[5] += [0.1, -0.05, 0.2]
def n(x, y, z): return x + 2 * y + 4 * z
hexes = lambda z: [n(0,0,z), n(1,0,z), n(1,1,z), n(0,1,z), n(0,0,z+1), n(1,0,z+1), n(1,1,z+1), n(0,1,z+1)]
cells = [("hexahedron", np.array([hexes(0), hexes(1)])), ("quad", np.array([[n(0,0,0), n(0,1,0), n(1,1,0), n(1,0,0)]])),
         ("line", np.array([[n(0,0,2), n(1,0,2)]]))]
m = meshio.Mesh(pts, cells,
                cell_data={"gmsh:physical": [np.array([1, 1]), np.array([2]), np.array([3])],
                           "gmsh:geometrical": [np.array([7, 7]), np.array([8]), np.array([9])]},
                field_data={"solid": np.array([1, 3]), "fixed": np.array([2, 2]), "edge": np.array([3, 1])})
meshio.write("v22a.msh", m, file_format="gmsh22", binary=False)
meshio.write("v22b.msh", m, file_format="gmsh22", binary=True)
if os.path.exists("/usr/bin/gmsh"):
    for flag, name in (([], "v41a.msh"), (["-bin"], "v41b.msh")):
        subprocess.run(["/usr/bin/gmsh", "v22a.msh", "-save", "-format", "msh41", *flag, "-o", name],
                       check=True, stdout=subprocess.DEVNULL)
)";

std::string head_of(const std::filesystem::path& p) { return read_text(p).substr(0, 40); }

TEST(Gmsh, OwnRoundTripInEveryVariant) {
  ScratchDir dir;
  mesh::HexMesh hexes = mesh::structured_box(3, 2, 2);
  hexes.points(1, 7) = 0.1234567890123456789;
  for (bool binary : {true, false}) {
    const auto path = dir / (binary ? "b.msh" : "a.msh");
    mesh::WriteOptions options;
    options.binary = binary;
    mesh::write_mesh(path, hexes, options);
    EXPECT_EQ(head_of(path).substr(0, 20), binary ? "$MeshFormat\n4.1 1 8\n" : "$MeshFormat\n4.1 0 8\n");
    const mesh::MeshFile f = mesh::read_mesh_file(path);
    if (binary) {
      expect_same_mesh(hexes, f, false, path.string());
    } else {
      // gmsh writes ASCII coordinates with 16 significant digits: within an ulp or two, not exact.
      EXPECT_EQ(f.hexes, hexes.cells);
      EXPECT_LE((f.points - hexes.points).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_NE(f.points(1, 7), hexes.points(1, 7));
    }
  }
  mesh::QuadMesh quads = mesh::structured_rectangle(3, 2, Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 2));
  mesh::write_mesh(dir / "q.msh", quads);
  expect_same_mesh(quads, mesh::read_mesh_file(dir / "q.msh"), false, "q.msh");
}

TEST(Gmsh, ReadsMeshioAndGmshFilesKeepingPhysicalGroups) {
  REQUIRE_MESHIO();
  ScratchDir dir;
  ASSERT_EQ(run_python(dir, "writer", kWriter), 0) << read_text(dir / "writer.out");
  std::vector<std::string> names = {"v22a.msh", "v22b.msh"};
  if (std::filesystem::exists(dir / "v41a.msh")) names.insert(names.end(), {"v41a.msh", "v41b.msh"});
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    mesh::MeshFile f = mesh::read_mesh_file(dir / name);
    ASSERT_EQ(f.points.cols(), 12);
    EXPECT_DOUBLE_EQ(f.points(2, 5), 1.2);
    ASSERT_EQ(f.hexes.size(), 2u);
    EXPECT_EQ(f.hexes[1], (std::array<int, 8>{4, 5, 7, 6, 8, 9, 11, 10}));
    EXPECT_EQ(f.quads.size(), 1u);
    EXPECT_EQ(f.other_cells, 1u);  // the line
    ASSERT_TRUE(f.groups);
    ASSERT_EQ(f.groups->blocks.size(), 2u);
    EXPECT_EQ(f.groups->blocks[0].name, "fixed");
    EXPECT_EQ(f.groups->blocks[1].name, "solid");
    EXPECT_EQ(f.groups->blocks[1].physical, std::vector<int>{1});
    EXPECT_EQ(f.groups->physical_names.size(), 3u);
    ASSERT_EQ(f.fixed.size(), 12u);  // the nodes of physical group `fixed`
    EXPECT_EQ(std::count(f.fixed.begin(), f.fixed.end(), 1), 4);
    mark_fixed_nodes(f, "edge");  // the skipped line's nodes still count for its group
    EXPECT_EQ(std::count(f.fixed.begin(), f.fixed.end(), 1), 6);
  }
}

TEST(Gmsh, OptimizedRoundTripKeepsEntitiesPhysicalGroupsAndVersion) {
  REQUIRE_MESHIO();
  ScratchDir dir;
  ASSERT_EQ(run_python(dir, "writer", kWriter), 0) << read_text(dir / "writer.out");
  for (const char* name : {"v22a.msh", "v22b.msh"}) {
    mesh::HexMesh m = mesh::take_hex_mesh(mesh::read_mesh_file(dir / name));
    m.points(0, 5) = 1.5;
    mesh::WriteOptions ascii;
    ascii.binary = false;
    mesh::write_mesh(dir / "out.msh", m, ascii);
    EXPECT_EQ(head_of(dir / "out.msh").substr(0, 20), "$MeshFormat\n2.2 0 8\n");
    ASSERT_EQ(run_python(dir, "reader", R"(
import meshio, numpy as np
m = meshio.read("out.msh")
assert m.points[5][0] == 1.5, m.points
types = sorted(c.type for c in m.cells)
assert types == ["hexahedron", "quad"], types
assert {k: list(v) for k, v in m.field_data.items()} == {"solid": [1, 3], "fixed": [2, 2]}, m.field_data
for c, p in zip(m.cells, m.cell_data["gmsh:physical"]):
    assert list(p) == ([1, 1] if c.type == "hexahedron" else [2]), (c.type, p)
)"), 0) << read_text(dir / "reader.out") << name;
    const mesh::MeshFile back = mesh::read_mesh_file(dir / "out.msh");
    EXPECT_EQ(back.hexes, m.cells);
    EXPECT_EQ(back.groups->blocks.size(), 2u);
  }
}

TEST(Gmsh, HigherOrderIsRefusedNamingTheEntityAndOtherElementsAreSkipped) {
  REQUIRE_MESHIO();
  ScratchDir dir;
  ASSERT_EQ(run_python(dir, "writer", R"(
import meshio, numpy as np
pts = np.random.default_rng(1).random((27, 3))
meshio.write("hex27.msh", meshio.Mesh(pts, [("hexahedron27", np.array([list(range(27))]))]), file_format="gmsh22", binary=False)
meshio.write("tet.msh", meshio.Mesh(pts, [("hexahedron", np.array([list(range(8))])), ("tetra", np.array([[8, 9, 10, 11]]))]),
             file_format="gmsh22", binary=False)
)"), 0) << read_text(dir / "writer.out");
  const std::string path = (dir / "hex27.msh").string();
  const std::string m = expect_input_error([&] { mesh::read_mesh_file(path); }, path, Place::kFile);
  EXPECT_NE(m.find("volume"), std::string::npos) << m;
  const mesh::MeshFile f = mesh::read_mesh_file(dir / "tet.msh");
  EXPECT_EQ(f.hexes.size(), 1u);
  EXPECT_EQ(f.other_cells, 1u);
}

TEST(Gmsh, HeaderVersionIsCheckedByHexshape) {
  EXPECT_EQ(mesh::parse_msh_version("f", "$MeshFormat\n2.2 0 8\n"), 2.2);
  EXPECT_EQ(mesh::parse_msh_version("f", "\n  $MeshFormat\r\n4.1 1 8\n"), 4.1);
  for (const char* bad : {"", "$Nodes\n", "$MeshFormat", "$MeshFormat\n", "$MeshFormat\nx", "$MeshFormat\n1.0 0 8",
                          "$MeshFormat\n3.0 0 8", "$MeshFormat\n4.1.2 0 8", "$MeshFormat\n5 0 8", "$MeshFormat\n. 0 8"})
    expect_input_error([&] { mesh::parse_msh_version("f.msh", bad); }, "f.msh", Place::kFile);
}

TEST(Gmsh, BadFilesAreOneLineNamingTheFile) {
  ScratchDir dir;
  write_text(dir / "text.msh", "hello\n");
  write_text(dir / "cut.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\ngarbage");
  write_text(dir / "v22cut.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n");
  for (const char* name : {"text.msh", "cut.msh", "v22cut.msh", "missing.msh"}) {
    const std::string path = (dir / name).string();
    expect_input_error([&] { mesh::read_mesh_file(path); }, path, Place::kFile);
  }
  const std::string out = (dir / "no-such-folder" / "x.msh").string();
  expect_input_error([&] { mesh::write_mesh(out, mesh::structured_box(1, 1, 1)); }, out, Place::kFile);
  // gmsh is usable again after its errors.
  const mesh::HexMesh box = mesh::structured_box(2, 1, 1);
  mesh::write_mesh(dir / "good.msh", box);
  expect_same_mesh(box, mesh::read_mesh_file(dir / "good.msh"), false, "good.msh");
}

}  // namespace
}  // namespace hexshape::testing
