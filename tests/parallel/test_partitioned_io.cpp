// A partition written as .pvtu + pieces: each piece read alone is the in-memory Piece, the pieces
// joined are the mesh again, ParaView's arrays and index entries are there, and the figures
// (cells per part, ghosts, shared nodes, halo sizes) agree with counts made independently here.
#include "parallel/partitioned_io.hpp"

#include "mesh/error.hpp"
#include "mesh/generators.hpp"
#include "mesh/pvtu.hpp"
#include "mesh/vtu.hpp"
#include "tests/mesh/mesh_test_util.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <set>

namespace hexshape::parallel {
namespace {

using testing::ScratchDir;

mesh::HexMesh perturbed_box(int nx, int ny, int nz) {
  mesh::HexMesh box = mesh::structured_box(nx, ny, nz);
  mesh::SplitMix64 rng(5);
  for (int v = 0; v < box.num_points(); ++v)
    for (int d = 0; d < 3; ++d) box.points(d, v) += 0.01 * rng.uniform(-1.0, 1.0);
  box.fixed.assign(static_cast<std::size_t>(box.num_points()), 0);
  for (int v = 0; v < box.num_points(); v += 7) box.fixed[v] = 1;
  return box;
}

template <int K>
void expect_same_piece(const Piece<K>& expected, const Piece<K>& actual) {
  SCOPED_TRACE("piece " + std::to_string(expected.part));
  EXPECT_EQ(actual.part, expected.part);
  EXPECT_EQ(actual.own_cells, expected.own_cells);
  EXPECT_EQ(actual.global_node, expected.global_node);
  EXPECT_EQ(actual.global_cell, expected.global_cell);
  EXPECT_EQ(actual.node_owner, expected.node_owner);
  EXPECT_EQ(actual.cell_owner, expected.cell_owner);
  EXPECT_EQ(actual.mesh.cells, expected.mesh.cells);
  EXPECT_EQ(actual.mesh.fixed, expected.mesh.fixed);
  EXPECT_TRUE(actual.mesh.points == expected.mesh.points) << "coordinates differ";
}

template <int K>
void check_round_trip(const mesh::CellMesh<K>& m, int parts, bool binary) {
  SCOPED_TRACE(std::to_string(parts) + " parts, " + (binary ? "base64" : "ascii"));
  ScratchDir dir;
  const auto index = dir / "m.pvtu";
  const Partition partition = partition_cells(m, parts);
  write_partitioned(index, m, partition, binary);
  for (int k = 0; k < parts; ++k) {
    expect_same_piece(make_piece(m, partition, k), read_partitioned_piece<K>(index, k));
    // Another piece's file is not needed to read this one.
    if (k + 1 < parts) std::filesystem::rename(mesh::pvtu_piece_path(index, k + 1), dir / "aside.vtu");
    expect_same_piece(make_piece(m, partition, k), read_partitioned_piece<K>(index, k));
    if (k + 1 < parts) std::filesystem::rename(dir / "aside.vtu", mesh::pvtu_piece_path(index, k + 1));
  }
  // Joined: the mesh itself (it has no unused nodes, so the numbering is the original one).
  testing::expect_same_mesh(m, mesh::read_mesh_file(index), true, "joined");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, static_cast<std::size_t>(parts) + 1) << "temporary files left behind";
}

TEST(PartitionedIo, EachPieceReadAloneIsTheInMemoryPieceAndTheJoinIsTheMesh) {
  const mesh::HexMesh box = perturbed_box(7, 6, 5);
  for (int parts : {1, 2, 3, 5}) check_round_trip(box, parts, true);
  check_round_trip(box, 4, false);
  check_round_trip(mesh::structured_rectangle(13, 9), 4, true);
}

TEST(PartitionedIo, JoinsAShuffledMeshUpToRenumbering) {
  // Nodes in a scrambled order, an unused node, cells reversed: the join has the used nodes in
  // increasing global id and the cells in the file's order, i.e. the mesh up to renumbering.
  mesh::HexMesh box = perturbed_box(4, 3, 3);
  const int n = box.num_points();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  mesh::SplitMix64 rng(3);
  for (int i = n - 1; i > 0; --i) std::swap(order[i], order[static_cast<int>(rng.uniform(0, i + 0.999))]);
  mesh::HexMesh shuffled;
  shuffled.points.resize(3, n + 1);
  shuffled.fixed.assign(n + 1, 0);
  for (int v = 0; v < n; ++v) {
    shuffled.points.col(order[v]) = box.points.col(v);
    shuffled.fixed[order[v]] = box.fixed[v];
  }
  shuffled.points.col(n) = Eigen::Vector3d(9, 9, 9);  // unused
  for (auto it = box.cells.rbegin(); it != box.cells.rend(); ++it) {
    mesh::HexMesh::Cell c;
    for (int k = 0; k < 8; ++k) c[k] = order[(*it)[k]];
    shuffled.cells.push_back(c);
  }
  ScratchDir dir;
  write_partitioned(dir / "s.pvtu", shuffled, partition_cells(shuffled, 3));
  const mesh::MeshFile joined = mesh::read_mesh_file(dir / "s.pvtu");
  ASSERT_EQ(joined.points.cols(), n);
  ASSERT_EQ(joined.hexes.size(), shuffled.cells.size());
  for (std::size_t c = 0; c < shuffled.cells.size(); ++c)
    for (int k = 0; k < 8; ++k) {
      const int v = shuffled.cells[c][k];  // node ids below n are the used ones, in order
      ASSERT_EQ(joined.hexes[c][k], v);
      ASSERT_EQ(joined.points.col(v), shuffled.points.col(v));
      ASSERT_EQ(joined.fixed[v], shuffled.fixed[v]);
    }
}

TEST(PartitionedIo, PiecesCarryParaViewsArraysAndTheIndexListsThem) {
  const mesh::HexMesh box = perturbed_box(6, 4, 4);
  ScratchDir dir;
  const Partition partition = partition_cells(box, 3);
  write_partitioned(dir / "b.pvtu", box, partition);
  const mesh::PvtuIndex index = mesh::read_pvtu_index(dir / "b.pvtu");
  EXPECT_EQ(index.ghost_level, 1);
  EXPECT_EQ(index.sources, (std::vector<std::string>{"b_0.vtu", "b_1.vtu", "b_2.vtu"}));
  auto names = [](const std::vector<mesh::PvtuArray>& arrays) {
    std::vector<std::string> r;
    for (const auto& a : arrays) r.push_back(a.name + ":" + a.type);
    return r;
  };
  EXPECT_EQ(names(index.point_arrays),
            (std::vector<std::string>{"fixed:Int32", "GlobalNodeIds:Int64", "OwnerRank:Int32", "vtkGhostType:UInt8"}));
  EXPECT_EQ(names(index.cell_arrays), (std::vector<std::string>{"GlobalCellIds:Int64", "OwnerRank:Int32", "vtkGhostType:UInt8"}));
  for (int k = 0; k < 3; ++k) {
    const mesh::MeshFile piece = mesh::read_vtu(index.pieces[k]);
    const Piece<8> expected = make_piece(box, partition, k);
    const auto* cell_owner = mesh::find_field(piece.cell_integers, kOwnerRank);
    const auto* cell_ghost = mesh::find_field(piece.cell_integers, mesh::kGhostType);
    const auto* point_ghost = mesh::find_field(piece.point_integers, mesh::kGhostType);
    ASSERT_TRUE(cell_owner && cell_ghost && point_ghost);
    for (std::size_t c = 0; c < expected.global_cell.size(); ++c) {
      EXPECT_EQ(cell_owner->values[c], partition.cell_part[expected.global_cell[c]]);
      EXPECT_EQ(cell_ghost->values[c] != 0, cell_owner->values[c] != k) << "a ghost cell is a cell of another part";
    }
    for (std::size_t i = 0; i < expected.global_node.size(); ++i)
      EXPECT_EQ(point_ghost->values[i], expected.node_owner[i] == k ? 0 : 1);
  }
}

// Figures counted here from the definitions: ghosts = cells of other parts sharing a node with
// one of the part's cells; shared nodes = nodes whose cells lie in two parts or more.
TEST(PartitionedIo, FiguresAgreeWithIndependentCounts) {
  const mesh::HexMesh box = perturbed_box(10, 8, 6);
  for (int parts : {2, 4, 7}) {
    SCOPED_TRACE(std::to_string(parts) + " parts");
    const Partition partition = partition_cells(box, parts);
    const PartitionFigures f = partition_figures(box, partition);
    std::vector<std::set<int>> node_parts(box.num_points());
    for (int c = 0; c < box.num_cells(); ++c)
      for (int v : box.cells[c]) node_parts[v].insert(partition.cell_part[c]);
    int own_total = 0, shared = 0;
    for (int p = 0; p < parts; ++p) {
      int own = 0, ghosts = 0;
      for (int c = 0; c < box.num_cells(); ++c) {
        if (partition.cell_part[c] == p) {
          ++own;
          continue;
        }
        bool touches = false;
        for (int v : box.cells[c]) touches = touches || node_parts[v].count(p);
        ghosts += touches;
      }
      EXPECT_EQ(f.per_part[p].own_cells, own);
      EXPECT_EQ(f.per_part[p].ghost_cells, ghosts);
      own_total += own;
    }
    for (const auto& s : node_parts) shared += s.size() > 1;
    EXPECT_EQ(own_total, box.num_cells());
    EXPECT_EQ(f.cells, box.num_cells());
    EXPECT_EQ(f.nodes, box.num_points());
    EXPECT_EQ(f.cut_faces, partition.cut_faces);
    EXPECT_GT(shared, 0);
    // The halo sizes are those of the halo lists the exchange uses.
    std::vector<Piece<8>> pieces;
    for (int p = 0; p < parts; ++p) pieces.push_back(make_piece(box, partition, p));
    const std::vector<Halo> halos = make_halos(pieces);
    long sent = 0, received = 0;
    for (int p = 0; p < parts; ++p) {
      EXPECT_EQ(f.per_part[p].send_nodes, halos[p].send_count());
      long receive = 0;
      for (const auto& r : halos[p].receive) receive += static_cast<long>(r.size());
      EXPECT_EQ(f.per_part[p].receive_nodes, receive);
      EXPECT_EQ(f.per_part[p].neighbours, static_cast<int>(halos[p].neighbours.size()));
      EXPECT_EQ(f.per_part[p].own_nodes + f.per_part[p].receive_nodes, f.per_part[p].nodes);
      EXPECT_EQ(f.per_part[p].halo_bytes(), 24L * halos[p].send_count());
      sent += f.per_part[p].send_nodes;
      received += f.per_part[p].receive_nodes;
      // Shared: the nodes of the piece held by another piece too.
      int shared_here = 0;
      for (int g : pieces[p].global_node) {
        int holders = 0;
        for (const auto& other : pieces)
          holders += std::binary_search(other.global_node.begin(), other.global_node.end(), g);
        shared_here += holders > 1;
      }
      EXPECT_EQ(f.per_part[p].shared_nodes, shared_here);
    }
    EXPECT_EQ(sent, received);
    std::vector<int> holders(box.num_points(), 0);
    for (const auto& piece : pieces)
      for (int g : piece.global_node) ++holders[g];
    EXPECT_EQ(f.shared_nodes, std::count_if(holders.begin(), holders.end(), [](int h) { return h > 1; }));
    EXPECT_GE(f.shared_nodes, shared) << "a node between parts is held by both";
  }
}

TEST(PartitionedIo, APieceWithoutThePartitionArraysIsRefusedWithOneLine) {
  const mesh::HexMesh box = perturbed_box(4, 4, 4);
  ScratchDir dir;
  const Partition partition = partition_cells(box, 2);
  write_partitioned(dir / "b.pvtu", box, partition);
  // Piece 1 rewritten as a plain VTU (no ids, owners or ghost flags).
  mesh::write_vtu(dir / "b_1.vtu", make_piece(box, partition, 1).mesh, {});
  const std::string label = (dir / "b.pvtu").string();
  const std::string m = testing::expect_input_error([&] { read_partitioned_piece<8>(dir / "b.pvtu", 1); }, label,
                                                    testing::Place::kLine);
  EXPECT_NE(m.find("piece 1 (b_1.vtu): no point array GlobalNodeIds"), std::string::npos) << m;
  EXPECT_THROW(read_partitioned_piece<4>(dir / "b.pvtu", 0), InputError) << "quads asked of a hex piece";
  EXPECT_THROW(read_partitioned_piece<8>(dir / "b.pvtu", 2), InputError) << "no piece 2";
  // An owner out of range.
  Piece<8> piece = make_piece(box, partition, 0);
  mesh::WriteOptions arrays = piece_arrays(piece);
  arrays.point_integers[1].values[0] = 5;
  mesh::write_vtu(dir / "b_0.vtu", piece.mesh, arrays);
  const std::string owner = testing::expect_input_error([&] { read_partitioned_piece<8>(dir / "b.pvtu", 0); }, label,
                                                        testing::Place::kLine);
  EXPECT_NE(owner.find("OwnerRank of point 0 is 5"), std::string::npos) << owner;
  // A ghost cell claimed by this part.
  arrays = piece_arrays(piece);
  arrays.cell_integers[1].values.back() = 0;
  mesh::write_vtu(dir / "b_0.vtu", piece.mesh, arrays);
  const std::string cell_owner = testing::expect_input_error([&] { read_partitioned_piece<8>(dir / "b.pvtu", 0); }, label,
                                                             testing::Place::kLine);
  EXPECT_NE(cell_owner.find("OwnerRank of cell"), std::string::npos) << cell_owner;
}

TEST(PartitionedIo, ThePieceOfEitherKindIsReadWithoutKnowingIt) {
  const mesh::HexMesh box = perturbed_box(4, 3, 3);
  ScratchDir dir;
  const Partition partition = partition_cells(box, 3);
  write_partitioned(dir / "b.pvtu", box, partition);
  EXPECT_TRUE(lists_partition_arrays(mesh::read_pvtu_index(dir / "b.pvtu")));
  for (int k = 0; k < 3; ++k) {
    const AnyPiece any = read_partitioned_piece_any(dir / "b.pvtu", k);
    ASSERT_TRUE(any.hex.has_value());
    EXPECT_FALSE(any.quad.has_value());
    expect_same_piece(make_piece(box, partition, k), *any.hex);
  }
  EXPECT_THROW(read_partitioned_piece_any(dir / "b.pvtu", 0, 4), InputError) << "quads asked of a hex piece";
  // A .pvtu of plain pieces (the registry's writer) does not list the partition arrays.
  mesh::write_pvtu(dir / "plain.pvtu", box, {});
  EXPECT_FALSE(lists_partition_arrays(mesh::read_pvtu_index(dir / "plain.pvtu")));
}

}  // namespace
}  // namespace hexshape::parallel
