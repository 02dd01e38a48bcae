#include "parallel/partition.hpp"

#include "mesh/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/topology.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

namespace hexshape::parallel {
namespace {

template <int K>
std::vector<Piece<K>> all_pieces(const mesh::CellMesh<K>& m, const Partition& p) {
  std::vector<Piece<K>> pieces;
  for (int part = 0; part < p.parts; ++part) pieces.push_back(make_piece(m, p, part));
  return pieces;
}

TEST(Partition, BalancesTheCellsAndCountsTheCutFaces) {
  const mesh::HexMesh box = mesh::structured_box(12, 10, 8);
  for (int parts : {2, 3, 4, 7}) {
    const Partition p = partition_cells(box, parts);
    std::vector<int> size(parts, 0);
    for (int q : p.cell_part) {
      ASSERT_GE(q, 0);
      ASSERT_LT(q, parts);
      ++size[q];
    }
    const double average = static_cast<double>(box.num_cells()) / parts;
    EXPECT_LE(*std::max_element(size.begin(), size.end()), 1.05 * average + 1) << parts << " parts";
    // Cut faces, counted independently: faces shared by two cells of different parts.
    std::map<std::array<int, 4>, std::vector<int>> faces;
    const int hex_faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (int c = 0; c < box.num_cells(); ++c)
      for (const auto& f : hex_faces) {
        std::array<int, 4> key{box.cells[c][f[0]], box.cells[c][f[1]], box.cells[c][f[2]], box.cells[c][f[3]]};
        std::sort(key.begin(), key.end());
        faces[key].push_back(c);
      }
    int cut = 0;
    for (const auto& [_, cells] : faces) cut += cells.size() == 2 && p.cell_part[cells[0]] != p.cell_part[cells[1]];
    EXPECT_EQ(p.cut_faces, cut) << parts << " parts";
    EXPECT_EQ(partition_cells(box, parts).cell_part, p.cell_part) << "not deterministic";
  }
}

TEST(Partition, RefusesAPartCountOutOfRange) {
  const mesh::HexMesh box = mesh::structured_box(2, 2, 2);
  EXPECT_THROW(partition_cells(box, 0), InputError);
  EXPECT_THROW(partition_cells(box, 9), InputError);
  const Partition one = partition_cells(box, 1);
  EXPECT_EQ(one.cell_part, std::vector<int>(8, 0));
}

// The piece holds every cell around every node it owns, so the per-node sums of cell values that
// a gradient needs come out the same from the pieces as from the whole mesh.
template <int K>
void check_pieces(const mesh::CellMesh<K>& m, int parts) {
  const Partition p = partition_cells(m, parts);
  const auto pieces = all_pieces(m, p);
  std::vector<double> whole(m.num_points(), 0.0), pieced(m.num_points(), 0.0);
  std::vector<int> owners(m.num_points(), 0);
  for (int c = 0; c < m.num_cells(); ++c)
    for (int v : m.cells[c]) whole[v] += c + 1.0;
  std::vector<int> own_count(m.num_cells(), 0);
  for (const auto& piece : pieces) {
    for (int i = 0; i < piece.own_cells; ++i) ++own_count[piece.global_cell[i]];
    for (std::size_t c = piece.own_cells; c < piece.global_cell.size(); ++c)
      ASSERT_NE(p.cell_part[piece.global_cell[c]], piece.part);
    std::vector<double> local(piece.global_node.size(), 0.0);
    for (std::size_t c = 0; c < piece.mesh.cells.size(); ++c)
      for (int k = 0; k < K; ++k) {
        const int v = piece.mesh.cells[c][k];
        ASSERT_EQ(piece.global_node[v], m.cells[piece.global_cell[c]][k]);
        ASSERT_EQ(piece.mesh.points.col(v), m.points.col(piece.global_node[v]));
        local[v] += piece.global_cell[c] + 1.0;
      }
    for (std::size_t i = 0; i < piece.global_node.size(); ++i)
      if (piece.node_owner[i] == piece.part) {
        pieced[piece.global_node[i]] = local[i];
        ++owners[piece.global_node[i]];
      }
  }
  EXPECT_EQ(own_count, std::vector<int>(m.num_cells(), 1));
  for (int v = 0; v < m.num_points(); ++v) {
    ASSERT_EQ(owners[v], 1) << "node " << v;
    ASSERT_EQ(pieced[v], whole[v]) << "node " << v;
  }

  const auto halos = make_halos(pieces);
  long sent = 0, received = 0;
  for (int q = 0; q < parts; ++q) {
    const Halo& h = halos[q];
    std::set<int> got;
    for (std::size_t n = 0; n < h.neighbours.size(); ++n) {
      const int r = h.neighbours[n];
      ASSERT_NE(r, q);
      const Halo& other = halos[r];
      const auto back = std::find(other.neighbours.begin(), other.neighbours.end(), q) - other.neighbours.begin();
      ASSERT_LT(back, static_cast<long>(other.neighbours.size()));
      ASSERT_EQ(h.receive[n].size(), other.send[back].size());
      for (std::size_t i = 0; i < h.receive[n].size(); ++i) {
        // The same global node, owned by the sender, in the same place of both lists.
        ASSERT_EQ(pieces[q].global_node[h.receive[n][i]], pieces[r].global_node[other.send[back][i]]);
        ASSERT_EQ(pieces[r].node_owner[other.send[back][i]], r);
        got.insert(h.receive[n][i]);
      }
      received += static_cast<long>(h.receive[n].size());
    }
    sent += h.send_count();
    for (std::size_t i = 0; i < pieces[q].global_node.size(); ++i)
      EXPECT_EQ(got.count(static_cast<int>(i)) == 1, pieces[q].node_owner[i] != q);
  }
  EXPECT_EQ(sent, received);
}

TEST(Piece, OwnsEachCellOnceHoldsOneGhostLayerAndEachNodeHasOneOwner) {
  check_pieces(mesh::structured_box(9, 7, 5), 4);
  check_pieces(mesh::structured_box(6, 6, 6), 3);
  check_pieces(mesh::structured_rectangle(20, 15), 5);
}

TEST(Piece, OnePartIsTheWholeMeshWithNoHalo) {
  const mesh::HexMesh box = mesh::structured_box(3, 3, 3);
  const auto pieces = all_pieces(box, partition_cells(box, 1));
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].own_cells, box.num_cells());
  EXPECT_EQ(pieces[0].mesh.points, box.points);
  EXPECT_TRUE(make_halos(pieces)[0].neighbours.empty());
}

}  // namespace
}  // namespace hexshape::parallel
