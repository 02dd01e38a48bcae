#include "parallel/partition.hpp"

#include "mesh/error.hpp"
#include "mesh/topology.hpp"

#include <metis.h>

#include <algorithm>
#include <map>
#include <string>

namespace hexshape::parallel {

template <int K>
Partition partition_cells(const mesh::CellMesh<K>& mesh, int parts) {
  const int n = mesh.num_cells();
  if (parts < 1 || parts > std::max(n, 1))
    throw InputError("parts: expected 1 to " + std::to_string(n) + " (the cells), got " + std::to_string(parts));
  Partition p;
  p.parts = parts;
  p.cell_part.assign(n, 0);
  if (parts == 1) return p;

  std::vector<idx_t> eptr(n + 1), eind(static_cast<std::size_t>(n) * K);
  for (int c = 0; c < n; ++c) {
    eptr[c] = c * K;
    std::copy(mesh.cells[c].begin(), mesh.cells[c].end(), eind.begin() + static_cast<std::ptrdiff_t>(c) * K);
  }
  eptr[n] = n * K;
  idx_t ne = n, nn = mesh.num_points(), common = K == 8 ? 4 : 2, nparts = parts, objval = 0;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 1;
  options[METIS_OPTION_NUMBERING] = 0;
  std::vector<idx_t> epart(n), npart(nn);
  const int status = METIS_PartMeshDual(&ne, &nn, eptr.data(), eind.data(), nullptr, nullptr, &common, &nparts, nullptr,
                                        options, &objval, epart.data(), npart.data());
  if (status != METIS_OK) throw InputError("METIS could not partition the mesh into " + std::to_string(parts) + " parts");
  std::copy(epart.begin(), epart.end(), p.cell_part.begin());
  p.cut_faces = static_cast<int>(objval);
  return p;
}

template <int K>
Piece<K> make_piece(const mesh::CellMesh<K>& mesh, const Partition& partition, int part) {
  const int np = mesh.num_points();
  // Owner of each node: the lowest part among its cells.
  std::vector<int> owner(np, partition.parts);
  std::vector<std::uint8_t> touches(np, 0);  // a node of one of this part's cells
  for (int c = 0; c < mesh.num_cells(); ++c)
    for (int v : mesh.cells[c]) {
      owner[v] = std::min(owner[v], partition.cell_part[c]);
      if (partition.cell_part[c] == part) touches[v] = 1;
    }
  Piece<K> piece;
  piece.part = part;
  std::vector<int> ghosts;
  for (int c = 0; c < mesh.num_cells(); ++c) {
    if (partition.cell_part[c] == part) {
      piece.global_cell.push_back(c);
      continue;
    }
    if (std::any_of(mesh.cells[c].begin(), mesh.cells[c].end(), [&](int v) { return touches[v] != 0; })) ghosts.push_back(c);
  }
  piece.own_cells = static_cast<int>(piece.global_cell.size());
  piece.global_cell.insert(piece.global_cell.end(), ghosts.begin(), ghosts.end());

  constexpr int kHeld = -2;
  std::vector<int> local(np, -1);
  for (int c : piece.global_cell)
    for (int v : mesh.cells[c]) local[v] = kHeld;
  for (int v = 0; v < np; ++v)
    if (local[v] == kHeld) {
      local[v] = static_cast<int>(piece.global_node.size());
      piece.global_node.push_back(v);
    }
  piece.mesh.points.resize(3, static_cast<Eigen::Index>(piece.global_node.size()));
  piece.node_owner.resize(piece.global_node.size());
  if (mesh.has_fixed()) piece.mesh.fixed.resize(piece.global_node.size());
  for (std::size_t i = 0; i < piece.global_node.size(); ++i) {
    const int v = piece.global_node[i];
    piece.mesh.points.col(static_cast<Eigen::Index>(i)) = mesh.points.col(v);
    piece.node_owner[i] = owner[v];
    if (mesh.has_fixed()) piece.mesh.fixed[i] = mesh.fixed[v];
  }
  for (int c : piece.global_cell) {
    piece.cell_owner.push_back(partition.cell_part[c]);
    typename mesh::CellMesh<K>::Cell cell;
    for (int k = 0; k < K; ++k) cell[k] = local[mesh.cells[c][k]];
    piece.mesh.cells.push_back(cell);
  }
  return piece;
}

long Halo::send_count() const {
  long n = 0;
  for (const auto& s : send) n += static_cast<long>(s.size());
  return n;
}

template <int K>
std::vector<Halo> make_halos(const std::vector<Piece<K>>& pieces) {
  const int parts = static_cast<int>(pieces.size());
  // receive[p][q]: local nodes of p owned by q (increasing local = increasing global id).
  std::vector<std::map<int, std::vector<int>>> receive(parts);
  for (int p = 0; p < parts; ++p)
    for (std::size_t i = 0; i < pieces[p].global_node.size(); ++i)
      if (pieces[p].node_owner[i] != p) receive[p][pieces[p].node_owner[i]].push_back(static_cast<int>(i));
  std::vector<Halo> halos(parts);
  std::vector<std::map<int, std::vector<int>>> send(parts);
  for (int p = 0; p < parts; ++p)
    for (const auto& [q, nodes] : receive[p]) {
      // q sends p the same nodes, as q's local ids: both lists follow the global id order.
      const auto& qg = pieces[q].global_node;
      auto& out = send[q][p];
      for (int i : nodes) {
        const int g = pieces[p].global_node[i];
        out.push_back(static_cast<int>(std::lower_bound(qg.begin(), qg.end(), g) - qg.begin()));
      }
    }
  for (int p = 0; p < parts; ++p) {
    std::map<int, int> slot;
    for (const auto& [q, _] : receive[p]) slot[q];
    for (const auto& [q, _] : send[p]) slot[q];
    for (auto& [q, index] : slot) {
      index = static_cast<int>(halos[p].neighbours.size());
      halos[p].neighbours.push_back(q);
      halos[p].receive.push_back(receive[p].count(q) ? receive[p][q] : std::vector<int>{});
      halos[p].send.push_back(send[p].count(q) ? send[p][q] : std::vector<int>{});
    }
  }
  return halos;
}

template Partition partition_cells(const mesh::CellMesh<8>&, int);
template Partition partition_cells(const mesh::CellMesh<4>&, int);
template Piece<8> make_piece(const mesh::CellMesh<8>&, const Partition&, int);
template Piece<4> make_piece(const mesh::CellMesh<4>&, const Partition&, int);
template std::vector<Halo> make_halos(const std::vector<Piece<8>>&);
template std::vector<Halo> make_halos(const std::vector<Piece<4>>&);

}  // namespace hexshape::parallel
