#include "mesh/exodus.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "mesh/format_plugins.hpp"
#include "mesh/mesh_groups.hpp"
#include "mesh/reader_checks.hpp"

#include <exodusII.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <mutex>

namespace hexshape::mesh {
namespace {

// The Exodus library keeps its error state and options in globals: one call at a time.
std::mutex& exodus_mutex() {
  static std::mutex m;
  return m;
}

std::string last_exodus_error() {
  const char* msg = nullptr;
  const char* func = nullptr;
  int code = 0;
  ex_get_err(&msg, &func, &code);
  std::string s = msg ? msg : "";
  std::replace(s.begin(), s.end(), '\n', ' ');
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? "error " + std::to_string(code) : s;
}

class ExodusFile {
 public:
  ExodusFile(int id, std::string source) : id_(id), source_(std::move(source)) {}
  ~ExodusFile() {
    if (id_ >= 0) ex_close(id_);
  }
  ExodusFile(const ExodusFile&) = delete;
  ExodusFile& operator=(const ExodusFile&) = delete;
  int id() const { return id_; }
  void check(int status, const std::string& what) const {
    if (status < 0) throw InputError(source_ + ": Exodus: " + what + ": " + last_exodus_error());
  }
  void close() {
    const int id = id_;
    id_ = -1;
    check(ex_close(id), "closing the file");
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(source_ + ": " + what); }

