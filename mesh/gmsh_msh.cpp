#include "mesh/gmsh_msh.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "mesh/format_plugins.hpp"
#include "mesh/mesh_groups.hpp"
#include "mesh/reader_checks.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <set>

namespace hexshape::mesh {
namespace {

constexpr int kQuad = 3, kHex = 5;
// gmsh's higher-order quadrangles and hexahedra (its element type numbers).
bool higher_order_hex_or_quad(int type) {
  for (int t : {10, 12, 16, 17, 36, 37, 38, 47, 56, 57, 58, 59, 60, 61, 62, 63, 64, 65, 66, 67, 68, 69, 70, 71, 72,
                73, 74, 75, 76, 77, 78, 79, 92, 93, 94, 95, 96, 97, 98})
    if (type == t) return true;
  return false;
}

// gmsh holds one global model and is not thread-safe: one call at a time.
std::mutex& gmsh_mutex() {
  static std::mutex m;
  return m;
}

bool gmsh_ready = false;

void ensure_gmsh() {
  if (gmsh_ready) return;
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.Verbosity", 0);
  gmsh_ready = true;
}

// After an error gmsh 4.8 is left unable to read anything (every later file reads as empty):
// start it afresh.
void reset_gmsh() {
  try {
    gmsh::finalize();
  } catch (...) {
  }
  gmsh_ready = false;
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? "unknown error" : s;
}

// Runs a gmsh call; its errors (thrown as std::string or an exception) become one InputError line.
template <class F>
void gmsh_call(const std::string& source, const char* what, F&& f) {
  try {
    f();
  } catch (const InputError&) {
    reset_gmsh();
    throw;
  } catch (const std::string& e) {
    reset_gmsh();
    throw InputError(source + ": gmsh: " + what + ": " + one_line(e));
  } catch (const std::exception& e) {
    reset_gmsh();
    throw InputError(source + ": gmsh: " + what + ": " + one_line(e.what()));
  } catch (...) {
    std::string last;
    gmsh::logger::getLastError(last);
    reset_gmsh();
    throw InputError(source + ": gmsh: " + what + ": " + one_line(last));
  }
}

std::string element_name(int type) {
  std::string name;
  int dim = 0, order = 0, nodes = 0, primary = 0;
  std::vector<double> local;
  try {
    gmsh::model::mesh::getElementProperties(type, name, dim, order, nodes, local, primary);
  } catch (...) {
    name = "type " + std::to_string(type);
  }
  return name;
}

}  // namespace

namespace in_plugin {

MeshFile read_gmsh(const std::filesystem::path& path) {
  const std::string source = path.string();
  double version = 0;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(source + ": cannot open (no such file or no permission)");
    std::string head(256, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    version = parse_msh_version(source, head);
  }

  std::lock_guard lock(gmsh_mutex());
  ensure_gmsh();
  struct Clear {
    ~Clear() {
      try {
        if (gmsh_ready) gmsh::clear();
      } catch (...) {
      }
    }
  } clear_after;
  gmsh_call(source, "reading", [&] {
    gmsh::clear();
    gmsh::open(source);
  });

  MeshFile file;
  file.source = source;
  auto groups = std::make_shared<MeshGroups>();
  groups->format = "gmsh";
  groups->msh_version = version < 3.0 ? 2.2 : 4.1;

  std::vector<std::size_t> tags;
  std::vector<double> coords, parametric;
  gmsh_call(source, "reading nodes", [&] { gmsh::model::mesh::getNodes(tags, coords, parametric, -1, -1, false, false); });
  if (coords.size() != 3 * tags.size()) throw InputError(source + ": gmsh returned inconsistent nodes");
  if (tags.size() >= static_cast<std::size_t>(INT_MAX)) throw InputError(source + ": too many nodes");
  // Node tags in increasing order become indices 0..n-1.
  std::vector<std::size_t> order(tags.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return tags[a] < tags[b]; });
  std::map<std::size_t, int> index;
  file.points.resize(3, static_cast<Eigen::Index>(tags.size()));
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::size_t i = order[k];
    if (k > 0 && tags[order[k - 1]] == tags[i]) throw InputError(source + ": node tag " + std::to_string(tags[i]) + " appears twice");
    index.emplace_hint(index.end(), tags[i], static_cast<int>(k));
    for (int d = 0; d < 3; ++d) {
      const double x = coords[3 * i + static_cast<std::size_t>(d)];
      if (!std::isfinite(x)) throw InputError(source + ": node " + std::to_string(tags[i]) + ": coordinate is not a finite number");
      file.points(d, static_cast<Eigen::Index>(k)) = x;
    }
  }
  groups->num_points = tags.size();
  auto node_index = [&](std::size_t tag, const std::string& where) {
    const auto it = index.find(tag);
    if (it == index.end()) throw InputError(source + ": " + where + ": node " + std::to_string(tag) + " does not exist");
    return it->second;
  };

