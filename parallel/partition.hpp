#pragma once
// Splitting a mesh for distributed optimization: METIS k-way partitioning of the cells' dual graph
// (cells joined by a shared face), and each part's piece: its own cells, one layer of ghost cells
// (cells of other parts sharing a node with one of its own), local numbering, and which part owns
// each node. A node is owned by the lowest part among the cells around it; one ghost layer is
// exactly what a part needs to evaluate the objective's gradient at every node it owns.
//
// The halo of a piece lists, for each other part, the local nodes whose positions it receives
// from that part after each step (the nodes it holds but does not own) and those it sends (the
// nodes it owns that the other part holds), both in increasing global node id so that sender and
// receiver agree on the order without exchanging ids.
#include "mesh/cell_mesh.hpp"

#include <vector>

namespace hexshape::parallel {

struct Partition {
  int parts = 1;
  std::vector<int> cell_part;  // part of each cell, in [0, parts)
  int cut_faces = 0;           // faces between cells of different parts
};

// Throws InputError when parts < 1 or parts > cells. Deterministic: METIS with a fixed seed.
template <int K>
Partition partition_cells(const mesh::CellMesh<K>& mesh, int parts);

template <int K>
struct Piece {
  int part = 0;
  mesh::CellMesh<K> mesh;        // local numbering: own cells first, then the ghost cells
  int own_cells = 0;
  std::vector<int> global_node;  // local node -> mesh node, increasing
  std::vector<int> global_cell;  // local cell -> mesh cell
  std::vector<int> node_owner;   // part owning each local node
  std::vector<int> cell_owner;   // part owning each local cell (this part for the own cells)
};

template <int K>
Piece<K> make_piece(const mesh::CellMesh<K>& mesh, const Partition& partition, int part);

struct Halo {
  std::vector<int> neighbours;             // other parts this piece exchanges with, increasing
  std::vector<std::vector<int>> send;      // per neighbour: own local nodes the neighbour holds
  std::vector<std::vector<int>> receive;   // per neighbour: local nodes it owns
  long send_count() const;
};

// Halos of every piece (computed together: a piece's sends are its neighbours' receives).
template <int K>
std::vector<Halo> make_halos(const std::vector<Piece<K>>& pieces);

}  // namespace hexshape::parallel
