#include "mesh/pvtu.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/error.hpp"
#include "mesh/vtu.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <numeric>
#include <sstream>

namespace hexshape::mesh {
namespace {

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string unescaped(const std::string& text) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    bool replaced = false;
    if (text[i] == '&')
      for (const auto& [entity, c] : kEntities)
        if (text.compare(i, std::strlen(entity), entity) == 0) {
          out += c;
          i += std::strlen(entity) - 1;
          replaced = true;
          break;
        }
    if (!replaced) out += text[i];
  }
  return out;
}

// One tag of the index: its name ("Piece", "/PPointData", "?xml"), attributes and place.
struct Tag {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::size_t at = 0;
};

// The tags of a small XML file, in order (comments skipped); fails on an unterminated tag or
// attribute.
std::vector<Tag> tags_of(ByteReader& in) {
  const std::string& d = in.data();
  std::vector<Tag> tags;
  for (std::size_t at = d.find('<'); at != std::string::npos; at = d.find('<', at + 1)) {
    in.seek(at);
    if (d.compare(at, 4, "<!--") == 0) {
      const std::size_t end = d.find("-->", at);
      if (end == std::string::npos) in.fail("unterminated comment");
      at = end;
      continue;
    }
    const std::size_t close = d.find('>', at);
    if (close == std::string::npos) in.fail("unterminated tag");
    Tag tag;
    tag.at = at;
    std::size_t i = at + 1;
    while (i < close && !std::isspace(static_cast<unsigned char>(d[i])) && d[i] != '/') ++i;
    if (i < close && d[i] == '/' && i == at + 1) ++i;
    while (i < close && !std::isspace(static_cast<unsigned char>(d[i])) && d[i] != '/') ++i;
    tag.name = d.substr(at + 1, i - at - 1);
    while (i < close) {
      while (i < close && (std::isspace(static_cast<unsigned char>(d[i])) || d[i] == '/' || d[i] == '?')) ++i;
      if (i >= close) break;
      const std::size_t name_begin = i;
      while (i < close && d[i] != '=' && !std::isspace(static_cast<unsigned char>(d[i]))) ++i;
      const std::string name = d.substr(name_begin, i - name_begin);
      while (i < close && std::isspace(static_cast<unsigned char>(d[i]))) ++i;
      if (i >= close || d[i] != '=') in.fail("attribute " + printable(name) + " has no value");
      ++i;
      while (i < close && std::isspace(static_cast<unsigned char>(d[i]))) ++i;
      if (i >= close || (d[i] != '"' && d[i] != '\'')) in.fail("attribute " + printable(name) + " is not quoted");
      const char quote = d[i++];
      const std::size_t end = d.find(quote, i);
      if (end == std::string::npos || end > close) in.fail("attribute " + printable(name) + " is not closed");
      tag.attributes[name] = unescaped(d.substr(i, end - i));
      i = end + 1;
    }
    tags.push_back(std::move(tag));
  }
  return tags;
}

std::string integer_type_name(IntegerField::Type type) {
  switch (type) {
    case IntegerField::Type::kUInt8: return "UInt8";
    case IntegerField::Type::kInt32: return "Int32";
    case IntegerField::Type::kInt64: return "Int64";
  }
  return "Int64";
}

void list_arrays(std::ostream& out, const char* section, const std::vector<PvtuArray>& arrays) {
  out << "    <" << section << ">\n";
  for (const PvtuArray& a : arrays)
    out << "      <PDataArray type=\"" << a.type << "\" Name=\"" << escaped(a.name) << "\" NumberOfComponents=\""
        << a.components << "\"/>\n";
  out << "    </" << section << ">\n";
}

std::string piece_place(const PvtuIndex& index, int k) { return pvtu_piece_place(index, k); }

struct Node {
  std::int64_t id;
  double x, y, z;
  std::uint8_t fixed;
  int piece;
};

