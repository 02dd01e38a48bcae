#pragma once
// A mesh of one cell kind: hexahedra (8 corners, VTK order: 0-3 bottom, 4-7 top) or
// quadrilaterals (4 corners, counter-clockwise). Points are 3D for both; quads may lie in any
// plane or on a curved surface.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace hexshape::mesh {

struct MeshGroups;  // mesh/mesh_groups.hpp

template <int K>
struct CellMesh {
  static constexpr int corners = K;
  using Cell = std::array<int, K>;

  Eigen::Matrix3Xd points;
  std::vector<Cell> cells;
  // Empty, or one flag per point: 1 = the point must not move (the VTK point scalar `fixed`).
  std::vector<std::uint8_t> fixed;
  // Blocks and sets of an Exodus or gmsh file, for writing them back; null for other formats.
  std::shared_ptr<const MeshGroups> groups = nullptr;

  int num_points() const { return static_cast<int>(points.cols()); }
  int num_cells() const { return static_cast<int>(cells.size()); }
  bool has_fixed() const { return !fixed.empty(); }
};

// Nodes referenced by at least one cell (files may carry unused points).
template <int K>
int count_used_nodes(const CellMesh<K>& mesh) {
  std::vector<std::uint8_t> used(mesh.num_points(), 0);
  for (const auto& cell : mesh.cells)
    for (int v : cell) used[v] = 1;
  int count = 0;
  for (auto u : used) count += u;
  return count;
}

using HexMesh = CellMesh<8>;
using QuadMesh = CellMesh<4>;

}  // namespace hexshape::mesh
