// The CLI on Exodus and gmsh files: optimize keeps blocks and sets and leaves the nodes of
// --fixed-nodeset where they were; convert and quality take the option too.
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/mesh_groups.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace hexshape::testing {
namespace {

// A 4x4x4 box with interior nodes jiggled, one hex block, node sets `wall` (one interior node) and
// `fixed` (none).
mesh::HexMesh jiggled_box_with_sets() {
  mesh::HexMesh m = mesh::structured_box(4, 4, 4, Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 4, 4));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.15, 0.15);
  for (int i = 0; i < m.num_points(); ++i) {
    const Eigen::Vector3d p = m.points.col(i);
    if ((p.array() > 0).all() && (p.array() < 4).all()) m.points.col(i) += Eigen::Vector3d(d(rng), d(rng), d(rng));
  }
  auto g = std::make_shared<mesh::MeshGroups>();
  g->format = "exodus";
  g->num_points = static_cast<std::size_t>(m.num_points());
  g->blocks = {{7, "solid", "HEX8", 8, 0, m.cells.size(), {}}};
  g->node_sets = {{3, "wall", {31}}};
  m.groups = g;
  return m;
}

TEST(FormatCli, OptimizeKeepsBlocksAndTheFixedNodeSet) {
  ScratchDir dir;
  const mesh::HexMesh in = jiggled_box_with_sets();
  mesh::write_mesh(dir / "in.exo", in);
  for (const char* out : {"out.exo", "out.msh"}) {
    const RunResult r = run_hexshape({"optimize", (dir / "in.exo").string(), (dir / out).string(), "--quiet",
                                      "--max-iterations", "5", "--converge", "--fixed-nodeset", "wall"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const mesh::MeshFile f = mesh::read_mesh_file(dir / out);
    EXPECT_EQ(f.hexes, in.cells);
    EXPECT_EQ(f.points.col(31), in.points.col(31)) << out;  // the node set `wall` stayed
    EXPECT_GT((f.points - in.points).cwiseAbs().maxCoeff(), 1e-6) << out;  // others moved
    ASSERT_TRUE(f.groups);
    EXPECT_EQ(f.groups->blocks.at(0).name, "solid");
    // Exodus keeps the node set; gmsh has no node sets: the block became physical volume "solid".
    EXPECT_TRUE(f.groups->node_set(std::string(out) == "out.exo" ? "wall" : "solid")) << out;
  }
  const RunResult unknown = run_hexshape({"quality", (dir / "in.exo").string(), "--fixed-nodeset", "nope"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find((dir / "in.exo").string() + ": no node set named 'nope' (node sets: wall)"),
            std::string::npos)
      << unknown.err;
  EXPECT_EQ(std::count(unknown.err.begin(), unknown.err.end(), '\n'), 1) << unknown.err;
}

TEST(FormatCli, ConvertMarksTheNodeSetFixed) {
  ScratchDir dir;
  mesh::write_mesh(dir / "in.exo", jiggled_box_with_sets());
  const RunResult r = run_hexshape({"convert", (dir / "in.exo").string(), (dir / "out.vtk").string(), "--quiet",
                                    "--fixed-nodeset", "wall"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const mesh::MeshFile f = mesh::read_mesh_file(dir / "out.vtk");
  ASSERT_EQ(f.fixed.size(), static_cast<std::size_t>(f.points.cols()));
  EXPECT_EQ(std::count(f.fixed.begin(), f.fixed.end(), 1), 1);
  EXPECT_EQ(f.fixed[31], 1);
}

}  // namespace
}  // namespace hexshape::testing