template <int K>
struct KeptCell {
  std::int64_t id;
  std::array<std::int64_t, K> nodes;  // global node ids
  int piece;
};

// The cells of one kind of a piece that are not ghosts, in global node ids, with their id.
template <int K>
void keep_cells(const MeshFile& file, int k, const std::vector<std::int64_t>& node_id, const IntegerField* ghost,
                const IntegerField* cell_id, std::int64_t& next_id, std::vector<KeptCell<K>>& kept,
                std::vector<std::uint8_t>& used) {
  const auto& cells = cells_of<K>(file);
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (ghost && (ghost->values[c] & kDuplicateCell)) continue;
    KeptCell<K> cell;
    cell.id = cell_id ? cell_id->values[c] : next_id++;
    cell.piece = k;
    for (int i = 0; i < K; ++i) {
      cell.nodes[i] = node_id[cells[c][i]];
      used[cells[c][i]] = 1;
    }
    kept.push_back(cell);
  }
}

// Sorts by cell id and renumbers the nodes; a cell id kept twice was a ghost not marked as one.
template <int K>
std::vector<std::array<int, K>> merged_cells(std::vector<KeptCell<K>>& kept, const std::vector<std::int64_t>& ids,
                                             const PvtuIndex& index) {
  std::stable_sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  std::vector<std::array<int, K>> cells(kept.size());
  for (std::size_t c = 0; c < kept.size(); ++c) {
    if (c > 0 && kept[c].id == kept[c - 1].id)
      throw InputError(piece_place(index, kept[c].piece) + ": cell " + kGlobalCellIds + " " + std::to_string(kept[c].id) +
                       " is also in piece " + std::to_string(kept[c - 1].piece) + " and neither is marked as a ghost (" +
                       kGhostType + ")");
    for (int i = 0; i < K; ++i)
      cells[c][i] = static_cast<int>(std::lower_bound(ids.begin(), ids.end(), kept[c].nodes[i]) - ids.begin());
  }
  return cells;
}

}  // namespace

std::string pvtu_piece_place(const PvtuIndex& index, int k) {
  return index.path.string() + ":" + std::to_string(index.lines[k]) + ": piece " + std::to_string(k) + " (" +
         printable(index.sources[k], 80) + ")";
}

PvtuIndex read_pvtu_index(const std::filesystem::path& path) {
  ByteReader in = ByteReader::from_file(path);
  const std::vector<Tag> tags = tags_of(in);
  PvtuIndex index;
  index.path = path;
  auto fail_at = [&](std::size_t at, const std::string& what) {
    in.seek(at);
    in.fail(what);
  };
  const auto vtk = std::find_if(tags.begin(), tags.end(), [](const Tag& t) { return t.name == "VTKFile"; });
  if (vtk == tags.end()) in.fail("not a VTK XML file (no <VTKFile>)");
  if (vtk->attributes.count("type") == 0 || vtk->attributes.at("type") != "PUnstructuredGrid")
    fail_at(vtk->at, "VTKFile type is not PUnstructuredGrid");
  const auto grid = std::find_if(tags.begin(), tags.end(), [](const Tag& t) { return t.name == "PUnstructuredGrid"; });
  if (grid == tags.end()) in.fail("no <PUnstructuredGrid> element");
  if (grid->attributes.count("GhostLevel")) {
    ByteReader level(path.string(), grid->attributes.at("GhostLevel") + " ");
    in.seek(grid->at);
    long long v = -1;
    try {
      v = level.integer();
    } catch (const InputError&) {
    }
    if (v < 0 || v > 1000) fail_at(grid->at, "GhostLevel is not a small non-negative integer");
    index.ghost_level = static_cast<int>(v);
  }
  std::vector<PvtuArray>* section = nullptr;
  for (const Tag& t : tags) {
    if (t.name == "PPointData") section = &index.point_arrays;
    else if (t.name == "PCellData") section = &index.cell_arrays;
    else if (t.name == "/PPointData" || t.name == "/PCellData" || t.name == "PPoints") section = nullptr;
    else if (t.name == "PDataArray" && section) {
      PvtuArray a;
      a.name = t.attributes.count("Name") ? t.attributes.at("Name") : "";
      a.type = t.attributes.count("type") ? t.attributes.at("type") : "";
      if (t.attributes.count("NumberOfComponents")) {
        const std::string& text = t.attributes.at("NumberOfComponents");
        if (text.empty() || text.size() > 3 || !std::all_of(text.begin(), text.end(), ::isdigit))
          fail_at(t.at, "NumberOfComponents is not a small integer");
        a.components = std::stoi(text);
      }
      section->push_back(std::move(a));
    } else if (t.name == "Piece") {
      if (t.attributes.count("Source") == 0 || t.attributes.at("Source").empty())
        fail_at(t.at, "<Piece> has no Source");
      const std::string& source = t.attributes.at("Source");
      const std::filesystem::path p(source);
      index.sources.push_back(source);
      index.pieces.push_back(p.is_absolute() ? p : path.parent_path() / p);
      in.seek(t.at);
      index.lines.push_back(in.line_number());
    }
  }
  if (index.pieces.empty()) fail_at(grid->at, "no <Piece Source=...> in <PUnstructuredGrid>");
  return index;
}

