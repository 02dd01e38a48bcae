// Culling as a pure function (optimizers/culling.hpp): on a 5^3 unit box with one interior node
// moved, the bad elements are the 8 around it, the free nodes the 8 interior nodes of those, and
// E the 27 elements touching them; without culling every interior node and every element.
#include "optimizers/culling.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace hexshape::testing {
namespace {

TEST(Culling, BadElementsTheirFreeNodesAndEveryElementTouchingThem) {
  mesh::HexMesh m = mesh::structured_box(5, 5, 5);
  int moved = -1;
  for (int v = 0; v < m.num_points(); ++v)
    if ((m.points.col(v) - Eigen::Vector3d(0.2, 0.2, 0.2)).norm() < 1e-12) moved = v;
  ASSERT_GE(moved, 0);
  m.points.col(moved) += Eigen::Vector3d(0.03, 0.02, 0.01);
  const auto topology = mesh::build_topology(m);
  const auto q = metrics::cell_qualities(m);
  optimizers::ProblemOptions o;
  o.p = 1.0 + 1e-9;

  const optimizers::ActiveSet set = optimizers::cull(m, topology, q, o);
  ASSERT_EQ(set.free.size(), 8);
  for (int v : set.free.nodes) {
    if (v == moved) continue;
    for (int d = 0; d < 3; ++d) {
      const double c = m.points(d, v);  // the interior nodes of [0, 0.6]^3: coordinates 0.2 or 0.4
      EXPECT_TRUE(std::abs(c - 0.2) < 1e-12 || std::abs(c - 0.4) < 1e-12) << "node " << v;
    }
  }
  EXPECT_GE(set.free.index[moved], 0);
  EXPECT_EQ(set.active_cells.size(), 27u);
  for (int c : set.active_cells) {
    bool touches = false;
    for (int v : m.cells[c]) touches |= set.free.index[v] >= 0;
    EXPECT_TRUE(touches) << c;
  }
  EXPECT_TRUE(std::is_sorted(set.active_cells.begin(), set.active_cells.end()));
  // The Problem moves exactly these.
  EXPECT_EQ(optimizers::make_problem(m, "condition", o)->num_free_nodes(), 8);

  o.cull = false;
  const optimizers::ActiveSet all = optimizers::cull(m, topology, q, o);
  EXPECT_EQ(all.free.size(), 4 * 4 * 4);
  EXPECT_EQ(all.active_cells.size(), 125u);
}

}  // namespace
}  // namespace hexshape::testing
