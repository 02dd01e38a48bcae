#pragma once
// The bridge to OpenMesh: quad surface meshes load and save in the surface formats (OBJ, OFF,
// PLY, STL, OM), and the boundary of a hex mesh becomes an OpenMesh quad mesh with
// outward-facing quads, writable as OBJ/OFF. OBJ and OFF are read and written by obj_off.hpp
// (exact doubles; OpenMesh 9 goes through float for them), the others by OpenMesh.
#include "mesh/cell_mesh.hpp"
#include "mesh/mesh_file.hpp"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <filesystem>

namespace hexshape::mesh {

struct SurfaceTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using SurfaceMesh = OpenMesh::PolyMesh_ArrayKernelT<SurfaceTraits>;

bool openmesh_handles(const std::filesystem::path& path);

// Faces with four vertices become quads; other faces are counted as skipped.
MeshFile read_openmesh(const std::filesystem::path& path);
MeshFile to_mesh_file(const SurfaceMesh& surface, const std::string& source);
SurfaceMesh to_surface(const QuadMesh& mesh);
void write_openmesh(const std::filesystem::path& path, const SurfaceMesh& surface);
void write_openmesh(const std::filesystem::path& path, const QuadMesh& mesh);

// The boundary faces of a hex mesh (faces used by one hex), oriented outward, with only the
// nodes they use. `original_ids`, when given, receives each surface vertex's hex-mesh node id.
// Throws InputError when the faces do not form a manifold surface (OpenMesh cannot hold it).
SurfaceMesh boundary_surface(const HexMesh& mesh, std::vector<int>* original_ids = nullptr);

}  // namespace hexshape::mesh
