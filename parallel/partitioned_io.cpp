#include "parallel/partitioned_io.hpp"

#include "mesh/error.hpp"
#include "mesh/pvtu.hpp"
#include "mesh/vtu.hpp"

#include <algorithm>
#include <climits>
#include <functional>
#include <set>

namespace hexshape::parallel {
namespace {

using Type = mesh::IntegerField::Type;

template <class Values>
mesh::IntegerField field(const char* name, Type type, std::size_t count, Values value) {
  mesh::IntegerField f;
  f.name = name;
  f.type = type;
  f.values.resize(count);
  for (std::size_t i = 0; i < count; ++i) f.values[i] = value(i);
  return f;
}

// Makes every piece once (handing it to `each`) and counts what the halo exchange will move.
template <int K>
PartitionFigures figures_of(const mesh::CellMesh<K>& mesh, const Partition& partition,
                            const std::function<void(const Piece<K>&)>& each) {
  const int np = mesh.num_points();
  std::vector<int> owner(np, partition.parts);
  for (int c = 0; c < mesh.num_cells(); ++c)
    for (int v : mesh.cells[c]) owner[v] = std::min(owner[v], partition.cell_part[c]);
  PartitionFigures f;
  f.parts = partition.parts;
  f.cells = mesh.num_cells();
  f.cut_faces = partition.cut_faces;
  f.per_part.resize(partition.parts);
  std::vector<int> holders(np, 0);
  std::set<std::pair<int, int>> links;  // (lower part, higher part) that exchange nodes
  for (int p = 0; p < partition.parts; ++p) {
    const Piece<K> piece = make_piece(mesh, partition, p);
    each(piece);
    PartFigures& part = f.per_part[p];
    part.own_cells = piece.own_cells;
    part.ghost_cells = piece.mesh.num_cells() - piece.own_cells;
    part.nodes = static_cast<int>(piece.global_node.size());
    for (std::size_t i = 0; i < piece.global_node.size(); ++i) {
      ++holders[piece.global_node[i]];
      if (piece.node_owner[i] == p) {
        ++part.own_nodes;
      } else {
        ++part.receive_nodes;
        links.insert({std::min(p, piece.node_owner[i]), std::max(p, piece.node_owner[i])});
      }
    }
  }
  for (int v = 0; v < np; ++v) {
    if (owner[v] == partition.parts) continue;  // a node no cell uses
    ++f.nodes;
    if (holders[v] < 2) continue;
    ++f.shared_nodes;
    ++f.per_part[owner[v]].shared_nodes;
    f.per_part[owner[v]].send_nodes += holders[v] - 1;
  }
  for (PartFigures& part : f.per_part) part.shared_nodes += part.receive_nodes;
  for (const auto& [a, b] : links) {
    ++f.per_part[a].neighbours;
    ++f.per_part[b].neighbours;
  }
  return f;
}

}  // namespace

template <int K>
mesh::WriteOptions piece_arrays(const Piece<K>& piece) {
  mesh::WriteOptions o;
  const std::size_t n = piece.global_node.size(), m = piece.global_cell.size();
  o.point_integers.push_back(field(mesh::kGlobalNodeIds, Type::kInt64, n, [&](std::size_t i) { return piece.global_node[i]; }));
  o.point_integers.push_back(field(kOwnerRank, Type::kInt32, n, [&](std::size_t i) { return piece.node_owner[i]; }));
  o.point_integers.push_back(field(mesh::kGhostType, Type::kUInt8, n, [&](std::size_t i) {
    return piece.node_owner[i] == piece.part ? 0 : mesh::kDuplicatePoint;
  }));
  o.cell_integers.push_back(field(mesh::kGlobalCellIds, Type::kInt64, m, [&](std::size_t c) { return piece.global_cell[c]; }));
  o.cell_integers.push_back(field(kOwnerRank, Type::kInt32, m, [&](std::size_t c) { return piece.cell_owner[c]; }));
  o.cell_integers.push_back(field(mesh::kGhostType, Type::kUInt8, m, [&](std::size_t c) {
    return static_cast<int>(c) < piece.own_cells ? 0 : mesh::kDuplicateCell;
  }));
  return o;
}

template <int K>
PartitionFigures write_partitioned(const std::filesystem::path& index, const mesh::CellMesh<K>& mesh,
                                   const Partition& partition, bool binary) {
  // An old index would name a mix of old and new pieces if a piece failed to write.
  std::error_code ignored;
  std::filesystem::remove(index, ignored);
  std::vector<mesh::PvtuArray> point_arrays, cell_arrays;
  const PartitionFigures figures = figures_of<K>(mesh, partition, [&](const Piece<K>& piece) {
    mesh::WriteOptions options = piece_arrays(piece);
    options.binary = binary;
    mesh::write_vtu(mesh::pvtu_piece_path(index, piece.part), piece.mesh, options);
    if (piece.part == 0) {
      point_arrays = mesh::pvtu_point_arrays(piece.mesh, options);
      cell_arrays = mesh::pvtu_cell_arrays(options);
    }
  });
  mesh::write_pvtu_index(index, partition.parts, partition.parts > 1 ? 1 : 0, point_arrays, cell_arrays);
  return figures;
}

template <int K>
PartitionFigures partition_figures(const mesh::CellMesh<K>& mesh, const Partition& partition) {
  return figures_of<K>(mesh, partition, [](const Piece<K>&) {});
}

namespace {

template <int K>
Piece<K> piece_from_file(const mesh::PvtuIndex& index, mesh::MeshFile file, int k) {
  const int parts = static_cast<int>(index.pieces.size());
  const auto fail = [&](const std::string& what) { throw InputError(mesh::pvtu_piece_place(index, k) + ": " + what); };
  const auto required = [&](const std::vector<mesh::IntegerField>& fields, const char* name, const char* where) {
    const mesh::IntegerField* f = mesh::find_field(fields, name);
    if (!f) fail(std::string("no ") + where + " array " + name + " (not written by hexshape partition?)");
    return f;
  };
  const auto& cells = mesh::cells_of<K>(file);
  const std::size_t other = (K == 8 ? file.quads.size() : file.hexes.size()) + file.other_cells;
  if (cells.empty() || other > 0)
    fail(std::string("a piece must hold ") + (K == 8 ? "hexahedra" : "quadrilaterals") + " only (" + mesh::describe(file) + ")");
  const mesh::IntegerField* node_id = required(file.point_integers, mesh::kGlobalNodeIds, "point");
  const mesh::IntegerField* node_owner = required(file.point_integers, kOwnerRank, "point");
  const mesh::IntegerField* cell_id = required(file.cell_integers, mesh::kGlobalCellIds, "cell");
  const mesh::IntegerField* ghost = required(file.cell_integers, mesh::kGhostType, "cell");
  const mesh::IntegerField* cell_owner = required(file.cell_integers, kOwnerRank, "cell");
  const mesh::IntegerField* point_ghost = mesh::find_field(file.point_integers, mesh::kGhostType);

  Piece<K> piece;
  piece.part = k;
  const std::size_t n = static_cast<std::size_t>(file.points.cols());
  piece.global_node.resize(n);
  piece.node_owner.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t g = node_id->values[i], o = node_owner->values[i];
    if (g < 0 || g >= INT_MAX || (i > 0 && g <= piece.global_node[i - 1]))
      fail(std::string(mesh::kGlobalNodeIds) + " must increase from 0 (point " + std::to_string(i) + ")");
    if (o < 0 || o >= parts)
      fail(std::string(kOwnerRank) + " of point " + std::to_string(i) + " is " + std::to_string(o) + ", not a part in [0, " +
           std::to_string(parts) + ")");
    if (point_ghost && ((point_ghost->values[i] & mesh::kDuplicatePoint) != 0) != (o != k))
      fail(std::string(mesh::kGhostType) + " of point " + std::to_string(i) + " disagrees with its " + kOwnerRank);
    piece.global_node[i] = static_cast<int>(g);
    piece.node_owner[i] = static_cast<int>(o);
  }
  const std::size_t m = cells.size();
  piece.global_cell.resize(m);
  for (std::size_t c = 0; c < m; ++c) {
    const bool is_ghost = (ghost->values[c] & mesh::kDuplicateCell) != 0;
    if (!is_ghost && static_cast<int>(c) != piece.own_cells)
      fail("own cells must come before the ghost cells (cell " + std::to_string(c) + ")");
    if (!is_ghost) ++piece.own_cells;
    const std::int64_t g = cell_id->values[c];
    if (g < 0 || g >= INT_MAX) fail(std::string(mesh::kGlobalCellIds) + " of cell " + std::to_string(c) + " out of range");
    piece.global_cell[c] = static_cast<int>(g);
    const std::int64_t o = cell_owner->values[c];
    if (o < 0 || o >= parts || (o == k) == is_ghost)
      fail(std::string(kOwnerRank) + " of cell " + std::to_string(c) + " is " + std::to_string(o) + ", which disagrees with its " +
           mesh::kGhostType);
    piece.cell_owner.push_back(static_cast<int>(o));
  }
  piece.mesh.points = std::move(file.points);
  piece.mesh.cells = cells;
  piece.mesh.fixed = std::move(file.fixed);
  return piece;
}

}  // namespace

