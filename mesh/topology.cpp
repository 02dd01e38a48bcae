#include "mesh/topology.hpp"

#include "mesh/element_geometry.hpp"
#include "mesh/node_incidence.hpp"

#include <algorithm>
#include <array>

namespace hexshape::mesh {
namespace {

template <int K>
struct Local;
template <>
struct Local<8> {
  static constexpr int kFaces = 6;
  static constexpr auto& faces = kHexFaces;
  static constexpr auto& edges = kHexEdges;
};
template <>
struct Local<4> {
  static constexpr int kFaces = 4;
  static constexpr int faces[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  static constexpr auto& edges = kQuadEdges;
};

// Fills a CSR structure from the (key, value) pairs that `emit(cell, out)` passes to `out`.
template <class Value, class Emit>
void build_csr(int num_keys, int num_cells, Emit emit, std::vector<int>& offsets,
               std::vector<Value>& values) {
  offsets.assign(num_keys + 1, 0);
  for (int c = 0; c < num_cells; ++c) emit(c, [&](int key, const Value&) { ++offsets[key + 1]; });
  for (int v = 0; v < num_keys; ++v) offsets[v + 1] += offsets[v];
  values.resize(offsets[num_keys]);
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (int c = 0; c < num_cells; ++c) emit(c, [&](int key, const Value& value) { values[fill[key]++] = value; });
}

}  // namespace

template <int K>
Topology<K> build_topology(const CellMesh<K>& mesh) {
  using L = Local<K>;
  constexpr int F = Topology<K>::kFaceSize;
  Topology<K> t;
  const int n = mesh.num_points();
  const int m = mesh.num_cells();

  // node -> (cell, corner), each node's list sorted by cell.
  NodeIncidence incidence = node_incidence<K>(mesh.cells, n);
  t.node_offsets = std::move(incidence.offsets);
  t.node_cells = std::move(incidence.cells);
  t.node_corners = std::move(incidence.corners);

  // Edge neighbours: the nodes at the corners joined by a cell edge to a corner of v, over v's
  // (cell, corner) incidences, sorted and deduplicated per node (from the incidence lists, so no
  // list of both directions of every cell edge, 24 ints per hex, is made).
  constexpr int D = K == 8 ? 3 : 2;  // edges at a corner
  std::array<std::array<int, D>, K> adjacent{};
  {
    std::array<int, K> count{};
    for (const auto& e : L::edges) {
      adjacent[e[0]][count[e[0]]++] = e[1];
      adjacent[e[1]][count[e[1]]++] = e[0];
    }
  }
  t.edge_offsets.assign(n + 1, 0);
  {
    std::vector<int> around;
    for (int v = 0; v < n; ++v) {
      around.clear();
      for (int e = t.node_offsets[v]; e < t.node_offsets[v + 1]; ++e)
        for (const int k : adjacent[t.node_corners[e]]) around.push_back(mesh.cells[t.node_cells[e]][k]);
      std::sort(around.begin(), around.end());
      for (std::size_t i = 0; i < around.size(); ++i)
        if (i == 0 || around[i] != around[i - 1]) t.edge_neighbors.push_back(around[i]);
      t.edge_offsets[v + 1] = static_cast<int>(t.edge_neighbors.size());
    }
    t.edge_neighbors.shrink_to_fit();
  }

  // Boundary faces: bucket every face by its smallest node, then a face is on the boundary when
  // no other face in its bucket has the same node set. Buckets are compared after sorting an
  // index, so a node shared by very many cells costs b log b, not b^2; faces come out in
  // bucket (then cell) order all the same.
  struct FaceRef {
    std::array<int, F> sorted;
    int cell;
    int local;
  };
  std::vector<int> bucket_offsets;
  std::vector<FaceRef> faces;
  build_csr<FaceRef>(
      n, m,
      [&](int c, auto&& out) {
        for (int f = 0; f < L::kFaces; ++f) {
          FaceRef ref{{}, c, f};
          for (int i = 0; i < F; ++i) ref.sorted[i] = mesh.cells[c][L::faces[f][i]];
          std::sort(ref.sorted.begin(), ref.sorted.end());
          out(ref.sorted[0], ref);
        }
      },
      bucket_offsets, faces);
  t.boundary_node.assign(n, 0);
  std::vector<int> order;
  std::vector<std::uint8_t> single(faces.size(), 0);
  for (int v = 0; v < n; ++v) {
    const int begin = bucket_offsets[v], end = bucket_offsets[v + 1];
    order.resize(end - begin);
    for (int i = begin; i < end; ++i) order[i - begin] = i;
    std::sort(order.begin(), order.end(), [&](int a, int b) { return faces[a].sorted < faces[b].sorted; });
    for (std::size_t r = 0; r < order.size();) {
      std::size_t run = r + 1;
      while (run < order.size() && faces[order[run]].sorted == faces[order[r]].sorted) ++run;
      if (run == r + 1) single[order[r]] = 1;
      r = run;
    }
    for (int i = begin; i < end; ++i) {
      if (!single[i]) continue;
      typename Topology<K>::Face face;
      for (int q = 0; q < F; ++q) face[q] = mesh.cells[faces[i].cell][L::faces[faces[i].local][q]];
      t.boundary_faces.push_back(face);
      for (int node : face) t.boundary_node[node] = 1;
    }
  }
  return t;
}

template <int K>
FreeNodes free_nodes(const CellMesh<K>& mesh, const Topology<K>& topology) {
  FreeNodes free;
  const int n = mesh.num_points();
  free.index.assign(n, -1);
  for (int v = 0; v < n; ++v) {
    const bool used = topology.node_offsets[v + 1] > topology.node_offsets[v];
    const bool fixed = mesh.has_fixed() && mesh.fixed[v] != 0;
    if (used && !fixed && !topology.boundary_node[v]) {
      free.index[v] = free.size();
      free.nodes.push_back(v);
    }
  }
  return free;
}

template Topology<8> build_topology(const CellMesh<8>&);
template Topology<4> build_topology(const CellMesh<4>&);
template FreeNodes free_nodes(const CellMesh<8>&, const Topology<8>&);
template FreeNodes free_nodes(const CellMesh<4>&, const Topology<4>&);

}  // namespace hexshape::mesh
