// Exodus II through libexodusii: round trips of hexshape's own files and of files meshio wrote,
// blocks and node/side sets kept, the `fixed` node set, and one-line errors naming the file.
#include "mesh/exodus.hpp"
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/mesh_groups.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/mesh/python_tool.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace hexshape::testing {
namespace {

#define REQUIRE_MESHIO()                                                              \
  if (!python_has("meshio netCDF4")) GTEST_SKIP() << "no meshio/netCDF4 for /usr/bin/python3 " \
                                                    "(apt-get install python3-meshio python3-netcdf4)"

// Two hex blocks (ids 1 and 2 in meshio's numbering), a quad block, node sets `fixed` and `top`.
const char* kMeshioWriter = R"(
import meshio, numpy as np
pts = np.array([[x, y, z] for z in range(3) for y in range(2) for x in range(2)], float)
pts[5] += [0.1, -0.05, 0.2]
def n(x, y, z): return x + 2 * y + 4 * z
hexes = lambda z: [n(0,0,z), n(1,0,z), n(1,1,z), n(0,1,z), n(0,0,z+1), n(1,0,z+1), n(1,1,z+1), n(0,1,z+1)]
cells = [("hexahedron", np.array([hexes(0)])), ("hexahedron", np.array([hexes(1)])),
         ("quad", np.array([[n(0,0,0), n(0,1,0), n(1,1,0), n(1,0,0)]]))]
m = meshio.Mesh(pts, cells, point_sets={"fixed": np.array([0, 1, 2, 3]), "top": np.array([8, 9, 10, 11])})
meshio.write("meshio.exo", m)
)";

TEST(Exodus, OwnRoundTripKeepsPointsCellsAndFixedFlags) {
  ScratchDir dir;
  mesh::HexMesh hexes = mesh::structured_box(3, 2, 2);
  hexes.points(0, 7) = 0.1234567890123456789;
  hexes.fixed.assign(hexes.num_points(), 0);
  hexes.fixed[4] = hexes.fixed[11] = 1;
  for (const char* name : {"h.e", "h.exo", "h.G"}) {
    mesh::write_mesh(dir / name, hexes);
    const mesh::MeshFile f = mesh::read_mesh_file(dir / name);
    expect_same_mesh(hexes, f, true, name);
    ASSERT_TRUE(f.groups);
    ASSERT_EQ(f.groups->blocks.size(), 1u);
    EXPECT_EQ(f.groups->blocks[0].type, "HEX8");
    ASSERT_TRUE(f.groups->node_set("fixed"));
    EXPECT_EQ(f.groups->node_set("fixed")->nodes, (std::vector<int>{4, 11}));
  }
  mesh::QuadMesh quads = mesh::structured_rectangle(3, 2, Eigen::Vector2d(0, 0), Eigen::Vector2d(3, 2));
  quads.points(2, 3) = 0.5;  // not planar: a 3D file
  mesh::write_mesh(dir / "q.exo", quads);
  expect_same_mesh(quads, mesh::read_mesh_file(dir / "q.exo"), false, "q.exo");
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "q.exo"));
}

TEST(Exodus, SideSetsAndBlocksSurviveAnOptimizedRoundTrip) {
  ScratchDir dir;
  mesh::HexMesh hexes = mesh::structured_box(2, 1, 1);
  auto groups = std::make_shared<mesh::MeshGroups>();
  groups->format = "exodus";
  groups->num_points = static_cast<std::size_t>(hexes.num_points());
  groups->blocks = {{10, "left", "HEX8", 8, 0, 1, {}}, {20, "right", "HEXAHEDRON", 8, 1, 1, {}},
                    {30, "skin", "SHELL4", 4, 0, 1, {}}};
  groups->other_quads = {{0, 3, 4, 1}};
  groups->node_sets = {{5, "wall", {0, 1, 2}}};
  groups->side_sets = {{7, "inlet", {1, 2, 3}, {5, 6, 1}}};
  hexes.groups = groups;
  mesh::write_mesh(dir / "in.exo", hexes);

  mesh::MeshFile f = mesh::read_mesh_file(dir / "in.exo");
  ASSERT_TRUE(f.groups);
  ASSERT_EQ(f.groups->blocks.size(), 3u);
  EXPECT_EQ(f.groups->blocks[1].id, 20);
  EXPECT_EQ(f.groups->blocks[1].name, "right");
  EXPECT_EQ(f.groups->blocks[2].type, "SHELL4");
  EXPECT_EQ(f.quads, groups->other_quads);
  ASSERT_EQ(f.groups->side_sets.size(), 1u);
  EXPECT_EQ(f.groups->side_sets[0].name, "inlet");
  EXPECT_EQ(f.groups->side_sets[0].elements, (std::vector<long long>{1, 2, 3}));
  EXPECT_EQ(f.groups->side_sets[0].sides, (std::vector<int>{5, 6, 1}));
  EXPECT_TRUE(f.fixed.empty());  // no node set named `fixed`
  mesh::mark_fixed_nodes(f, "wall");
  EXPECT_EQ(std::count(f.fixed.begin(), f.fixed.end(), 1), 3);
  const std::string m = expect_input_error([&] { mesh::mark_fixed_nodes(f, "nope"); }, (dir / "in.exo").string(), Place::kFile);
  EXPECT_NE(m.find("wall"), std::string::npos) << m;

  // Moving points (as optimize does) keeps every block and set; the shell follows its nodes.
  mesh::HexMesh moved = mesh::take_hex_mesh(std::move(f));
  moved.points(0, 1) += 0.25;
  mesh::write_mesh(dir / "out.exo", moved);
  const mesh::MeshFile g = mesh::read_mesh_file(dir / "out.exo");
  EXPECT_EQ(g.points(0, 1), moved.points(0, 1));
  ASSERT_EQ(g.groups->blocks.size(), 3u);
  EXPECT_EQ(g.groups->blocks[0].name, "left");
  EXPECT_EQ(g.groups->node_sets.size(), 2u);  // wall, and the `fixed` flags marked from it
  EXPECT_EQ(g.groups->side_sets[0].elements, (std::vector<long long>{1, 2, 3}));
  EXPECT_EQ(g.quads, groups->other_quads);
  EXPECT_EQ(g.hexes, moved.cells);
}

