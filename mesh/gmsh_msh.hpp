#pragma once
// gmsh .msh files, format 2.2 and 4.1 (and 4.0), ASCII or binary, read and written through the
// gmsh library (libgmsh). Read: linear hexahedra (type 5) and quadrangles (type 3) with their
// entities and physical groups (kept in MeshFile::groups: a block per entity, a node set per
// physical group with the nodes of all its elements); a physical group named `fixed` marks fixed
// nodes. Higher-order hexahedra and quadrangles are refused with one line naming the entity;
// other elements (points, lines, triangles, tetrahedra, ...) are counted and skipped, like the VTK
// readers do. Node tags are renumbered 1..n in tag order; element tags 1..m on write.
//
// The only bytes hexshape itself reads are the header's version (parse_msh_version, fuzzed);
// gmsh parses the rest.
#include "mesh/cell_mesh.hpp"
#include "mesh/mesh_file.hpp"

#include <filesystem>
#include <string_view>

namespace hexshape::mesh {

// The format version of a .msh file from its first bytes ("$MeshFormat\n4.1 0 8\n..."): 2.x or
// 4.x. Throws InputError naming `source` for anything else.
double parse_msh_version(const std::string& source, std::string_view head);

MeshFile read_gmsh(const std::filesystem::path& path);

// Writes the mesh's entities and physical groups back when its groups fit it (as Exodus does),
// else one entity of all cells; format 4.1 unless the groups came from a 2.2 file; binary unless
// options.binary is false. Exodus blocks become entities and physical groups with the block's id
// and name. Atomic.
template <int K>
void write_gmsh(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options);

}  // namespace hexshape::mesh
