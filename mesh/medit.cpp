#include "mesh/medit.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/mesh_groups.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/reader_checks.hpp"
#include "mesh/text_format.hpp"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <string>

namespace hexshape::mesh {
namespace {

// Sections whose entries are skipped: (keyword, integers per entry incl. the reference, reals,
// whether the entries are cells, to be counted as skipped).
struct Skip {
  std::string_view keyword;
  int integers;
  int reals;
  bool cells;
};
constexpr Skip kSkipped[] = {
    {"Edges", 3, 0, true},          {"Triangles", 4, 0, true},      {"Tetrahedra", 5, 0, true},
    {"Prisms", 7, 0, true},         {"Pyramids", 6, 0, true},       {"EdgesP2", 4, 0, true},
    {"TrianglesP2", 7, 0, true},    {"TetrahedraP2", 11, 0, true},  {"QuadrilateralsQ2", 10, 0, true},
    {"HexahedraQ2", 28, 0, true},   {"Corners", 1, 0, false},       {"Ridges", 1, 0, false},
    {"RequiredEdges", 1, 0, false}, {"RequiredTriangles", 1, 0, false},
    {"RequiredQuadrilaterals", 1, 0, false}, {"Normals", 0, 3, false}, {"Tangents", 0, 3, false},
    {"NormalAtVertices", 2, 0, false}, {"TangentAtVertices", 2, 0, false}, {"TangentAtEdges", 3, 0, false},
    {"NormalAtTriangleVertices", 3, 0, false}, {"NormalAtQuadrilateralVertices", 3, 0, false},
    {"Identifier", 0, 0, false}};

class Parser {
 public:
  Parser(std::string label, std::string content) : in_(std::move(label), std::move(content)) {}

  MeshFile parse() {
    file_.source = in_.label();
    if (in_.data().rfind("MeshVersion", 0) != 0 && in_.data().find("MeshVersionFormatted") == std::string::npos) {
      if (in_.data().size() >= 4 && in_.data()[0] == 1 && in_.data()[1] == 0)
        in_.fail("binary MEDIT (.meshb) files are not supported; convert to ASCII .mesh");
      in_.fail("not a MEDIT mesh (no MeshVersionFormatted)");
    }
    std::vector<long long> required;
    while (true) {
      skip_comments();
      if (in_.at_end()) break;
      const std::string keyword(in_.token());
      if (iequals(keyword, "End")) break;
      if (iequals(keyword, "MeshVersionFormatted")) {
        in_.integer();
      } else if (iequals(keyword, "Dimension")) {
        dimension_ = in_.integer();
        if (dimension_ != 2 && dimension_ != 3) in_.fail("Dimension must be 2 or 3");
      } else if (iequals(keyword, "Vertices")) {
        vertices();
      } else if (iequals(keyword, "Hexahedra")) {
        cells(file_.hexes, groups_->hex_refs);
      } else if (iequals(keyword, "Quadrilaterals")) {
        cells(file_.quads, groups_->quad_refs);
      } else if (iequals(keyword, "RequiredVertices")) {
        const long long n = count();
        in_.require_tokens(static_cast<std::size_t>(n), "RequiredVertices");
        for (long long i = 0; i < n; ++i) required.push_back(index());
        have_required_ = true;
      } else {
        skip_section(keyword);
      }
    }
    if (!have_vertices_) in_.fail("no Vertices section");
    if (have_required_) {
      file_.fixed.assign(file_.points.cols(), 0);
      for (long long v : required) file_.fixed[v] = 1;
    }
    groups_->num_points = static_cast<std::size_t>(file_.points.cols());
    file_.groups = std::move(groups_);
    return std::move(file_);
  }

 private:
  void skip_comments() {
    while (true) {
      in_.skip_whitespace();
      if (in_.remaining() == 0 || in_.data()[in_.position()] != '#') return;
      in_.line();
    }
  }

  long long count() {
    skip_comments();
    const long long n = in_.integer();
    if (n < 0) in_.fail("negative count");
    return n;
  }

  // A reference number (any integer that fits an int).
  int reference() {
    const long long r = in_.integer();
    if (r < INT32_MIN || r > INT32_MAX) in_.fail("reference number " + std::to_string(r) + " out of range");
    return static_cast<int>(r);
  }

  // MEDIT numbers vertices from 1.
  long long index() {
    skip_comments();
    const long long id = in_.integer();
    if (!have_vertices_) in_.fail("element section before Vertices");
    if (id < 1 || id > file_.points.cols())
      in_.fail("vertex " + std::to_string(id) + " out of range [1, " + std::to_string(file_.points.cols()) + "]");
    return id - 1;
  }

  void vertices() {
    if (have_vertices_) in_.fail("a second Vertices section");
    const long long n = count();
    if (n > INT32_MAX) in_.fail("too many vertices");
    in_.require_tokens(in_.product(static_cast<std::size_t>(n), static_cast<std::size_t>(dimension_ + 1), "Vertices"),
                       "Vertices");
    file_.points.setZero(3, n);
    groups_->vertex_refs.resize(static_cast<std::size_t>(n));
    for (long long i = 0; i < n; ++i) {
      skip_comments();
      for (int d = 0; d < dimension_; ++d) file_.points(d, i) = checked_coordinate(in_, in_.real());
      groups_->vertex_refs[static_cast<std::size_t>(i)] = reference();
    }
    have_vertices_ = true;
  }

