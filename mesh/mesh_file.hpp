#pragma once
// What a mesh file holds, independent of its format, and the format dispatch by extension through
// one registry of formats (mesh_formats()): .vtk (legacy, ASCII or binary), .vtu (XML), .mesh
// (MEDIT), .e/.exo/.g (Exodus II), .msh (gmsh 2.2 and 4.1), .pvtu (ParaView's
// partitioned VTU: an index and one .vtu per piece, merged into one mesh), and .obj/.off/.ply/.stl for quad
// surface meshes through OpenMesh. A file may mix cell kinds: hexes and quads are kept, other
// cells are counted and skipped.
#include "mesh/cell_mesh.hpp"
#include "mesh/registry.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hexshape::mesh {

// An integer array per point or per cell (ids, ranks, flags), stored in a VTU file as `type`.
struct IntegerField {
  enum class Type { kUInt8, kInt32, kInt64 };
  std::string name;
  std::vector<std::int64_t> values;
  Type type = Type::kInt64;
};

// The field named `name`, or null.
const IntegerField* find_field(const std::vector<IntegerField>& fields, const std::string& name);

struct MeshFile {
  std::string source;
  Eigen::Matrix3Xd points;
  std::vector<std::array<int, 8>> hexes;
  std::vector<std::array<int, 4>> quads;
  std::vector<std::uint8_t> fixed;  // empty when the file has no `fixed` point flag
  std::size_t other_cells = 0;      // cells of other kinds, skipped
  std::shared_ptr<const MeshGroups> groups;  // Exodus and gmsh: blocks and sets (mesh_groups.hpp)
  // VTU: the one-component integer arrays of PointData and CellData but `fixed` (cell arrays in
  // the file's cell order, over every cell, skipped ones too). Other formats: empty.
  std::vector<IntegerField> point_integers, cell_integers;
};

// A per-cell or per-point array for the writers (ParaView colours by these).
struct Field {
  std::string name;
  std::vector<double> values;
  int components = 1;
};

struct WriteOptions {
  bool binary = true;  // legacy VTK: big-endian binary; VTU: base64 inline. false: ASCII
  std::vector<Field> cell_fields;
  std::vector<Field> point_fields;
  // Written by VTU (and PVTU) only: ids, ranks, ghost flags (other formats ignore them).
  std::vector<IntegerField> cell_integers;
  std::vector<IntegerField> point_integers;
};

// One file format: the extensions it is chosen by (lower case, with the dot) and what it can do;
// a missing function means the format cannot do that (`refusal`, when set, says why).
struct MeshFormat {
  std::vector<std::string> extensions;
  std::function<MeshFile(const std::filesystem::path&)> read;
  std::function<void(const std::filesystem::path&, const HexMesh&, const WriteOptions&)> write_hex;
  std::function<void(const std::filesystem::path&, const QuadMesh&, const WriteOptions&)> write_quad;
  std::string refusal;
};

// Every format, by name ("vtk", "exodus", "gmsh", ...), each with a one-line description.
const Registry<MeshFormat>& mesh_formats();

// The format a path's extension selects, or nullopt.
std::optional<Registry<MeshFormat>::Entry> format_of(const std::filesystem::path& path);

// Reads any supported format, chosen by extension. Throws InputError naming the file (and line).
MeshFile read_mesh_file(const std::filesystem::path& path);

// Marks as fixed the nodes of the node set `name` (Exodus node sets; gmsh physical groups, by
// name) on top of any already fixed. Throws InputError naming the file when it has no such set.
void mark_fixed_nodes(MeshFile& file, const std::string& name);

// The hexes (or quads) of a file as a mesh, all points kept so node ids match the file.
// Throws InputError when the file has none of that kind.
HexMesh take_hex_mesh(MeshFile&& file);
QuadMesh take_quad_mesh(MeshFile&& file);

template <int K>
const std::vector<std::array<int, K>>& cells_of(const MeshFile& file);

// Writes by extension (.vtk, .vtu, .mesh, .e/.exo/.g, .msh; quads also .obj/.off/.ply/.stl),
// atomically. Exodus and gmsh files get back the blocks and sets the mesh was read with.
template <int K>
void write_mesh(const std::filesystem::path& path, const CellMesh<K>& mesh,
                const WriteOptions& options = {});

// "2097 points, 1548 hexes, 0 quads, 12 other cells skipped".
std::string describe(const MeshFile& file);

}  // namespace hexshape::mesh