MeshFile read_pvtu_piece(const PvtuIndex& index, int k) {
  if (k < 0 || k >= static_cast<int>(index.pieces.size()))
    throw InputError(index.path.string() + ": no piece " + std::to_string(k) + " (the index lists " +
                     std::to_string(index.pieces.size()) + ")");
  try {
    return read_vtu(index.pieces[k]);
  } catch (const InputError& e) {
    throw InputError(piece_place(index, k) + ": " + e.what());
  }
}

MeshFile read_pvtu(const std::filesystem::path& path) {
  const PvtuIndex index = read_pvtu_index(path);
  const int pieces = static_cast<int>(index.pieces.size());
  std::vector<Node> nodes;
  std::vector<KeptCell<8>> hexes;
  std::vector<KeptCell<4>> quads;
  MeshFile merged;
  merged.source = path.string();
  bool any_fixed = false;
  std::int64_t next_cell = 0;
  for (int k = 0; k < pieces; ++k) {
    MeshFile file = read_pvtu_piece(index, k);
    const auto fail = [&](const std::string& what) { throw InputError(piece_place(index, k) + ": " + what); };
    const std::size_t np = static_cast<std::size_t>(file.points.cols());
    const IntegerField* ids = find_field(file.point_integers, kGlobalNodeIds);
    if (!ids && pieces > 1)
      fail(std::string("no point array ") + kGlobalNodeIds + " (needed to join the pieces)");
    std::vector<std::int64_t> node_id(np);
    if (ids) node_id = ids->values;
    else std::iota(node_id.begin(), node_id.end(), std::int64_t{0});
    const IntegerField* ghost = find_field(file.cell_integers, kGhostType);
    const IntegerField* cell_id = find_field(file.cell_integers, kGlobalCellIds);
    const int kinds = !file.hexes.empty() + !file.quads.empty() + (file.other_cells > 0);
    if ((ghost || cell_id) && kinds > 1) fail("cell arrays over cells of more than one kind are not supported");
    if (!ghost && !cell_id) merged.other_cells += file.other_cells;
    std::vector<std::uint8_t> used(np, 0);
    keep_cells<8>(file, k, node_id, ghost, cell_id, next_cell, hexes, used);
    keep_cells<4>(file, k, node_id, ghost, cell_id, next_cell, quads, used);
    any_fixed = any_fixed || !file.fixed.empty();
    for (std::size_t v = 0; v < np; ++v)
      if (used[v])
        nodes.push_back({node_id[v], file.points(0, static_cast<Eigen::Index>(v)), file.points(1, static_cast<Eigen::Index>(v)),
                         file.points(2, static_cast<Eigen::Index>(v)), file.fixed.empty() ? std::uint8_t{0} : file.fixed[v], k});
  }
  std::stable_sort(nodes.begin(), nodes.end(), [](const Node& a, const Node& b) { return a.id < b.id; });
  std::vector<std::int64_t> ids;
  ids.reserve(nodes.size());
  std::vector<std::size_t> first;  // the first record of each id
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!ids.empty() && ids.back() == nodes[i].id) {
      const Node& a = nodes[first.back()];
      const Node& b = nodes[i];
      if (a.x != b.x || a.y != b.y || a.z != b.z)
        throw InputError(piece_place(index, b.piece) + ": node " + kGlobalNodeIds + " " + std::to_string(b.id) +
                         " is not where piece " + std::to_string(a.piece) + " has it");
      continue;
    }
    ids.push_back(nodes[i].id);
    first.push_back(i);
  }
  merged.points.resize(3, static_cast<Eigen::Index>(ids.size()));
  if (any_fixed) merged.fixed.assign(ids.size(), 0);
  for (std::size_t v = 0; v < ids.size(); ++v) {
    const Node& n = nodes[first[v]];
    merged.points.col(static_cast<Eigen::Index>(v)) << n.x, n.y, n.z;
    if (any_fixed) merged.fixed[v] = n.fixed;
  }
  nodes = {};
  merged.hexes = merged_cells(hexes, ids, index);
  merged.quads = merged_cells(quads, ids, index);
  return merged;
}

