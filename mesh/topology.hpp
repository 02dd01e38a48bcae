#pragma once
// Mesh connectivity that every stage needs: which cells touch a node (CSR, with the local corner
// index), which nodes are joined by an edge (CSR), the boundary faces (faces used by exactly one
// cell: quads of a hex mesh, edges of a quad mesh) and the boundary nodes on them.
#include "mesh/cell_mesh.hpp"

#include <cstdint>
#include <vector>

namespace hexshape::mesh {

template <int K>
struct Topology {
  static constexpr int kFaceSize = K == 8 ? 4 : 2;
  using Face = std::array<int, kFaceSize>;

  // node -> (cell, local corner): entries node_offsets[v] .. node_offsets[v+1]-1.
  std::vector<int> node_offsets;
  std::vector<int> node_cells;
  std::vector<std::uint8_t> node_corners;
  // node -> neighbouring nodes along cell edges, sorted, without duplicates.
  std::vector<int> edge_offsets;
  std::vector<int> edge_neighbors;
  // Faces used by one cell, with the orientation of that cell (outward for an untangled hex).
  std::vector<Face> boundary_faces;
  // 1 for nodes on a boundary face.
  std::vector<std::uint8_t> boundary_node;

  int cells_of(int node, const int*& begin) const {
    begin = node_cells.data() + node_offsets[node];
    return node_offsets[node + 1] - node_offsets[node];
  }
};

template <int K>
Topology<K> build_topology(const CellMesh<K>& mesh);

using HexTopology = Topology<8>;
using QuadTopology = Topology<4>;

// Which nodes move: a node is free when some cell uses it, it is not on the boundary (moving
// it would change the domain) and it is not flagged in mesh.fixed.
struct FreeNodes {
  std::vector<int> nodes;  // free node ids, increasing
  std::vector<int> index;  // per mesh node: position in `nodes`, or -1 when the node is fixed
  int size() const { return static_cast<int>(nodes.size()); }
};

template <int K>
FreeNodes free_nodes(const CellMesh<K>& mesh, const Topology<K>& topology);

}  // namespace hexshape::mesh
