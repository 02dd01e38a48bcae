// GCC 12 sees OpenMesh's VectorT (deliberately uninitialised on default construction) copied
// into its property vectors and warns -Wmaybe-uninitialized from inside the standard headers
// when optimising with sanitizers; the values are always assigned before use.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "mesh/openmesh_bridge.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/error.hpp"
#include "mesh/obj_off.hpp"
#include "mesh/topology.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>

#include <charconv>
#include <cmath>
#include <cstring>

namespace hexshape::mesh {

namespace {

bool has_extension(const std::filesystem::path& path, const char* ext) { return iequals(path.extension().string(), ext); }

// OBJ and OFF go through obj_off.hpp: OpenMesh 9 reads and writes their coordinates as float.
bool exact_text_format(const std::filesystem::path& path) {
  return has_extension(path, ".obj") || has_extension(path, ".off");
}

// OpenMesh reports on its own streams (omlog, omerr); the caller reports errors itself, as one
// line, so they are muted while OpenMesh runs.
class QuietOpenMesh {
 public:
  QuietOpenMesh()
      : log_(::omlog().is_enabled()), out_(::omout().is_enabled()), err_(::omerr().is_enabled()) {
    ::omlog().disable();
    ::omout().disable();
    ::omerr().disable();
  }
  ~QuietOpenMesh() {
    if (log_) ::omlog().enable();
    if (out_) ::omout().enable();
    if (err_) ::omerr().enable();
  }
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;

 private:
  bool log_, out_, err_;
};

// OpenMesh's PLY and OM readers reserve what their headers announce before reading any data,
// so a hostile header could make them allocate without bound: check the element counts against
// the bytes that follow the header first.
void check_ply_counts(const std::filesystem::path& path, const std::string& data) {
  const std::size_t header_end = data.find("end_header");
  if (data.rfind("ply", 0) != 0 || header_end == std::string::npos) return;  // OpenMesh refuses it
  const std::size_t body = data.find('\n', header_end);
  const std::size_t left = body == std::string::npos ? 0 : data.size() - body - 1;
  ByteReader header(path.string(), data.substr(0, header_end));
  bool ascii = true;
  struct Element {
    std::string name;
    unsigned long long count = 0;
    std::size_t bytes = 0;  // at least, per element
  };
  std::vector<Element> elements;
  auto size_of = [](std::string_view type) -> std::size_t {
    for (const char* t : {"char", "uchar", "int8", "uint8"}) if (type == t) return 1;
    for (const char* t : {"short", "ushort", "int16", "uint16"}) if (type == t) return 2;
    for (const char* t : {"int", "uint", "int32", "uint32", "float", "float32"}) if (type == t) return 4;
    for (const char* t : {"double", "float64"}) if (type == t) return 8;
    return 1;
  };
  while (!header.at_end()) {
    const std::string_view line = header.line();
    ByteReader words(path.string(), std::string(line));
    if (words.at_end()) continue;
    const std::string_view keyword = words.token();
    if (keyword == "format" && !words.at_end()) {
      ascii = words.token() == "ascii";
    } else if (keyword == "element" && !words.at_end()) {
      Element e;
      e.name = printable(words.token());
      const std::string_view count = words.at_end() ? std::string_view() : words.token();
      const auto [ptr, ec] = std::from_chars(count.data(), count.data() + count.size(), e.count);
      if (ec != std::errc() || ptr != count.data() + count.size())
        throw InputError(path.string() + ": PLY element " + e.name + " has a bad count");
      elements.push_back(e);
    } else if (keyword == "property" && !elements.empty() && !words.at_end()) {
      const std::string_view type = words.token();
      elements.back().bytes += size_of(type == "list" && !words.at_end() ? words.token() : type);
    }
  }
  for (const Element& e : elements) {
    const std::size_t each = ascii ? 2 : std::max<std::size_t>(e.bytes, 1);
    if (e.count > left / each)
      throw InputError(path.string() + ": PLY header announces " + std::to_string(e.count) + " " + e.name +
                       " elements but only " + std::to_string(left) + " bytes follow it");
  }
}

void check_om_counts(const std::filesystem::path& path, const std::string& data) {
  if (data.size() < 16 || data.rfind("OM", 0) != 0) return;
  for (int k = 0; k < 3; ++k) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 4 + 4 * k, 4);
    if (count > data.size())
      throw InputError(path.string() + ": OM header announces " + std::to_string(count) +
                       " items but the file holds only " + std::to_string(data.size()) + " bytes");
  }
}

}  // namespace

bool openmesh_handles(const std::filesystem::path& path) {
  for (const char* e : {".obj", ".off", ".ply", ".stl", ".om"})
    if (has_extension(path, e)) return true;
  return false;
}

MeshFile read_openmesh(const std::filesystem::path& path) {
  if (has_extension(path, ".obj")) return read_obj(path);
  if (has_extension(path, ".off")) return read_off(path);
  const std::string data = ByteReader::read_file(path);
  if (has_extension(path, ".ply")) check_ply_counts(path, data);
  if (has_extension(path, ".om")) check_om_counts(path, data);
  SurfaceMesh surface;
  OpenMesh::IO::Options options;
  bool ok = false;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::read_mesh(surface, path.string(), options);
  }
  if (!ok) throw InputError(path.string() + ": OpenMesh could not read this file");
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
  QuietOpenMesh quiet;
  for (const auto& q : mesh.cells) {
    const auto f = surface.add_face({handles[q[0]], handles[q[1]], handles[q[2]], handles[q[3]]});
    if (!f.is_valid()) throw InputError("quad mesh is not manifold: OpenMesh cannot store it");
  }
  return surface;
}

void write_openmesh(const std::filesystem::path& path, const SurfaceMesh& surface) {
  if (exact_text_format(path)) {
    MeshFile file = to_mesh_file(surface, path.string());
    if (file.other_cells > 0)
      throw InputError(path.string() + ": " + std::to_string(file.other_cells) +
                       " faces are not quads; OBJ/OFF output takes quad surfaces only");
    return write_openmesh(path, take_quad_mesh(std::move(file)));
  }
  const std::filesystem::path temporary = AtomicFile::temporary_path(path);
  OpenMesh::IO::Options options;
  bool ok = false;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::write_mesh(surface, temporary.string(), options, 17);
  }
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(temporary, ec);
    throw InputError(path.string() + ": OpenMesh could not write this file (format or folder?)");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw InputError(path.string() + ": cannot rename into place: " + ec.message());
  }
}

void write_openmesh(const std::filesystem::path& path, const QuadMesh& mesh) {
  if (has_extension(path, ".obj")) return write_obj(path, mesh);
  if (has_extension(path, ".off")) return write_off(path, mesh);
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
  QuietOpenMesh quiet;
  std::size_t rejected = 0;
  for (const auto& face : topology.boundary_faces)
    rejected += !surface.add_face({handles[face[0]], handles[face[1]], handles[face[2]], handles[face[3]]}).is_valid();
  if (rejected > 0)
    throw InputError("the boundary surface is not manifold: OpenMesh rejected " + std::to_string(rejected) + " of " +
                     std::to_string(topology.boundary_faces.size()) + " boundary faces");
  return surface;
}

}  // namespace hexshape::mesh
