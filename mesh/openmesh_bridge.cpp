#include "mesh/openmesh_bridge.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/error.hpp"
#include "mesh/topology.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <cmath>

namespace hexshape::mesh {

bool openmesh_handles(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  for (const char* e : {".obj", ".off", ".ply", ".stl", ".om"})
    if (iequals(ext, e)) return true;
  return false;
}

MeshFile read_openmesh(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": cannot open (no such file)");
  SurfaceMesh surface;
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::read_mesh(surface, path.string(), options))
    throw InputError(path.string() + ": OpenMesh could not read this file");
  return to_mesh_file(surface, path.string());
}

MeshFile to_mesh_file(const SurfaceMesh& surface, const std::string& source) {
  MeshFile file;
  file.source = source;
  file.points.resize(3, static_cast<Eigen::Index>(surface.n_vertices()));
  for (const auto v : surface.vertices()) {
    const auto& p = surface.point(v);
    for (int d = 0; d < 3; ++d) {
      if (!std::isfinite(p[d])) throw InputError(source + ": vertex " + std::to_string(v.idx()) + " has a non-finite coordinate");
      file.points(d, v.idx()) = p[d];
    }
  }
  for (const auto f : surface.faces()) {
    std::array<int, 4> quad{};
    int k = 0;
    for (const auto v : surface.fv_range(f)) {
      if (k < 4) quad[k] = v.idx();
      ++k;
    }
    if (k == 4) file.quads.push_back(quad);
    else ++file.other_cells;
  }
  return file;
}

SurfaceMesh to_surface(const QuadMesh& mesh) {
  SurfaceMesh surface;
  std::vector<SurfaceMesh::VertexHandle> handles(mesh.num_points());
  for (int i = 0; i < mesh.num_points(); ++i)
    handles[i] = surface.add_vertex(SurfaceMesh::Point(mesh.points(0, i), mesh.points(1, i), mesh.points(2, i)));
  for (const auto& q : mesh.cells) {
    const auto f = surface.add_face({handles[q[0]], handles[q[1]], handles[q[2]], handles[q[3]]});
    if (!f.is_valid()) throw InputError("quad mesh is not manifold: OpenMesh cannot store it");
  }
  return surface;
}

void write_openmesh(const std::filesystem::path& path, const SurfaceMesh& surface) {
  const std::filesystem::path temporary = AtomicFile::temporary_path(path);
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::write_mesh(surface, temporary.string(), options, 17)) {
    std::error_code ec;
    std::filesystem::remove(temporary, ec);
    throw InputError(path.string() + ": OpenMesh could not write this file (format or folder?)");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw InputError(path.string() + ": cannot rename into place: " + ec.message());
}

void write_openmesh(const std::filesystem::path& path, const QuadMesh& mesh) {
  write_openmesh(path, to_surface(mesh));
}

SurfaceMesh boundary_surface(const HexMesh& mesh, std::vector<int>* original_ids) {
  const HexTopology topology = build_topology(mesh);
  SurfaceMesh surface;
  std::vector<SurfaceMesh::VertexHandle> handles(mesh.num_points());
  if (original_ids) original_ids->clear();
  for (const auto& face : topology.boundary_faces)
    for (int v : face)
      if (!handles[v].is_valid()) {
        handles[v] = surface.add_vertex(SurfaceMesh::Point(mesh.points(0, v), mesh.points(1, v), mesh.points(2, v)));
        if (original_ids) original_ids->push_back(v);
      }
  for (const auto& face : topology.boundary_faces)
    surface.add_face({handles[face[0]], handles[face[1]], handles[face[2]], handles[face[3]]});
  return surface;
}

}  // namespace hexshape::mesh
