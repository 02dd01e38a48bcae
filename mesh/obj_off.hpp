#pragma once
// Wavefront OBJ and Geomview OFF surface meshes, read and written here rather than through
// OpenMesh because OpenMesh 9 (Debian's) parses and prints their coordinates as float: these
// round-trip doubles exactly (shortest decimal form). Faces with four vertices are quads, other
// faces (and OBJ lines and points) are counted as skipped; neither format carries `fixed` flags.
// OBJ: `v x y z [w]`, `f a b c d` with 1-based (or negative, relative) vertex references of the
// forms i, i/t, i//n, i/t/n; vt/vn/vp/o/g/s/usemtl/mtllib/l/p lines are accepted.
// OFF: the plain ASCII form (`OFF`, counts, vertices, faces with 0-based indices).
#include "mesh/mesh_file.hpp"

namespace hexshape::mesh {

MeshFile parse_obj(std::string label, std::string content);
MeshFile parse_off(std::string label, std::string content);
MeshFile read_obj(const std::filesystem::path& path);
MeshFile read_off(const std::filesystem::path& path);

void write_obj(const std::filesystem::path& path, const QuadMesh& mesh);
void write_off(const std::filesystem::path& path, const QuadMesh& mesh);

}  // namespace hexshape::mesh
