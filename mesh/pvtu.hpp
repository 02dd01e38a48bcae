#pragma once
// ParaView's partitioned unstructured grid (.pvtu): a small XML index naming the pieces (one .vtu
// each, beside it: <stem>_<k>.vtu) and the arrays every piece carries (PPointData, PCellData).
//
// Reading one piece reads the index and that piece's file only, so a rank never holds the whole
// mesh. Reading the whole file as one mesh (read_pvtu, the format registry's reader) joins the
// pieces by the point array `GlobalNodeIds` and drops the ghost cells (the DUPLICATECELL bit of
// the cell array `vtkGhostType`): nodes are numbered in increasing global id, cells in increasing
// `GlobalCellIds` (piece order without it), so the pieces of a mesh without unused nodes merge
// back into that mesh exactly. A piece seen twice must have the same coordinates everywhere.
#include "mesh/mesh_file.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace hexshape::mesh {

// ParaView's names: global ids of points and cells, and the ghost flags (vtkDataSetAttributes:
// a ghost point is a DUPLICATEPOINT = 1 held but owned elsewhere, a ghost cell a DUPLICATECELL = 1).
inline constexpr const char* kGlobalNodeIds = "GlobalNodeIds";
inline constexpr const char* kGlobalCellIds = "GlobalCellIds";
inline constexpr const char* kGhostType = "vtkGhostType";
inline constexpr std::int64_t kDuplicatePoint = 1, kDuplicateCell = 1;

struct PvtuArray {
  std::string name, type;  // VTK type name: Float64, Int32, Int64, UInt8
  int components = 1;
};

struct PvtuIndex {
  std::filesystem::path path;
  int ghost_level = 0;
  std::vector<PvtuArray> point_arrays, cell_arrays;  // as listed in PPointData / PCellData
  std::vector<std::string> sources;                 // each <Piece Source=...> as written
  std::vector<std::filesystem::path> pieces;        // resolved against the index's folder
  std::vector<int> lines;                           // line of each <Piece> in the index
};

// Throws InputError naming the index and line.
PvtuIndex read_pvtu_index(const std::filesystem::path& path);
// Piece k alone (0-based); errors name the index, the piece's line there and the piece number.
MeshFile read_pvtu_piece(const PvtuIndex& index, int k);
// "<index>:<line>: piece <k> (<source>)", the prefix of errors about piece k.
std::string pvtu_piece_place(const PvtuIndex& index, int k);
// All pieces joined into one mesh (see above).
MeshFile read_pvtu(const std::filesystem::path& path);

// <folder>/<stem>_<k>.vtu for the index <folder>/<stem>.pvtu.
std::filesystem::path pvtu_piece_path(const std::filesystem::path& index, int k);

// The arrays a piece written with these options carries (the fixed flags, the fields, the
// integer arrays), as the index lists them; every piece must carry the same.
template <int K>
std::vector<PvtuArray> pvtu_point_arrays(const CellMesh<K>& piece, const WriteOptions& options);
std::vector<PvtuArray> pvtu_cell_arrays(const WriteOptions& options);

// Writes the index (atomically): call it after every piece is in place.
void write_pvtu_index(const std::filesystem::path& path, int pieces, int ghost_level,
                      const std::vector<PvtuArray>& point_arrays, const std::vector<PvtuArray>& cell_arrays);

// The registry's writer: the mesh as a single piece (<stem>_0.vtu), then the index.
template <int K>
void write_pvtu(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options);

}  // namespace hexshape::mesh
