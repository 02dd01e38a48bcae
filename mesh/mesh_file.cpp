#include "mesh/mesh_file.hpp"

#include "mesh/byte_reader.hpp"
#include "mesh/error.hpp"
#include "mesh/exodus.hpp"
#include "mesh/gmsh_msh.hpp"
#include "mesh/medit.hpp"
#include "mesh/mesh_groups.hpp"
#include "mesh/openmesh_bridge.hpp"
#include "mesh/pvtu.hpp"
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
  if (file.groups) {
    // The blocks of the other kind are written back as they were: keep their cells.
    auto groups = std::make_shared<MeshGroups>(*file.groups);
    if constexpr (K == 8) groups->other_quads = std::move(file.quads);
    else groups->other_hexes = std::move(file.hexes);
    mesh.groups = std::move(groups);
  }
  mesh.points = std::move(file.points);
  mesh.cells = std::move(cells);
  mesh.fixed = std::move(file.fixed);
  return mesh;
}

template <class Mesh>
void write_openmesh_quads(const std::filesystem::path& path, const Mesh& mesh, const WriteOptions&) {
  write_openmesh(path, mesh);
}

std::vector<Registry<MeshFormat>::Entry> format_entries() {
  std::vector<Registry<MeshFormat>::Entry> r;
  auto add = [&](std::string name, std::string description, MeshFormat format) {
    r.push_back({std::move(name), std::move(description), std::move(format)});
  };
  add("vtk", "VTK legacy (.vtk), ASCII or big-endian binary; the `fixed` point scalar marks fixed nodes",
        {{".vtk"}, read_vtk_legacy, write_vtk_legacy<8>, write_vtk_legacy<4>, ""});
  add("vtu", "VTK XML unstructured grid (.vtu), ASCII or base64 inline; the `fixed` point array",
        {{".vtu"}, read_vtu, write_vtu<8>, write_vtu<4>, ""});
  add("pvtu", "ParaView's partitioned VTU (.pvtu: an index and <stem>_<k>.vtu pieces), joined by GlobalNodeIds, ghosts dropped; written as one piece",
        {{".pvtu"}, read_pvtu, write_pvtu<8>, write_pvtu<4>, ""});
  add("medit", "MEDIT ASCII (.mesh); binary .meshb is refused",
        {{".mesh"}, read_medit, [](const auto& p, const HexMesh& m, const WriteOptions&) { write_medit(p, m); },
         [](const auto& p, const QuadMesh& m, const WriteOptions&) { write_medit(p, m); }, ""});
  add("medit-binary", "binary MEDIT (.meshb): not supported, use ASCII .mesh",
        {{".meshb"}, nullptr, nullptr, nullptr, "binary MEDIT (.meshb) is not supported; use ASCII .mesh"});
  add("exodus", "Exodus II (.e, .exo, .g) through libexodusii: HEX8 and QUAD4/SHELL4 blocks, node and side sets",
        {{".e", ".exo", ".g"}, read_exodus, [](const auto& p, const HexMesh& m, const WriteOptions&) { write_exodus(p, m); },
         [](const auto& p, const QuadMesh& m, const WriteOptions&) { write_exodus(p, m); }, ""});
  add("gmsh", "gmsh .msh 2.2 and 4.1, ASCII or binary, through libgmsh: hexahedra, quadrangles, physical groups",
        {{".msh"}, read_gmsh, write_gmsh<8>, write_gmsh<4>, ""});
  add("openmesh", "quad surfaces through OpenMesh (.obj, .off exact; .ply, .stl, .om in float); no flags",
        {{".obj", ".off", ".ply", ".stl", ".om"}, read_openmesh, nullptr, write_openmesh_quads<QuadMesh>, ""});
  return r;
}

std::string extensions_that(bool (*can)(const MeshFormat&)) {
  std::vector<std::string> all;
  for (const auto& e : mesh_formats().entries())
    if (can(e.value))
      for (const auto& x : e.value.extensions) all.push_back(x);
  std::string s;
  for (std::size_t i = 0; i < all.size(); ++i) s += (i == 0 ? "" : i + 1 == all.size() ? " or " : ", ") + all[i];
  return s;
}

}  // namespace

const Registry<MeshFormat>& mesh_formats() {
  static const Registry<MeshFormat> formats("mesh format", format_entries());
  return formats;
}

std::optional<Registry<MeshFormat>::Entry> format_of(const std::filesystem::path& path) {
  const std::string ext = extension_of(path);
  for (auto& e : mesh_formats().entries())
    for (const auto& x : e.value.extensions)
      if (x == ext) return e;
  return std::nullopt;
}

MeshFile read_mesh_file(const std::filesystem::path& path) {
  const auto format = format_of(path);
  if (format && format->value.read) return format->value.read(path);
  if (format && !format->value.refusal.empty()) throw InputError(path.string() + ": " + format->value.refusal);
  throw InputError(path.string() + ": unknown mesh format '" + extension_of(path) + "' (expected " +
                   extensions_that([](const MeshFormat& f) { return bool(f.read); }) + ")");
}

void mark_fixed_nodes(MeshFile& file, const std::string& name) {
  const NodeSet* set = file.groups ? file.groups->node_set(name) : nullptr;
  if (!set) {
    std::string known;
    if (file.groups)
      for (const auto& s : file.groups->node_sets) known += (known.empty() ? "" : ", ") + s.name;
    throw InputError(file.source + ": no node set named '" + name + "' (" +
                     (known.empty() ? std::string("the file has no named node sets") : "node sets: " + known) + ")");
  }
  file.fixed.resize(static_cast<std::size_t>(file.points.cols()), 0);
  for (int v : set->nodes) file.fixed[static_cast<std::size_t>(v)] = 1;
}

const IntegerField* find_field(const std::vector<IntegerField>& fields, const std::string& name) {
  for (const IntegerField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

HexMesh take_hex_mesh(MeshFile&& file) { return take<8>(std::move(file), "hexahedra"); }
QuadMesh take_quad_mesh(MeshFile&& file) { return take<4>(std::move(file), "quadrilaterals"); }

template <>
const std::vector<std::array<int, 8>>& cells_of<8>(const MeshFile& file) { return file.hexes; }
template <>
const std::vector<std::array<int, 4>>& cells_of<4>(const MeshFile& file) { return file.quads; }

template <int K>
void write_mesh(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options) {
  const auto format = format_of(path);
  if (format) {
    if constexpr (K == 8) {
      if (format->value.write_hex) return format->value.write_hex(path, mesh, options);
    } else {
      if (format->value.write_quad) return format->value.write_quad(path, mesh, options);
    }
  }
  throw InputError(path.string() + ": cannot write format '" + extension_of(path) + "' (expected " +
                   (K == 8 ? extensions_that([](const MeshFormat& f) { return bool(f.write_hex); })
                           : extensions_that([](const MeshFormat& f) { return bool(f.write_quad); })) +
                   ")");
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
