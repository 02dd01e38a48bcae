#pragma once
// A partitioned mesh on disk, in ParaView's parallel format: the index <stem>.pvtu and one piece
// per part, <stem>_<k>.vtu, holding that part's Piece (its own cells, then its ghost layer) with
//   points: GlobalNodeIds (Int64), OwnerRank (Int32: the part owning the node), vtkGhostType
//           (UInt8: DUPLICATEPOINT on the nodes owned by another part), and `fixed` when set;
//   cells:  GlobalCellIds (Int64), OwnerRank (Int32: the cell's part), vtkGhostType (UInt8:
//           DUPLICATECELL on the ghost layer).
// A rank reads its own piece with read_partitioned_piece (the index and one .vtu, never the
// whole mesh); read_mesh_file on the index joins the pieces back into the mesh.
#include "parallel/partition.hpp"

#include "mesh/mesh_file.hpp"
#include "mesh/pvtu.hpp"

#include <filesystem>
#include <optional>
#include <vector>

namespace hexshape::parallel {

inline constexpr const char* kOwnerRank = "OwnerRank";

struct PartFigures {
  int own_cells = 0, ghost_cells = 0;
  int nodes = 0, own_nodes = 0;
  int shared_nodes = 0;   // nodes it holds that another piece holds too
  int send_nodes = 0;     // owned nodes sent per exchange, summed over the neighbours
  int receive_nodes = 0;  // nodes held but owned elsewhere
  int neighbours = 0;     // parts it exchanges with
  long halo_bytes() const { return 3 * static_cast<long>(sizeof(double)) * send_nodes; }
};

struct PartitionFigures {
  int parts = 1;
  int cells = 0, nodes = 0;  // of the whole mesh (used nodes)
  int cut_faces = 0;         // METIS's edge cut of the dual graph: faces between parts
  int shared_nodes = 0;      // nodes held by two pieces or more
  std::vector<PartFigures> per_part;
};

// The arrays above for one piece (cell OwnerRank from piece.cell_owner).
template <int K>
mesh::WriteOptions piece_arrays(const Piece<K>& piece);

// Writes every piece (each atomically), then the index (last, atomically); builds one piece at a
// time. Returns the figures of the partition.
template <int K>
PartitionFigures write_partitioned(const std::filesystem::path& index, const mesh::CellMesh<K>& mesh,
                                   const Partition& partition, bool binary = true);

// The figures without writing anything.
template <int K>
PartitionFigures partition_figures(const mesh::CellMesh<K>& mesh, const Partition& partition);

// Piece k as make_piece makes it, from the index and that piece's file alone. Throws InputError
// naming the index line and piece when the file lacks an array or its arrays disagree.
template <int K>
Piece<K> read_partitioned_piece(const std::filesystem::path& index, int k);

// The same when the caller does not know the cell kind: hexes when the piece has any (or when
// `want` is 8), quads otherwise (or when `want` is 4); `want` 0: either.
struct AnyPiece {
  std::optional<Piece<8>> hex;
  std::optional<Piece<4>> quad;
};
AnyPiece read_partitioned_piece_any(const std::filesystem::path& index, int k, int want = 0);

// Whether the index lists the arrays hexshape partition writes (GlobalNodeIds, OwnerRank on
// points and cells, GlobalCellIds and vtkGhostType on cells), so that its pieces can be read
// by read_partitioned_piece.
bool lists_partition_arrays(const mesh::PvtuIndex& index);

}  // namespace hexshape::parallel
