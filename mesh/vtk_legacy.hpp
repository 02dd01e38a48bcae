#pragma once
// Legacy VTK unstructured grids (the "# vtk DataFile" format): ASCII and big-endian binary,
// versions 2.0-4.2 (CELLS n size) and 5.1 (OFFSETS/CONNECTIVITY). Hexes are cell type 12, quads
// type 9; a point scalar (or field array) named `fixed` marks nodes that must not move.
#include "mesh/mesh_file.hpp"

namespace hexshape::mesh {

MeshFile read_vtk_legacy(const std::filesystem::path& path);
MeshFile parse_vtk_legacy(std::string label, std::string content);

template <int K>
void write_vtk_legacy(const std::filesystem::path& path, const CellMesh<K>& mesh,
                      const WriteOptions& options);

}  // namespace hexshape::mesh
