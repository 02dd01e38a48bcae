#pragma once
// MEDIT ASCII meshes (.mesh, as written by Gmsh, MMG, Tetgen and most public hex datasets):
// Vertices, Hexahedra and Quadrilaterals (1-based, same corner order as VTK), other element
// sections skipped and counted. RequiredVertices map to the `fixed` flag. Binary .meshb is not
// read (the error says so). The reference numbers of vertices, hexes and quads travel with the
// mesh in its MeshGroups (format "medit"), and so do the cells of the other kind (a hex mesh's
// boundary Quadrilaterals): the writer puts both back, so read -> optimize -> write keeps the
// boundary quads (same vertex indices: nodes move, nothing is renumbered) and every reference.
// A mesh from another format is written with reference 0 (Exodus/gmsh: the block id of each cell).
#include "mesh/mesh_file.hpp"

namespace hexshape::mesh {

MeshFile read_medit(const std::filesystem::path& path);
MeshFile parse_medit(std::string label, std::string content);

template <int K>
void write_medit(const std::filesystem::path& path, const CellMesh<K>& mesh);

}  // namespace hexshape::mesh
