#include "mesh/mesh_file.hpp"

#include "mesh/byte_reader.hpp"
#include "mesh/error.hpp"
#include "mesh/medit.hpp"
#include "mesh/openmesh_bridge.hpp"
#include "mesh/vtk_legacy.hpp"
#include "mesh/vtu.hpp"

namespace hexshape::mesh {
namespace {

std::string extension_of(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

template <int K>
CellMesh<K> take(MeshFile&& file, const char* kind) {
  CellMesh<K> mesh;
  auto& cells = [&]() -> std::vector<std::array<int, K>>& {
    if constexpr (K == 8) return file.hexes;
    else return file.quads;
  }();
  if (cells.empty())
    throw InputError(file.source + ": no " + kind + " in this mesh (" + describe(file) + ")");
  mesh.points = std::move(file.points);
  mesh.cells = std::move(cells);
  mesh.fixed = std::move(file.fixed);
  return mesh;
}

}  // namespace

MeshFile read_mesh_file(const std::filesystem::path& path) {
  const std::string ext = extension_of(path);
  if (ext == ".vtk") return read_vtk_legacy(path);
  if (ext == ".vtu") return read_vtu(path);
  if (ext == ".mesh") return read_medit(path);
  if (ext == ".meshb") throw InputError(path.string() + ": binary MEDIT (.meshb) is not supported; use ASCII .mesh");
  if (openmesh_handles(path)) return read_openmesh(path);
  throw InputError(path.string() + ": unknown mesh format '" + ext +
                   "' (expected .vtk, .vtu, .mesh, .obj, .off, .ply or .stl)");
}

HexMesh take_hex_mesh(MeshFile&& file) { return take<8>(std::move(file), "hexahedra"); }
QuadMesh take_quad_mesh(MeshFile&& file) { return take<4>(std::move(file), "quadrilaterals"); }

template <>
const std::vector<std::array<int, 8>>& cells_of<8>(const MeshFile& file) { return file.hexes; }
template <>
const std::vector<std::array<int, 4>>& cells_of<4>(const MeshFile& file) { return file.quads; }

template <int K>
void write_mesh(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options) {
  const std::string ext = extension_of(path);
  if (ext == ".vtk") return write_vtk_legacy(path, mesh, options);
  if (ext == ".vtu") return write_vtu(path, mesh, options);
  if (ext == ".mesh") return write_medit(path, mesh);
  if constexpr (K == 4)
    if (openmesh_handles(path)) return write_openmesh(path, mesh);
  throw InputError(path.string() + ": cannot write format '" + ext + "' (expected .vtk, .vtu or .mesh" +
                   (K == 4 ? ", .obj, .off, .ply or .stl)" : ")"));
}

template void write_mesh(const std::filesystem::path&, const CellMesh<8>&, const WriteOptions&);
template void write_mesh(const std::filesystem::path&, const CellMesh<4>&, const WriteOptions&);

std::string describe(const MeshFile& file) {
  std::string s = std::to_string(file.points.cols()) + " points, " + std::to_string(file.hexes.size()) +
                  " hexes, " + std::to_string(file.quads.size()) + " quads";
  if (file.other_cells) s += ", " + std::to_string(file.other_cells) + " other cells skipped";
  return s;
}

}  // namespace hexshape::mesh