  gmsh::vectorpair physical;
  gmsh_call(source, "reading physical groups", [&] { gmsh::model::getPhysicalGroups(physical); });
  std::map<std::pair<int, int>, std::string> physical_name;
  for (const auto& dim_tag : physical) {
    // Plain variables, not a structured binding: clang 14 (the fuzz build) cannot capture those.
    const int dim = dim_tag.first, tag = dim_tag.second;
    std::string name;
    gmsh_call(source, "reading physical names", [&] { gmsh::model::getPhysicalName(dim, tag, name); });
    physical_name[{dim, tag}] = name;
    groups->physical_names.push_back({dim, tag, name});
  }

  gmsh::vectorpair entities;
  gmsh_call(source, "reading entities", [&] { gmsh::model::getEntities(entities); });
  for (const auto& dim_tag : entities) {
    const int dim = dim_tag.first, tag = dim_tag.second;
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags, element_nodes;
    gmsh_call(source, "reading elements", [&] { gmsh::model::mesh::getElements(types, element_tags, element_nodes, dim, tag); });
    std::vector<int> entity_physical;
    gmsh_call(source, "reading physical groups", [&] { gmsh::model::getPhysicalGroupsForEntity(dim, tag, entity_physical); });
    const std::string where = (dim == 3 ? "volume " : dim == 2 ? "surface " : dim == 1 ? "curve " : "point ") + std::to_string(tag);
    for (std::size_t t = 0; t < types.size(); ++t) {
      const std::size_t count = element_tags[t].size();
      if (higher_order_hex_or_quad(types[t]))
        throw InputError(source + ": " + where + " has " + std::to_string(count) + " elements of type '" +
                         element_name(types[t]) + "'; only linear hexahedra (5) and quadrangles (3) can be read");
      if (types[t] != kHex && types[t] != kQuad) {
        file.other_cells += count;
        continue;
      }
      const int corners = types[t] == kHex ? 8 : 4;
      if (element_nodes[t].size() != count * static_cast<std::size_t>(corners))
        throw InputError(source + ": " + where + ": gmsh returned inconsistent elements");
      CellBlock block;
      block.id = tag;
      block.type = corners == 8 ? "hexahedron" : "quadrangle";
      block.corners = corners;
      block.first = corners == 8 ? file.hexes.size() : file.quads.size();
      block.count = count;
      block.physical = entity_physical;
      if (!entity_physical.empty()) block.name = physical_name[{dim, entity_physical.front()}];
      for (std::size_t e = 0; e < count; ++e) {
        const std::string element = where + ", element " + std::to_string(element_tags[t][e]);
        auto fill = [&](auto& cell) {
          for (int k = 0; k < corners; ++k) cell[static_cast<std::size_t>(k)] = node_index(element_nodes[t][e * corners + k], element);
          if (const int v = repeated_node(cell); v >= 0)
            throw InputError(source + ": " + element + " uses node " + std::to_string(tags[order[v]]) + " twice");
        };
        if (corners == 8) {
          std::array<int, 8> c;
          fill(c);
          file.hexes.push_back(c);
        } else {
          std::array<int, 4> c;
          fill(c);
          file.quads.push_back(c);
        }
      }
      groups->blocks.push_back(std::move(block));
    }
  }

  for (const auto& dim_tag : physical) {
    const int dim = dim_tag.first, tag = dim_tag.second;
    std::vector<std::size_t> nodes;
    std::vector<double> xyz;
    gmsh_call(source, "reading physical group nodes", [&] { gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, nodes, xyz); });
    NodeSet set{tag, physical_name[{dim, tag}], {}};
    const std::string where = "physical group " + std::to_string(dim) + ":" + std::to_string(tag);
    for (std::size_t v : nodes) set.nodes.push_back(node_index(v, where));
    std::sort(set.nodes.begin(), set.nodes.end());
    set.nodes.erase(std::unique(set.nodes.begin(), set.nodes.end()), set.nodes.end());
    groups->node_sets.push_back(std::move(set));
  }
  if (const NodeSet* fixed = groups->node_set("fixed")) {
    file.fixed.assign(tags.size(), 0);
    for (int v : fixed->nodes) file.fixed[static_cast<std::size_t>(v)] = 1;
  }
  file.groups = std::move(groups);
  return file;
}

