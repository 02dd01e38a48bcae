// mesh_node_colours (node_colouring.hpp) is the greedy colouring in the order of the hashed node
// ids, however it gets there (it sweeps in node order, each node once its earlier neighbours
// have their colours): written out here the plain way, nodes sorted by key, each taking the
// smallest colour none of its neighbours coloured before it has.
#include "optimizers/node_colouring.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <set>

namespace hexshape::testing {
namespace {

// SplitMix64's finalizer, the key of node_colouring.cpp.
std::uint64_t key_of(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

template <int K>
std::vector<int> greedy_in_key_order(const mesh::CellMesh<K>& m) {
  const int n = m.num_points();
  std::vector<std::set<int>> neighbours(n);
  std::vector<bool> used(n, false);
  for (const auto& cell : m.cells)
    for (int a : cell) {
      used[a] = true;
      for (int b : cell)
        if (a != b) neighbours[a].insert(b);
    }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [](int a, int b) { return key_of(a) < key_of(b); });
  std::vector<int> colour(n, -1);
  for (int v : order) {
    if (!used[v]) continue;
    std::set<int> taken;
    for (int u : neighbours[v])
      if (colour[u] >= 0) taken.insert(colour[u]);
    int c = 0;
    while (taken.count(c)) ++c;
    colour[v] = c;
  }
  return colour;
}

TEST(NodeColouringOrder, IsTheGreedyColouringInKeyOrder) {
  const mesh::HexMesh hexes = perturbed_box(9, 0.3, 2);
  const optimizers::NodeColours h = optimizers::mesh_node_colours<8>(hexes.cells, hexes.num_points(), nullptr);
  const std::vector<int> expected = greedy_in_key_order(hexes);
  EXPECT_EQ(h.colour, expected);
  EXPECT_EQ(h.count, *std::max_element(expected.begin(), expected.end()) + 1);
  mesh::QuadMesh quads = mesh::structured_rectangle(11, 8);
  // A node in no cell stays uncoloured.
  quads.points.conservativeResize(3, quads.points.cols() + 1);
  quads.points.col(quads.points.cols() - 1).setZero();
  const optimizers::NodeColours q = optimizers::mesh_node_colours<4>(quads.cells, quads.num_points(), nullptr);
  EXPECT_EQ(q.colour, greedy_in_key_order(quads));
  EXPECT_EQ(q.colour.back(), -1);
}

}  // namespace
}  // namespace hexshape::testing