template <int K>
Piece<K> read_partitioned_piece(const std::filesystem::path& index_path, int k) {
  const mesh::PvtuIndex index = mesh::read_pvtu_index(index_path);
  return piece_from_file<K>(index, mesh::read_pvtu_piece(index, k), k);
}

AnyPiece read_partitioned_piece_any(const std::filesystem::path& index_path, int k, int want) {
  const mesh::PvtuIndex index = mesh::read_pvtu_index(index_path);
  mesh::MeshFile file = mesh::read_pvtu_piece(index, k);
  AnyPiece any;
  if (want == 8 || (want == 0 && !file.hexes.empty())) any.hex = piece_from_file<8>(index, std::move(file), k);
  else any.quad = piece_from_file<4>(index, std::move(file), k);
  return any;
}

bool lists_partition_arrays(const mesh::PvtuIndex& index) {
  const auto lists = [](const std::vector<mesh::PvtuArray>& arrays, const char* name) {
    return std::any_of(arrays.begin(), arrays.end(), [&](const mesh::PvtuArray& a) { return a.name == name; });
  };
  return lists(index.point_arrays, mesh::kGlobalNodeIds) && lists(index.point_arrays, kOwnerRank) &&
         lists(index.cell_arrays, mesh::kGlobalCellIds) && lists(index.cell_arrays, kOwnerRank) &&
         lists(index.cell_arrays, mesh::kGhostType);
}

template mesh::WriteOptions piece_arrays(const Piece<8>&);
template mesh::WriteOptions piece_arrays(const Piece<4>&);
template PartitionFigures write_partitioned(const std::filesystem::path&, const mesh::CellMesh<8>&, const Partition&, bool);
template PartitionFigures write_partitioned(const std::filesystem::path&, const mesh::CellMesh<4>&, const Partition&, bool);
template PartitionFigures partition_figures(const mesh::CellMesh<8>&, const Partition&);
template PartitionFigures partition_figures(const mesh::CellMesh<4>&, const Partition&);
template Piece<8> read_partitioned_piece(const std::filesystem::path&, int);
template Piece<4> read_partitioned_piece(const std::filesystem::path&, int);

}  // namespace hexshape::parallel