template <int K>
void write_gmsh(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options) {
  constexpr int other = K == 8 ? 4 : 8;
  const std::string target = path.string();
  const MeshGroups* g = mesh.groups.get();
  const std::size_t other_count = g ? (K == 8 ? g->other_quads.size() : g->other_hexes.size()) : 0;
  const bool keep = g && g->num_points == static_cast<std::size_t>(mesh.num_points()) &&
                    g->cells_of_kind(K) == mesh.cells.size() && g->cells_of_kind(other) == other_count;
  std::vector<CellBlock> blocks;
  if (keep) {
    blocks = g->blocks;
    if (g->format != "gmsh")
      for (auto& b : blocks) b.physical = {static_cast<int>(b.id)};
  } else {
    blocks.push_back(CellBlock{1, "", "", K, 0, mesh.cells.size(), {}});
  }
  if (mesh.num_points() == 0 || mesh.cells.empty()) throw InputError(target + ": cannot write an empty mesh as .msh");
  for (const auto& b : blocks)
    if (b.id < 1 || b.id > INT_MAX) throw InputError(target + ": block id " + std::to_string(b.id) + " cannot be a gmsh entity tag");

  const std::filesystem::path temporary = AtomicFile::temporary_path(path);
  std::lock_guard lock(gmsh_mutex());
  ensure_gmsh();
  struct Cleanup {
    std::filesystem::path file;
    bool done = false;
    ~Cleanup() {
      try {
        if (gmsh_ready) gmsh::clear();
      } catch (...) {
      }
      if (!done) {
        std::error_code ec;
        std::filesystem::remove(file, ec);
      }
    }
  } cleanup{temporary};

  gmsh_call(target, "writing", [&] {
    gmsh::clear();
    gmsh::model::add("hexshape");
    std::set<std::pair<int, int>> entities;
    for (const auto& b : blocks) {
      const std::pair<int, int> e{b.corners == 8 ? 3 : 2, static_cast<int>(b.id)};
      if (entities.insert(e).second) gmsh::model::addDiscreteEntity(e.first, e.second);
    }
    const auto first = *entities.begin();
    std::vector<std::size_t> node_tags(static_cast<std::size_t>(mesh.num_points()));
    std::vector<double> xyz(3 * node_tags.size());
    for (std::size_t i = 0; i < node_tags.size(); ++i) {
      node_tags[i] = i + 1;
      for (int d = 0; d < 3; ++d) xyz[3 * i + static_cast<std::size_t>(d)] = mesh.points(d, static_cast<Eigen::Index>(i));
    }
    gmsh::model::mesh::addNodes(first.first, first.second, node_tags, xyz);
    std::size_t element = 0;
    bool unassigned = false;
    std::map<std::pair<int, int>, std::vector<int>> physical_entities;
    for (const auto& b : blocks) {
      const int dim = b.corners == 8 ? 3 : 2;
      std::vector<std::size_t> tags(b.count), nodes;
      nodes.reserve(b.count * static_cast<std::size_t>(b.corners));
      auto append = [&](const auto& cells) {
        for (std::size_t c = b.first; c < b.first + b.count; ++c)
          for (int v : cells[c]) nodes.push_back(static_cast<std::size_t>(v) + 1);
      };
      if (b.corners == K) append(mesh.cells);
      else if constexpr (K == 8) append(g->other_quads);
      else append(g->other_hexes);
      for (auto& t : tags) t = ++element;
      gmsh::model::mesh::addElementsByType(static_cast<int>(b.id), b.corners == 8 ? kHex : kQuad, tags, nodes);
      if (b.physical.empty()) unassigned = true;
      for (int p : b.physical) {
        auto& list = physical_entities[{dim, p}];
        if (std::find(list.begin(), list.end(), static_cast<int>(b.id)) == list.end()) list.push_back(static_cast<int>(b.id));
      }
    }
    for (const auto& [key, list] : physical_entities) {
      gmsh::model::addPhysicalGroup(key.first, list, key.second);
      std::string name;
      if (keep && g->format == "gmsh") {
        for (const auto& pn : g->physical_names)
          if (pn.dim == key.first && pn.tag == key.second) name = pn.name;
      } else {
        for (const auto& b : blocks)
          if (b.id == key.second && (b.corners == 8 ? 3 : 2) == key.first) name = b.name;
      }
      if (!name.empty()) gmsh::model::setPhysicalName(key.first, key.second, name);
    }
    gmsh::option::setNumber("Mesh.MshFileVersion", keep && g->format == "gmsh" ? g->msh_version : 4.1);
    gmsh::option::setNumber("Mesh.Binary", options.binary ? 1 : 0);
    gmsh::option::setNumber("Mesh.SaveAll", unassigned ? 1 : 0);
    gmsh::write(temporary.string());
  });
  std::error_code ec;
  if (!std::filesystem::is_regular_file(temporary, ec)) throw InputError(target + ": cannot write (does the folder exist?)");
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw InputError(target + ": cannot write: " + ec.message());
  cleanup.done = true;
}

}  // namespace in_plugin
}  // namespace hexshape::mesh

// The plugin's entry points (format_plugins.hpp): C names, so that dlsym finds them.
extern "C" {
HEXSHAPE_PLUGIN_EXPORT void hexshape_read_gmsh(const std::filesystem::path& path, hexshape::mesh::MeshFile& out) {
  out = hexshape::mesh::in_plugin::read_gmsh(path);
}
HEXSHAPE_PLUGIN_EXPORT void hexshape_write_gmsh_hex(const std::filesystem::path& path, const hexshape::mesh::HexMesh& mesh,
                                                   const hexshape::mesh::WriteOptions& options) {
  hexshape::mesh::in_plugin::write_gmsh(path, mesh, options);
}
HEXSHAPE_PLUGIN_EXPORT void hexshape_write_gmsh_quad(const std::filesystem::path& path, const hexshape::mesh::QuadMesh& mesh,
                                                    const hexshape::mesh::WriteOptions& options) {
  hexshape::mesh::in_plugin::write_gmsh(path, mesh, options);
}
}