 private:
  int id_;
  std::string source_;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> read_names(const ExodusFile& f, ex_entity_type type, std::size_t count, int length) {
  std::vector<std::vector<char>> buffers(count, std::vector<char>(length + 1, '\0'));
  std::vector<char*> pointers(count);
  for (std::size_t i = 0; i < count; ++i) pointers[i] = buffers[i].data();
  if (count) f.check(ex_get_names(f.id(), type, pointers.data()), "reading names");
  std::vector<std::string> names(count);
  for (std::size_t i = 0; i < count; ++i) names[i] = std::string(buffers[i].data(), strnlen(buffers[i].data(), length));
  return names;
}

std::vector<int64_t> read_ids(const ExodusFile& f, ex_entity_type type, int64_t count) {
  std::vector<int64_t> ids(static_cast<std::size_t>(count));
  if (count) f.check(ex_get_ids(f.id(), type, ids.data()), "reading ids");
  return ids;
}

std::string block_label(int64_t id, const std::string& name) {
  return "element block " + std::to_string(id) + (name.empty() ? "" : " ('" + name + "')");
}

}  // namespace

namespace in_plugin {

MeshFile read_exodus(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(source + ": cannot open (no such file)");
  std::lock_guard lock(exodus_mutex());
  ex_opts(0);  // quiet: errors come back as status codes, read with ex_get_err
  int cpu_word = 8, io_word = 0;
  float version = 0;
  const int id = ex_open(source.c_str(), EX_READ, &cpu_word, &io_word, &version);
  if (id < 0) throw InputError(source + ": not an Exodus II file (" + last_exodus_error() + ")");
  ExodusFile f(id, source);
  f.check(ex_set_int64_status(id, EX_ALL_INT64_API), "setting 64-bit integers");
  const int name_length = std::clamp(static_cast<int>(ex_inquire_int(id, EX_INQ_DB_MAX_USED_NAME_LENGTH)), 32, 256);
  f.check(ex_set_max_name_length(id, name_length), "setting the name length");

  ex_init_params init{};
  f.check(ex_get_init_ext(id, &init), "reading the header");
  if (init.num_dim != 2 && init.num_dim != 3)
    f.fail("spatial dimension " + std::to_string(init.num_dim) + " (expected 2 or 3)");
  if (init.num_nodes < 0 || init.num_nodes >= INT_MAX || init.num_elem < 0 || init.num_elem_blk < 0 ||
      init.num_node_sets < 0 || init.num_side_sets < 0)
    f.fail("header counts out of range");

  MeshFile file;
  file.source = source;
  auto groups = std::make_shared<MeshGroups>();
  groups->format = "exodus";
  groups->num_dim = static_cast<int>(init.num_dim);
  groups->num_points = static_cast<std::size_t>(init.num_nodes);
  const auto n = static_cast<std::size_t>(init.num_nodes);
  {
    std::vector<double> x(n), y(n), z(n, 0.0);
    if (n) f.check(ex_get_coord(id, x.data(), y.data(), init.num_dim == 3 ? z.data() : nullptr), "reading coordinates");
    file.points.resize(3, static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) {
      file.points.col(static_cast<Eigen::Index>(i)) << x[i], y[i], z[i];
      if (!file.points.col(static_cast<Eigen::Index>(i)).allFinite())
        f.fail("node " + std::to_string(i + 1) + ": coordinate is not a finite number");
    }
  }

  const std::vector<int64_t> block_ids = read_ids(f, EX_ELEM_BLOCK, init.num_elem_blk);
  const std::vector<std::string> block_names = read_names(f, EX_ELEM_BLOCK, block_ids.size(), name_length);
  long long element_number = 0;
  for (std::size_t b = 0; b < block_ids.size(); ++b) {
    char topology[MAX_STR_LENGTH + 1] = {};
    int64_t count = 0, per_cell = 0, edges = 0, faces = 0, attributes = 0;
    f.check(ex_get_block(id, EX_ELEM_BLOCK, block_ids[b], topology, &count, &per_cell, &edges, &faces, &attributes),
            "reading " + block_label(block_ids[b], block_names[b]));
    const std::string type = upper(std::string(topology, strnlen(topology, MAX_STR_LENGTH)));
    const bool hex = type.rfind("HEX", 0) == 0 && per_cell == 8;
    const bool quad = (type.rfind("QUAD", 0) == 0 || type.rfind("SHELL", 0) == 0) && per_cell == 4;
    if (count == 0 && !hex && !quad) continue;  // an empty block of another type holds nothing to keep
    if (!hex && !quad)
      f.fail(block_label(block_ids[b], block_names[b]) + " has type " + type + " with " + std::to_string(per_cell) +
             " nodes per element; only HEX8 and QUAD4/SHELL4 blocks can be read (higher-order and other "
             "elements could be inverted by moving their nodes)");
    if (count < 0 || count > init.num_elem - element_number)
      f.fail(block_label(block_ids[b], block_names[b]) + ": element count out of range");
    std::vector<int64_t> conn(static_cast<std::size_t>(count * per_cell));
    if (count) f.check(ex_get_conn(id, EX_ELEM_BLOCK, block_ids[b], conn.data(), nullptr, nullptr),
                       "reading the connectivity of " + block_label(block_ids[b], block_names[b]));
    CellBlock block;
    block.id = block_ids[b];
    block.name = block_names[b];
    block.type = type;
    block.corners = hex ? 8 : 4;
    block.first = hex ? file.hexes.size() : file.quads.size();
    block.count = static_cast<std::size_t>(count);
    auto node = [&](int64_t e, int k) {
      const int64_t v = conn[static_cast<std::size_t>(e * per_cell + k)];
      if (v < 1 || v > init.num_nodes)
        f.fail(block_label(block.id, block.name) + ", element " + std::to_string(e + 1) + ": node " +
               std::to_string(v) + " out of range [1, " + std::to_string(init.num_nodes) + "]");
      return static_cast<int>(v - 1);
    };
    auto check_distinct = [&](const auto& cell, int64_t e) {
      if (const int v = repeated_node(cell); v >= 0)
        f.fail(block_label(block.id, block.name) + ", element " + std::to_string(e + 1) + " uses node " +
               std::to_string(v + 1) + " twice");
    };
    for (int64_t e = 0; e < count; ++e) {
      if (hex) {
        std::array<int, 8> c;
        for (int k = 0; k < 8; ++k) c[k] = node(e, k);
        check_distinct(c, e);
        file.hexes.push_back(c);
      } else {
        std::array<int, 4> c;
        for (int k = 0; k < 4; ++k) c[k] = node(e, k);
        check_distinct(c, e);
        file.quads.push_back(c);
      }
    }
    element_number += count;
    groups->blocks.push_back(std::move(block));
  }

  const std::vector<int64_t> node_set_ids = read_ids(f, EX_NODE_SET, init.num_node_sets);
  const std::vector<std::string> node_set_names = read_names(f, EX_NODE_SET, node_set_ids.size(), name_length);
  for (std::size_t s = 0; s < node_set_ids.size(); ++s) {
    const std::string label = "node set " + std::to_string(node_set_ids[s]);
    int64_t count = 0, factors = 0;
    f.check(ex_get_set_param(id, EX_NODE_SET, node_set_ids[s], &count, &factors), "reading " + label);
    if (count < 0 || count > init.num_nodes) f.fail(label + ": node count out of range");
    std::vector<int64_t> nodes(static_cast<std::size_t>(count));
    if (count) f.check(ex_get_set(id, EX_NODE_SET, node_set_ids[s], nodes.data(), nullptr), "reading " + label);
    NodeSet set{node_set_ids[s], node_set_names[s], {}};
    set.nodes.reserve(nodes.size());
    for (int64_t v : nodes) {
      if (v < 1 || v > init.num_nodes)
        f.fail(label + ": node " + std::to_string(v) + " out of range [1, " + std::to_string(init.num_nodes) + "]");
      set.nodes.push_back(static_cast<int>(v - 1));
    }
    groups->node_sets.push_back(std::move(set));
  }

  const std::vector<int64_t> side_set_ids = read_ids(f, EX_SIDE_SET, init.num_side_sets);
  const std::vector<std::string> side_set_names = read_names(f, EX_SIDE_SET, side_set_ids.size(), name_length);
  for (std::size_t s = 0; s < side_set_ids.size(); ++s) {
    const std::string label = "side set " + std::to_string(side_set_ids[s]);
    int64_t count = 0, factors = 0;
    f.check(ex_get_set_param(id, EX_SIDE_SET, side_set_ids[s], &count, &factors), "reading " + label);
    if (count < 0 || count > 6 * init.num_elem) f.fail(label + ": side count out of range");
    std::vector<int64_t> elements(static_cast<std::size_t>(count)), sides(static_cast<std::size_t>(count));
    if (count) f.check(ex_get_set(id, EX_SIDE_SET, side_set_ids[s], elements.data(), sides.data()), "reading " + label);
    SideSet set{side_set_ids[s], side_set_names[s], {}, {}};
    for (int64_t i = 0; i < count; ++i) {
      const int64_t e = elements[static_cast<std::size_t>(i)], side = sides[static_cast<std::size_t>(i)];
      if (e < 1 || e > element_number)
        f.fail(label + ": element " + std::to_string(e) + " out of range [1, " + std::to_string(element_number) + "]");
      if (side < 1 || side > 6) f.fail(label + ": side " + std::to_string(side) + " out of range [1, 6]");
      set.elements.push_back(e);
      set.sides.push_back(static_cast<int>(side));
    }
    groups->side_sets.push_back(std::move(set));
  }
  f.close();

  if (const NodeSet* fixed = groups->node_set("fixed")) {
    file.fixed.assign(n, 0);
    for (int v : fixed->nodes) file.fixed[static_cast<std::size_t>(v)] = 1;
  }
  file.groups = std::move(groups);
  return file;
}

template <int K>
void write_exodus(const std::filesystem::path& path, const CellMesh<K>& mesh) {
  constexpr int other = K == 8 ? 4 : 8;
  const MeshGroups* g = mesh.groups.get();
  const std::size_t other_count = g ? (K == 8 ? g->other_quads.size() : g->other_hexes.size()) : 0;
  const bool keep = g && g->num_points == static_cast<std::size_t>(mesh.num_points()) &&
                    g->cells_of_kind(K) == mesh.cells.size() && g->cells_of_kind(other) == other_count;

  std::vector<CellBlock> blocks;
  std::vector<NodeSet> node_sets;
  std::vector<SideSet> side_sets;
  if (keep) {
    blocks = g->blocks;
    node_sets = g->node_sets;
    if (g->format == "exodus") side_sets = g->side_sets;
    // Ids from another format (gmsh entity tags repeat across dimensions) are renumbered.
    if (g->format != "exodus")
      for (std::size_t b = 0; b < blocks.size(); ++b) {
        blocks[b].id = static_cast<long long>(b + 1);
        blocks[b].type = blocks[b].corners == 8 ? "HEX8" : "QUAD4";
      }
    if (g->format != "exodus")
      for (std::size_t s = 0; s < node_sets.size(); ++s) node_sets[s].id = static_cast<long long>(s + 1);
  } else {
    blocks.push_back(CellBlock{1, K == 8 ? "hexahedra" : "quadrilaterals", K == 8 ? "HEX8" : "QUAD4", K, 0,
                               mesh.cells.size(), {}});
  }
  if (mesh.has_fixed() && std::none_of(node_sets.begin(), node_sets.end(), [](const NodeSet& s) { return s.name == "fixed"; })) {
    NodeSet fixed{1, "fixed", {}};
    for (const auto& s : node_sets) fixed.id = std::max(fixed.id, s.id + 1);
    for (int v = 0; v < mesh.num_points(); ++v)
      if (mesh.fixed[static_cast<std::size_t>(v)]) fixed.nodes.push_back(v);
    node_sets.push_back(std::move(fixed));
  }
  const bool planar = keep && g->num_dim == 2 && (mesh.points.cols() == 0 || mesh.points.row(2).cwiseAbs().maxCoeff() == 0.0);

  const std::string target = path.string();
  const std::filesystem::path temporary = AtomicFile::temporary_path(path);
  std::lock_guard lock(exodus_mutex());
  ex_opts(0);
  int cpu_word = 8, io_word = 8;
  const int id = ex_create(temporary.c_str(), EX_CLOBBER | EX_ALL_INT64_API, &cpu_word, &io_word);
  if (id < 0) throw InputError(target + ": cannot write (does the folder exist?): " + last_exodus_error());
  struct Cleanup {
    std::filesystem::path file;
    bool done = false;
    ~Cleanup() {
      if (!done) {
        std::error_code ec;
        std::filesystem::remove(file, ec);
      }
    }
  } cleanup{temporary};
  ExodusFile f(id, target);

  std::size_t num_elements = 0;
  for (const auto& b : blocks) num_elements += b.count;
  ex_init_params init{};
  std::snprintf(init.title, sizeof init.title, "%s", "hexshape");
  init.num_dim = planar ? 2 : 3;
  init.num_nodes = mesh.num_points();
  init.num_elem = static_cast<int64_t>(num_elements);
  init.num_elem_blk = static_cast<int64_t>(blocks.size());
  init.num_node_sets = static_cast<int64_t>(node_sets.size());
  init.num_side_sets = static_cast<int64_t>(side_sets.size());
  f.check(ex_put_init_ext(id, &init), "writing the header");

  const auto n = static_cast<std::size_t>(mesh.num_points());
  {
    std::vector<double> x(n), y(n), z(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = mesh.points(0, static_cast<Eigen::Index>(i));
      y[i] = mesh.points(1, static_cast<Eigen::Index>(i));
      z[i] = mesh.points(2, static_cast<Eigen::Index>(i));
    }
    if (n) f.check(ex_put_coord(id, x.data(), y.data(), planar ? nullptr : z.data()), "writing coordinates");
    char cx[] = "x", cy[] = "y", cz[] = "z";
    char* coordinate_names[] = {cx, cy, cz};
    f.check(ex_put_coord_names(id, coordinate_names), "writing coordinate names");
  }

  for (const auto& b : blocks) {
    f.check(ex_put_block(id, EX_ELEM_BLOCK, b.id, b.type.c_str(), static_cast<int64_t>(b.count), b.corners, 0, 0, 0),
            "writing " + block_label(b.id, b.name));
    std::vector<int64_t> conn;
    conn.reserve(b.count * static_cast<std::size_t>(b.corners));
    auto append = [&](const auto& cells) {
      for (std::size_t c = b.first; c < b.first + b.count; ++c)
        for (int v : cells[c]) conn.push_back(v + 1);
    };
    if (b.corners == K) append(mesh.cells);
    else if constexpr (K == 8) append(g->other_quads);
    else append(g->other_hexes);
    if (b.count) f.check(ex_put_conn(id, EX_ELEM_BLOCK, b.id, conn.data(), nullptr, nullptr), "writing " + block_label(b.id, b.name));
  }
  for (const auto& s : node_sets) {
    const std::string label = "writing node set " + std::to_string(s.id);
    f.check(ex_put_set_param(id, EX_NODE_SET, s.id, static_cast<int64_t>(s.nodes.size()), 0), label);
    std::vector<int64_t> nodes(s.nodes.begin(), s.nodes.end());
    for (auto& v : nodes) ++v;
    if (!nodes.empty()) f.check(ex_put_set(id, EX_NODE_SET, s.id, nodes.data(), nullptr), label);
  }
  for (const auto& s : side_sets) {
    const std::string label = "writing side set " + std::to_string(s.id);
    f.check(ex_put_set_param(id, EX_SIDE_SET, s.id, static_cast<int64_t>(s.elements.size()), 0), label);
    std::vector<int64_t> sides(s.sides.begin(), s.sides.end());
    if (!sides.empty()) f.check(ex_put_set(id, EX_SIDE_SET, s.id, s.elements.data(), sides.data()), label);
  }
  auto put_names = [&](ex_entity_type type, auto names_of, std::size_t count) {
    if (count == 0) return;
    std::vector<std::string> names(count);
    std::vector<char*> pointers(count);
    for (std::size_t i = 0; i < count; ++i) {
      names[i] = names_of(i);
      pointers[i] = names[i].data();
    }
    f.check(ex_put_names(id, type, pointers.data()), "writing names");
  };
  put_names(EX_ELEM_BLOCK, [&](std::size_t i) { return blocks[i].name; }, blocks.size());
  put_names(EX_NODE_SET, [&](std::size_t i) { return node_sets[i].name; }, node_sets.size());
  put_names(EX_SIDE_SET, [&](std::size_t i) { return side_sets[i].name; }, side_sets.size());
  f.close();

  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw InputError(target + ": cannot write: " + ec.message());
  cleanup.done = true;
}

}  // namespace in_plugin
}  // namespace hexshape::mesh

// The plugin's entry points (format_plugins.hpp): C names, so that dlsym finds them.
extern "C" {
HEXSHAPE_PLUGIN_EXPORT void hexshape_read_exodus(const std::filesystem::path& path, hexshape::mesh::MeshFile& out) {
  out = hexshape::mesh::in_plugin::read_exodus(path);
}
HEXSHAPE_PLUGIN_EXPORT void hexshape_write_exodus_hex(const std::filesystem::path& path, const hexshape::mesh::HexMesh& mesh) {
  hexshape::mesh::in_plugin::write_exodus(path, mesh);
}
HEXSHAPE_PLUGIN_EXPORT void hexshape_write_exodus_quad(const std::filesystem::path& path, const hexshape::mesh::QuadMesh& mesh) {
  hexshape::mesh::in_plugin::write_exodus(path, mesh);
}
}