std::filesystem::path pvtu_piece_path(const std::filesystem::path& index, int k) {
  return index.parent_path() / (index.stem().string() + "_" + std::to_string(k) + ".vtu");
}

template <int K>
std::vector<PvtuArray> pvtu_point_arrays(const CellMesh<K>& piece, const WriteOptions& options) {
  std::vector<PvtuArray> arrays;
  if (piece.has_fixed()) arrays.push_back({"fixed", "Int32", 1});
  for (const Field& f : options.point_fields) arrays.push_back({f.name, "Float64", f.components});
  for (const IntegerField& f : options.point_integers) arrays.push_back({f.name, integer_type_name(f.type), 1});
  return arrays;
}

std::vector<PvtuArray> pvtu_cell_arrays(const WriteOptions& options) {
  std::vector<PvtuArray> arrays;
  for (const Field& f : options.cell_fields) arrays.push_back({f.name, "Float64", f.components});
  for (const IntegerField& f : options.cell_integers) arrays.push_back({f.name, integer_type_name(f.type), 1});
  return arrays;
}

void write_pvtu_index(const std::filesystem::path& path, int pieces, int ghost_level,
                      const std::vector<PvtuArray>& point_arrays, const std::vector<PvtuArray>& cell_arrays) {
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n  <PUnstructuredGrid GhostLevel=\""
      << ghost_level << "\">\n";
  list_arrays(out, "PPointData", point_arrays);
  list_arrays(out, "PCellData", cell_arrays);
  out << "    <PPoints>\n      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
  for (int k = 0; k < pieces; ++k)
    out << "    <Piece Source=\"" << escaped(pvtu_piece_path(path, k).filename().string()) << "\"/>\n";
  out << "  </PUnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(path, out.str());
}

template <int K>
void write_pvtu(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options) {
  write_vtu(pvtu_piece_path(path, 0), mesh, options);
  write_pvtu_index(path, 1, 0, pvtu_point_arrays(mesh, options), pvtu_cell_arrays(options));
}

template std::vector<PvtuArray> pvtu_point_arrays(const CellMesh<8>&, const WriteOptions&);
template std::vector<PvtuArray> pvtu_point_arrays(const CellMesh<4>&, const WriteOptions&);
template void write_pvtu(const std::filesystem::path&, const CellMesh<8>&, const WriteOptions&);
template void write_pvtu(const std::filesystem::path&, const CellMesh<4>&, const WriteOptions&);

}  // namespace hexshape::mesh