TEST(Exodus, ReadsWhatMeshioWritesAndMeshioReadsWhatHexshapeWrites) {
  REQUIRE_MESHIO();
  ScratchDir dir;
  ASSERT_EQ(run_python(dir, "writer", kMeshioWriter), 0) << read_text(dir / "writer.out");
  mesh::MeshFile f = mesh::read_mesh_file(dir / "meshio.exo");
  EXPECT_EQ(f.points.cols(), 12);
  EXPECT_EQ(f.hexes.size(), 2u);
  EXPECT_EQ(f.quads.size(), 1u);
  EXPECT_DOUBLE_EQ(f.points(2, 5), 1.2);
  ASSERT_EQ(f.groups->blocks.size(), 3u);
  ASSERT_EQ(f.groups->node_sets.size(), 2u);
  ASSERT_EQ(f.fixed.size(), 12u);  // from the node set `fixed`
  EXPECT_EQ(std::count(f.fixed.begin(), f.fixed.end(), 1), 4);
  EXPECT_EQ(f.fixed[0], 1);
  EXPECT_EQ(f.fixed[8], 0);

  mesh::HexMesh m = mesh::take_hex_mesh(std::move(f));
  m.points(0, 5) = 1.5;
  mesh::write_mesh(dir / "hexshape.exo", m);
  ASSERT_EQ(run_python(dir, "reader", R"(
import meshio, numpy as np
m = meshio.read("hexshape.exo")
assert [c.type for c in m.cells] == ["hexahedron", "hexahedron", "quad"], [c.type for c in m.cells]
assert m.points.shape == (12, 3) and m.points[5][0] == 1.5, m.points
o = meshio.read("meshio.exo")
for a, b in zip(m.cells, o.cells): assert (a.data == b.data).all()
assert sorted(m.point_sets) == ["fixed", "top"], m.point_sets
assert list(m.point_sets["top"]) == [8, 9, 10, 11]
)"), 0) << read_text(dir / "reader.out");
}

TEST(Exodus, PlanarQuadFilesStayPlanar) {
  REQUIRE_MESHIO();
  ScratchDir dir;
  ASSERT_EQ(run_python(dir, "writer", R"(
import meshio, numpy as np
pts = np.array([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1]], float)
meshio.write("plane.exo", meshio.Mesh(pts, [("quad", np.array([[0, 1, 4, 3], [1, 2, 5, 4]]))]))
)"), 0) << read_text(dir / "writer.out");
  mesh::MeshFile f = mesh::read_mesh_file(dir / "plane.exo");
  EXPECT_EQ(f.groups->num_dim, 2);
  EXPECT_EQ(f.quads.size(), 2u);
  EXPECT_EQ(f.points.row(2).cwiseAbs().maxCoeff(), 0.0);
  mesh::write_mesh(dir / "out.exo", mesh::take_quad_mesh(std::move(f)));
  EXPECT_EQ(mesh::read_mesh_file(dir / "out.exo").groups->num_dim, 2);
}

TEST(Exodus, OtherBlocksAreRefusedNamingTheBlock) {
  REQUIRE_MESHIO();
  ScratchDir dir;
  ASSERT_EQ(run_python(dir, "writer", R"(
import meshio, numpy as np
pts = np.random.default_rng(1).random((27, 3))
meshio.write("tet.exo", meshio.Mesh(pts, [("hexahedron", np.array([list(range(8))])), ("tetra", np.array([[8, 9, 10, 11]]))]))
meshio.write("hex20.exo", meshio.Mesh(pts, [("hexahedron20", np.array([list(range(20))]))]))
)"), 0) << read_text(dir / "writer.out");
  for (const auto& [name, type] : {std::pair{"tet.exo", "TETRA"}, std::pair{"hex20.exo", "HEX"}}) {
    const std::string path = (dir / name).string();
    const std::string m = expect_input_error([&] { mesh::read_mesh_file(path); }, path, Place::kFile);
    EXPECT_NE(m.find("element block"), std::string::npos) << m;
    EXPECT_NE(m.find(type), std::string::npos) << m;
  }
}

TEST(Exodus, BadFilesAreOneLineNamingTheFile) {
  ScratchDir dir;
  write_text(dir / "text.exo", "not a netCDF file\n");
  write_text(dir / "empty.e", "");
  for (const char* name : {"text.exo", "empty.e", "missing.g"}) {
    const std::string path = (dir / name).string();
    expect_input_error([&] { mesh::read_mesh_file(path); }, path, Place::kFile);
  }
  const std::string out = (dir / "no-such-folder" / "x.exo").string();
  expect_input_error([&] { mesh::write_mesh(out, mesh::structured_box(1, 1, 1)); }, out, Place::kFile);
  // A failed write leaves nothing behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 2);
}

}  // namespace
}  // namespace hexshape::testing