  template <std::size_t K>
  void cells(std::vector<std::array<int, K>>& out, std::vector<int>& refs) {
    const long long n = count();
    in_.require_tokens(in_.product(static_cast<std::size_t>(n), K + 1, "element section"), "element section");
    out.reserve(out.size() + n);
    refs.reserve(refs.size() + n);
    for (long long c = 0; c < n; ++c) {
      std::array<int, K> cell;
      for (auto& v : cell) v = static_cast<int>(index());
      refs.push_back(reference());
      if (const int node = repeated_node(cell); node >= 0)
        in_.fail("element " + std::to_string(c + 1) + " uses vertex " + std::to_string(node + 1) + " twice");
      out.push_back(cell);
    }
  }

  void skip_section(const std::string& keyword) {
    for (const Skip& skip : kSkipped) {
      if (!iequals(skip.keyword, keyword)) continue;
      if (skip.keyword == "Identifier") {
        in_.line();
        return;
      }
      const long long n = count();
      const int per = skip.integers + skip.reals;
      const std::size_t tokens = in_.product(static_cast<std::size_t>(n), static_cast<std::size_t>(per), keyword);
      in_.require_tokens(tokens, keyword);
      for (std::size_t i = 0; i < tokens; ++i) in_.token();
      if (skip.cells) file_.other_cells += static_cast<std::size_t>(n);
      return;
    }
    in_.fail("unknown MEDIT section '" + printable(keyword) + "'");
  }

  ByteReader in_;
  MeshFile file_;
  std::shared_ptr<MeshGroups> groups_ = [] {
    auto g = std::make_shared<MeshGroups>();
    g->format = "medit";
    return g;
  }();
  long long dimension_ = 3;
  bool have_vertices_ = false;
  bool have_required_ = false;  // a RequiredVertices section, even an empty one, means flags
};

}  // namespace

MeshFile parse_medit(std::string label, std::string content) {
  return Parser(std::move(label), std::move(content)).parse();
}

MeshFile read_medit(const std::filesystem::path& path) {
  return parse_medit(path.string(), ByteReader::read_file(path));
}

namespace {

// The reference numbers a writer gives a mesh's cells of one kind (`corners`, `count` of them):
// MEDIT's own when the mesh came from a MEDIT file and they still fit, the block id of each cell
// for Exodus and gmsh groups, 0 otherwise.
std::vector<int> cell_references(const MeshGroups* g, int corners, std::size_t count) {
  std::vector<int> refs(count, 0);
  if (!g) return refs;
  if (g->format == "medit") {
    const std::vector<int>& own = corners == 8 ? g->hex_refs : g->quad_refs;
    if (own.size() == count) refs = own;
    return refs;
  }
  if (g->cells_of_kind(corners) != count) return refs;
  for (const CellBlock& b : g->blocks)
    if (b.corners == corners)
      for (std::size_t c = b.first; c < b.first + b.count && c < count; ++c)
        refs[c] = static_cast<int>(std::clamp<long long>(b.id, INT32_MIN, INT32_MAX));
  return refs;
}

template <std::size_t K>
void write_cells(std::ostream& out, const char* keyword, const std::vector<std::array<int, K>>& cells,
                 const std::vector<int>& refs) {
  out << keyword << '\n' << cells.size() << '\n';
  std::string text;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    text.clear();
    for (int v : cells[c]) append_integer(text, v + 1, ' ');
    append_integer(text, refs[c], '\n');
    out << text;
  }
}

}  // namespace

template <int K>
void write_medit(const std::filesystem::path& path, const CellMesh<K>& mesh) {
  const MeshGroups* g = mesh.groups.get();
  if (g && g->num_points != static_cast<std::size_t>(mesh.num_points())) g = nullptr;  // no longer fits
  const bool medit_vertices = g && g->format == "medit" && g->vertex_refs.size() == static_cast<std::size_t>(mesh.num_points());
  AtomicFile file(path);
  std::ostream& out = file.stream();
  std::string text;
  out << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << mesh.num_points() << '\n';
  for (int i = 0; i < mesh.num_points(); ++i) {
    text.clear();
    for (int d = 0; d < 3; ++d) append_real(text, mesh.points(d, i), ' ');
    append_integer(text, medit_vertices ? g->vertex_refs[static_cast<std::size_t>(i)] : 0, '\n');
    out << text;
  }
  write_cells(out, K == 8 ? "Hexahedra" : "Quadrilaterals", mesh.cells, cell_references(g, K, mesh.cells.size()));
  // The cells of the other kind the file came with (a hex mesh's boundary quads).
  if (g) {
    if constexpr (K == 8) {
      if (!g->other_quads.empty())
        write_cells(out, "Quadrilaterals", g->other_quads, cell_references(g, 4, g->other_quads.size()));
    } else {
      if (!g->other_hexes.empty())
        write_cells(out, "Hexahedra", g->other_hexes, cell_references(g, 8, g->other_hexes.size()));
    }
  }
  if (mesh.has_fixed()) {
    int count = 0;
    for (auto f : mesh.fixed) count += f != 0;
    out << "RequiredVertices\n" << count << '\n';
    for (int i = 0; i < mesh.num_points(); ++i)
      if (mesh.fixed[i]) out << i + 1 << '\n';
  }
  out << "End\n";
  file.commit();
}

template void write_medit(const std::filesystem::path&, const CellMesh<8>&);
template void write_medit(const std::filesystem::path&, const CellMesh<4>&);

}  // namespace hexshape::mesh
