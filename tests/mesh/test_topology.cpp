// Topology: node->cell and edge CSR, boundary faces and nodes, free nodes, on structured boxes
// and rectangles (whose counts follow from the grid) and on small hand-made meshes.
#include "mesh/element_geometry.hpp"
#include "mesh/generators.hpp"
#include "mesh/topology.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <set>

namespace hexshape::testing {
namespace {

struct Grid {
  int nx, ny, nz;
};
constexpr Grid kBoxes[] = {{1, 1, 1}, {2, 3, 4}, {5, 1, 2}, {4, 4, 4}};

// node (i, j, k) of a box generated with these counts.
std::array<int, 3> grid_position(const Grid& g, int id) {
  return {id % (g.nx + 1), (id / (g.nx + 1)) % (g.ny + 1), id / ((g.nx + 1) * (g.ny + 1))};
}

template <int K>
void expect_node_csr_consistent(const mesh::CellMesh<K>& m, const mesh::Topology<K>& t) {
  ASSERT_EQ(t.node_offsets.size(), static_cast<std::size_t>(m.num_points() + 1));
  EXPECT_EQ(t.node_offsets.front(), 0);
  EXPECT_EQ(t.node_offsets.back(), K * m.num_cells());
  ASSERT_EQ(t.node_cells.size(), static_cast<std::size_t>(K * m.num_cells()));
  ASSERT_EQ(t.node_corners.size(), t.node_cells.size());
  for (int v = 0; v < m.num_points(); ++v) {
    ASSERT_LE(t.node_offsets[v], t.node_offsets[v + 1]);
    const int* begin = nullptr;
    const int count = t.cells_of(v, begin);
    EXPECT_EQ(count, t.node_offsets[v + 1] - t.node_offsets[v]);
    for (int i = t.node_offsets[v]; i < t.node_offsets[v + 1]; ++i) {
      EXPECT_EQ(m.cells[t.node_cells[i]][t.node_corners[i]], v);
      if (i > t.node_offsets[v]) {
        EXPECT_LT(t.node_cells[i - 1], t.node_cells[i]) << "sorted by cell";
      }
    }
  }
  // Every (cell, corner) pair appears exactly once.
  std::vector<int> seen(K * m.num_cells(), 0);
  for (std::size_t i = 0; i < t.node_cells.size(); ++i) ++seen[K * t.node_cells[i] + t.node_corners[i]];
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
}

template <int K>
void expect_edge_csr_symmetric(const mesh::CellMesh<K>& m, const mesh::Topology<K>& t) {
  ASSERT_EQ(t.edge_offsets.size(), static_cast<std::size_t>(m.num_points() + 1));
  EXPECT_EQ(t.edge_offsets.front(), 0);
  EXPECT_EQ(static_cast<std::size_t>(t.edge_offsets.back()), t.edge_neighbors.size());
  auto neighbours = [&](int v) {
    return std::vector<int>(t.edge_neighbors.begin() + t.edge_offsets[v], t.edge_neighbors.begin() + t.edge_offsets[v + 1]);
  };
  for (int v = 0; v < m.num_points(); ++v) {
    const auto nb = neighbours(v);
    EXPECT_TRUE(std::is_sorted(nb.begin(), nb.end()));
    EXPECT_EQ(std::adjacent_find(nb.begin(), nb.end()), nb.end()) << "duplicates at node " << v;
    for (int w : nb) {
      EXPECT_NE(w, v);
      const auto back = neighbours(w);
      EXPECT_TRUE(std::binary_search(back.begin(), back.end(), v)) << v << " -> " << w << " is one-way";
    }
  }
}

TEST(Topology, StructuredBoxCounts) {
  for (const Grid& g : kBoxes) {
    SCOPED_TRACE(::testing::Message() << g.nx << "x" << g.ny << "x" << g.nz);
    const mesh::HexMesh m = mesh::structured_box(g.nx, g.ny, g.nz);
    const mesh::HexTopology t = mesh::build_topology(m);
    EXPECT_EQ(t.boundary_faces.size(), static_cast<std::size_t>(2 * (g.nx * g.ny + g.ny * g.nz + g.nx * g.nz)));
    const int interior = (g.nx - 1) * (g.ny - 1) * (g.nz - 1);
    const int boundary = std::count(t.boundary_node.begin(), t.boundary_node.end(), 1);
    EXPECT_EQ(boundary, m.num_points() - interior);
    const mesh::FreeNodes free = mesh::free_nodes(m, t);
    EXPECT_EQ(free.size(), interior);
    expect_node_csr_consistent(m, t);
    expect_edge_csr_symmetric(m, t);
  }
}

TEST(Topology, StructuredBoxBoundaryNodesAreOnTheBoxFaces) {
  const Grid g{3, 2, 4};
  const mesh::HexMesh m = mesh::structured_box(g.nx, g.ny, g.nz);
  const mesh::HexTopology t = mesh::build_topology(m);
  for (int v = 0; v < m.num_points(); ++v) {
    const auto [i, j, k] = grid_position(g, v);
    const bool on_face = i == 0 || j == 0 || k == 0 || i == g.nx || j == g.ny || k == g.nz;
    EXPECT_EQ(t.boundary_node[v] != 0, on_face) << "node " << v;
  }
}

// A node's edge neighbours in a box are the grid nodes one step away along one axis: 3 at a
// box corner, up to 6 inside.
TEST(Topology, StructuredBoxEdgeNeighbours) {
  const Grid g{3, 4, 2};
  const mesh::HexMesh m = mesh::structured_box(g.nx, g.ny, g.nz);
  const mesh::HexTopology t = mesh::build_topology(m);
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int v = 0; v < m.num_points(); ++v) {
    const auto p = grid_position(g, v);
    std::set<int> expected;
    for (int axis = 0; axis < 3; ++axis)
      for (int step : {-1, 1}) {
        auto q = p;
        q[axis] += step;
        if (q[axis] < 0 || q[axis] > n[axis]) continue;
        expected.insert(q[0] + (g.nx + 1) * (q[1] + (g.ny + 1) * q[2]));
      }
    const std::set<int> actual(t.edge_neighbors.begin() + t.edge_offsets[v], t.edge_neighbors.begin() + t.edge_offsets[v + 1]);
    EXPECT_EQ(actual, expected) << "node " << v;
  }
  EXPECT_EQ(t.edge_offsets[1] - t.edge_offsets[0], 3);
}

// The edge lists are, per node, the other ends of the cell edges at it, increasing and without
// repeats, on any numbering: compared with that list made the plain way (both directions of
// every cell edge) on renumbered meshes, one of them with a collapsed edge (a node twice in a
// cell, its own neighbour then).
template <int K, std::size_t E>
void expect_edge_lists_of_the_cell_edges(const mesh::CellMesh<K>& m, const int (&edges)[E][2]) {
  const mesh::Topology<K> t = mesh::build_topology(m);
  std::vector<std::vector<int>> expected(m.num_points());
  for (const auto& cell : m.cells)
    for (const auto& e : edges) {
      expected[cell[e[0]]].push_back(cell[e[1]]);
      expected[cell[e[1]]].push_back(cell[e[0]]);
    }
  for (int v = 0; v < m.num_points(); ++v) {
    std::sort(expected[v].begin(), expected[v].end());
    expected[v].erase(std::unique(expected[v].begin(), expected[v].end()), expected[v].end());
    const std::vector<int> actual(t.edge_neighbors.begin() + t.edge_offsets[v], t.edge_neighbors.begin() + t.edge_offsets[v + 1]);
    ASSERT_EQ(actual, expected[v]) << "node " << v;
  }
}

template <int K>
mesh::CellMesh<K> renumbered(mesh::CellMesh<K> m) {
  std::vector<int> id(m.num_points());
  for (int v = 0; v < m.num_points(); ++v) id[v] = static_cast<int>((7919L * v + 13) % m.num_points());
  for (auto& cell : m.cells)
    for (int& v : cell) v = id[v];
  return m;
}

TEST(Topology, EdgeListsAreTheCellEdgesOnAnyNumbering) {
  expect_edge_lists_of_the_cell_edges(renumbered(mesh::structured_box(4, 3, 5)), mesh::kHexEdges);
  mesh::QuadMesh quads = renumbered(mesh::structured_rectangle(5, 4));
  quads.cells[3][1] = quads.cells[3][0];  // a collapsed edge
  expect_edge_lists_of_the_cell_edges(quads, mesh::kQuadEdges);
}

// Boundary faces keep their cell's orientation, which is outward for an untangled hex: the
// normal of each face points away from the centre of the cell it belongs to.
TEST(Topology, BoundaryFacesPointOutward) {
  const mesh::HexMesh m = mesh::structured_box(3, 2, 2, Eigen::Vector3d(-1, 0, 2), Eigen::Vector3d(2, 5, 3));
  const mesh::HexTopology t = mesh::build_topology(m);
  const Eigen::Vector3d centre(0.5, 2.5, 2.5);
  for (const auto& f : t.boundary_faces) {
    Eigen::Matrix<double, 3, 4> x;
    for (int q = 0; q < 4; ++q) x.col(q) = m.points.col(f[q]);
    const Eigen::Vector3d normal = mesh::quad_normal(x);
    const Eigen::Vector3d middle = x.rowwise().mean();
    EXPECT_GT(normal.dot(middle - centre), 0.0);
  }
}

TEST(Topology, StructuredRectangle) {
  for (const auto& [nx, ny] : {std::pair{1, 1}, std::pair{4, 3}, std::pair{7, 2}}) {
    SCOPED_TRACE(::testing::Message() << nx << "x" << ny);
    const mesh::QuadMesh m = mesh::structured_rectangle(nx, ny, Eigen::Vector2d(0, 0), Eigen::Vector2d(nx, ny));
    const mesh::QuadTopology t = mesh::build_topology(m);
    EXPECT_EQ(t.boundary_faces.size(), static_cast<std::size_t>(2 * (nx + ny)));
    EXPECT_EQ(std::count(t.boundary_node.begin(), t.boundary_node.end(), 1), 2 * (nx + ny));
    EXPECT_EQ(mesh::free_nodes(m, t).size(), (nx - 1) * (ny - 1));
    expect_node_csr_consistent(m, t);
    expect_edge_csr_symmetric(m, t);
    // Counter-clockwise quads: the boundary edge (a, b) has its outward normal at (d_y, -d_x).
    const Eigen::Vector3d centre(0.5 * nx, 0.5 * ny, 0);
    for (const auto& e : t.boundary_faces) {
      const Eigen::Vector3d d = m.points.col(e[1]) - m.points.col(e[0]);
      const Eigen::Vector3d middle = 0.5 * (m.points.col(e[0]) + m.points.col(e[1]));
      EXPECT_GT(Eigen::Vector3d(d.y(), -d.x(), 0).dot(middle - centre), 0.0);
    }
  }
}

TEST(Topology, FixedFlagRemovesInteriorNodesFromTheFreeSet) {
  mesh::HexMesh m = mesh::structured_box(4, 4, 4);
  const mesh::HexTopology t = mesh::build_topology(m);
  const mesh::FreeNodes all = mesh::free_nodes(m, t);
  ASSERT_EQ(all.size(), 27);
  m.fixed.assign(m.num_points(), 0);
  std::vector<int> fixed_interior;
  for (int i = 0; i < all.size(); i += 4) fixed_interior.push_back(all.nodes[i]);
  for (int v : fixed_interior) m.fixed[v] = 1;
  m.fixed[0] = 1;  // a boundary node: fixed twice over
  const mesh::FreeNodes free = mesh::free_nodes(m, t);
  EXPECT_EQ(free.size(), all.size() - static_cast<int>(fixed_interior.size()));
  ASSERT_EQ(free.index.size(), static_cast<std::size_t>(m.num_points()));
  for (int v : fixed_interior) EXPECT_EQ(free.index[v], -1);
  EXPECT_TRUE(std::is_sorted(free.nodes.begin(), free.nodes.end()));
  for (int i = 0; i < free.size(); ++i) EXPECT_EQ(free.index[free.nodes[i]], i);
  int indexed = 0;
  for (int idx : free.index) indexed += idx >= 0;
  EXPECT_EQ(indexed, free.size());
}

// Points no cell uses are neither boundary nor free, and a face shared by two hexes is interior.
TEST(Topology, UnusedPointsAndSharedFaces) {
  mesh::HexMesh m = mesh::structured_box(2, 1, 1);
  m.points.conservativeResize(3, m.num_points() + 1);
  m.points.col(m.num_points() - 1) = Eigen::Vector3d(9, 9, 9);
  const mesh::HexTopology t = mesh::build_topology(m);
  EXPECT_EQ(t.boundary_faces.size(), 10u);
  const int unused = m.num_points() - 1;
  EXPECT_EQ(t.boundary_node[unused], 0);
  EXPECT_EQ(t.node_offsets[unused + 1] - t.node_offsets[unused], 0);
  EXPECT_EQ(mesh::free_nodes(m, t).index[unused], -1);
  EXPECT_EQ(mesh::count_used_nodes(m), m.num_points() - 1);
}

// Many cells around one node (a hostile file can do this): every face is found in time that
// grows like n log n, not n^2 (60000 faces share the smallest node here).
TEST(Topology, NodeSharedByManyCellsStaysFast) {
  const int n = 20000;
  mesh::HexMesh m;
  m.points.setZero(3, 1 + 7 * n);
  for (int c = 0; c < n; ++c) m.cells.push_back({0, 1 + 7 * c, 2 + 7 * c, 3 + 7 * c, 4 + 7 * c, 5 + 7 * c, 6 + 7 * c, 7 + 7 * c});
  const auto start = std::chrono::steady_clock::now();
  const mesh::HexTopology t = mesh::build_topology(m);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  EXPECT_EQ(t.boundary_faces.size(), static_cast<std::size_t>(6 * n));
  EXPECT_EQ(t.node_offsets[1] - t.node_offsets[0], n);
}

TEST(Topology, EmptyMesh) {
  mesh::HexMesh m;
  m.points.resize(3, 2);
  m.points.setZero();
  const mesh::HexTopology t = mesh::build_topology(m);
  EXPECT_TRUE(t.boundary_faces.empty());
  EXPECT_EQ(t.node_offsets, std::vector<int>(3, 0));
  EXPECT_EQ(mesh::free_nodes(m, t).size(), 0);
}

}  // namespace
}  // namespace hexshape::testing
