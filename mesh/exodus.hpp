#pragma once
// Exodus II files (.e, .exo, .g: CUBIT's and Sandia's codes) through the Exodus library itself
// (libexoIIv2c, on netCDF). Read: coordinates (2D files get z = 0), HEX8 element blocks as hexes,
// QUAD4/SHELL4 blocks as quads, node sets and side sets (kept in MeshFile::groups); a node set
// named `fixed` marks fixed nodes. A block of any other type (higher order, tetrahedra, ...) is
// refused with one line naming it: moving its nodes could invert it. Not kept: element
// attributes, variables and time steps, number maps (nodes and elements are numbered 1..n on
// write), distribution factors, QA and info records.
#include "mesh/cell_mesh.hpp"
#include "mesh/mesh_file.hpp"

#include <filesystem>

namespace hexshape::mesh {

MeshFile read_exodus(const std::filesystem::path& path);

// Writes the mesh's blocks and sets back when its groups fit it (same points, same number of
// cells in the blocks of each kind), else one block of all cells; the `fixed` flags become node
// set `fixed` unless the groups already have one. Atomic (temporary file, then rename).
template <int K>
void write_exodus(const std::filesystem::path& path, const CellMesh<K>& mesh);

}  // namespace hexshape::mesh
