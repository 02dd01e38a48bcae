#include "mesh/vtu.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/base64.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/reader_checks.hpp"
#include "mesh/text_format.hpp"

#include <cstdint>
#include <cstring>
#include <map>

namespace hexshape::mesh {
namespace {

constexpr int kVtkQuad = 9;
constexpr int kVtkHex = 12;

template <class T>
void append_raw(std::string& bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes.append(raw, sizeof(T));
}

// One <DataArray> element; `values` are converted to T.
template <class T, class Values>
void write_array(std::ostream& out, const char* type, const std::string& name, int components,
                 const Values& values, std::size_t count, bool binary) {
  out << "        <DataArray type=\"" << type << "\"";
  if (!name.empty()) out << " Name=\"" << name << "\"";
  out << " NumberOfComponents=\"" << components << "\" format=\"" << (binary ? "binary" : "ascii")
      << "\">\n";
  std::string text;
  if (binary) {
    std::string bytes;
    bytes.reserve(count * sizeof(T));
    for (std::size_t i = 0; i < count; ++i) append_raw<T>(bytes, static_cast<T>(values(i)));
    std::string header;
    append_raw<std::uint64_t>(header, bytes.size());
    base64_encode(header, text);
    base64_encode(bytes, text);
    out << text << '\n';
  } else {
    for (std::size_t i = 0; i < count; ++i) {
      if constexpr (std::is_floating_point_v<T>) {
        append_real(text, static_cast<double>(values(i)), (i + 1) % 6 == 0 ? '\n' : ' ');
      } else {
        text += std::to_string(static_cast<long long>(values(i)));
        text.push_back((i + 1) % 12 == 0 ? '\n' : ' ');
      }
    }
    out << text << '\n';
  }
  out << "        </DataArray>\n";
}

struct Array {
  std::string type, name, format;
  int components = 1;
  std::vector<double> values;
};

class Parser {
 public:
  Parser(std::string label, std::string content) : in_(std::move(label), std::move(content)) {}

  MeshFile parse() {
    const std::string& d = in_.data();
    if (d.find("<VTKFile") == std::string::npos) in_.fail("not a VTK XML file (no <VTKFile>)");
    auto vtk = attributes_of("VTKFile");
    if (vtk["type"] != "UnstructuredGrid") in_.fail("VTKFile type is not UnstructuredGrid");
    if (vtk.count("compressor")) in_.fail("compressed VTU data is not supported");
    if (vtk.count("byte_order") && vtk["byte_order"] != "LittleEndian")
      in_.fail("big-endian VTU data is not supported");
    header64_ = vtk.count("header_type") && vtk["header_type"] == "UInt64";
    if (d.find("<AppendedData") != std::string::npos) in_.fail("appended VTU data is not supported");
    auto piece = attributes_of("Piece");
    const long long np = to_count(piece["NumberOfPoints"], "NumberOfPoints");
    const long long nc = to_count(piece["NumberOfCells"], "NumberOfCells");
    if (d.find("<Piece", d.find("<Piece") + 1) != std::string::npos) in_.fail("more than one Piece");

    MeshFile file;
    file.source = in_.label();
    const Array points = array_in("Points", "", np, 3);
    file.points.resize(3, np);
    for (long long i = 0; i < np; ++i)
      for (int k = 0; k < 3; ++k) file.points(k, i) = checked_coordinate(in_, points.values[3 * i + k]);
    const Array offsets = array_in("Cells", "offsets", nc, 1);
    const Array types = array_in("Cells", "types", nc, 1);
    const long long nconn = nc == 0 ? 0 : static_cast<long long>(offsets.values.back());
    const Array conn = array_in("Cells", "connectivity", nconn, 1);
    long long previous = 0;
    for (long long c = 0; c < nc; ++c) {
      const auto end = static_cast<long long>(offsets.values[c]);
      if (end < previous || end > nconn) in_.fail("cell offsets out of order");
      const int type = static_cast<int>(types.values[c]);
      const long long size = end - previous;
      auto take = [&](auto& cell) {
        if (size != static_cast<long long>(cell.size()))
          in_.fail("cell " + std::to_string(c) + " of type " + std::to_string(type) + " has " +
                   std::to_string(size) + " nodes");
        for (std::size_t k = 0; k < cell.size(); ++k)
          cell[k] = checked_index(in_, static_cast<long long>(conn.values[previous + k]), np);
        check_distinct_nodes(in_, cell, c);
      };
      if (type == kVtkHex) {
        std::array<int, 8> cell;
        take(cell);
        file.hexes.push_back(cell);
      } else if (type == kVtkQuad) {
        std::array<int, 4> cell;
        take(cell);
        file.quads.push_back(cell);
      } else {
        ++file.other_cells;
      }
      previous = end;
    }
    const std::size_t point_data = d.find("<PointData");
    if (point_data != std::string::npos && d.find("Name=\"fixed\"", point_data) != std::string::npos) {
      const Array fixed = array_in("PointData", "fixed", np, 1);
      file.fixed.resize(np);
      for (long long i = 0; i < np; ++i) file.fixed[i] = fixed.values[i] != 0.0;
    }
    return file;
  }

 private:
  long long to_count(const std::string& text, const char* what) {
    ByteReader sub(in_.label(), text.empty() ? std::string("x") : text);
    long long v = -1;
    try {
      v = sub.integer();
    } catch (const InputError&) {
    }
    if (v < 0) in_.fail(std::string(what) + " is missing or not a non-negative integer");
    return v;
  }

  std::map<std::string, std::string> parse_attributes(std::size_t begin, std::size_t end) {
    std::map<std::string, std::string> attrs;
    const std::string& d = in_.data();
    std::size_t i = begin;
    while (i < end) {
      while (i < end && std::isspace(static_cast<unsigned char>(d[i]))) ++i;
      const std::size_t name_begin = i;
      while (i < end && d[i] != '=' && !std::isspace(static_cast<unsigned char>(d[i])) && d[i] != '/') ++i;
      const std::string name = d.substr(name_begin, i - name_begin);
      while (i < end && d[i] != '=' && d[i] != '"') ++i;
      if (i >= end || d[i] != '=') break;
      ++i;
      while (i < end && d[i] != '"' && d[i] != '\'') ++i;
      if (i >= end) break;
      const char quote = d[i++];
      const std::size_t value_begin = i;
      while (i < end && d[i] != quote) ++i;
      attrs[name] = d.substr(value_begin, i - value_begin);
      ++i;
    }
    return attrs;
  }

  std::map<std::string, std::string> attributes_of(const char* tag) {
    const std::string& d = in_.data();
    const std::size_t at = d.find(std::string("<") + tag);
    if (at == std::string::npos) in_.fail(std::string("no <") + tag + "> element");
    const std::size_t close = d.find('>', at);
    if (close == std::string::npos) in_.fail(std::string("unterminated <") + tag + ">");
    return parse_attributes(at + std::strlen(tag) + 1, close);
  }

  // The DataArray inside <section> whose Name is `name` (any name when empty).
  Array array_in(const char* section, const std::string& name, long long count, int components) {
    const std::string& d = in_.data();
    const std::size_t sec = d.find(std::string("<") + section);
    if (sec == std::string::npos) in_.fail(std::string("no <") + section + "> element");
    const std::size_t sec_end = d.find(std::string("</") + section, sec);
    std::size_t at = sec;
    while (true) {
      at = d.find("<DataArray", at + 1);
      if (at == std::string::npos || at > sec_end)
        in_.fail(std::string("no DataArray ") + (name.empty() ? "" : "'" + name + "' ") + "in <" + section + ">");
      const std::size_t close = d.find('>', at);
      if (close == std::string::npos) in_.fail("unterminated <DataArray>");
      auto attrs = parse_attributes(at + 10, close);
      if (!name.empty() && attrs["Name"] != name) continue;
      Array a;
      a.type = attrs["type"];
      a.format = attrs.count("format") ? attrs["format"] : "ascii";
      if (attrs.count("NumberOfComponents")) a.components = static_cast<int>(to_count(attrs["NumberOfComponents"], "NumberOfComponents"));
      if (a.components != components)
        in_.fail("DataArray " + attrs["Name"] + ": expected " + std::to_string(components) + " components");
      const std::size_t body_end = d.find("</DataArray>", close);
      if (body_end == std::string::npos) in_.fail("unterminated <DataArray>");
      in_.seek(close + 1);
      read_values(a, close + 1, body_end, static_cast<std::size_t>(count) * components);
      return a;
    }
  }

  void read_values(Array& a, std::size_t begin, std::size_t end, std::size_t count) {
    const std::string& d = in_.data();
    struct Type {
      const char* name;
      int bytes;
      bool real;
      bool is_signed;
    };
    static constexpr Type kTypes[] = {{"Int8", 1, false, true},   {"UInt8", 1, false, false},
                                      {"Int16", 2, false, true},  {"UInt16", 2, false, false},
                                      {"Int32", 4, false, true},  {"UInt32", 4, false, false},
                                      {"Int64", 8, false, true},  {"UInt64", 8, false, false},
                                      {"Float32", 4, true, true}, {"Float64", 8, true, true}};
    const Type* type = nullptr;
    for (const auto& t : kTypes)
      if (a.type == t.name) type = &t;
    if (!type) in_.fail("unknown DataArray type '" + a.type + "'");
    if (a.format == "ascii") {
      in_.require_room(count, 2, "DataArray");
      ByteReader body(in_.label(), d.substr(begin, end - begin), in_.line_number());
      a.values.resize(count);
      for (std::size_t i = 0; i < count; ++i) a.values[i] = body.real();
      if (!body.at_end()) body.fail("more values than expected in DataArray");
      return;
    }
    if (a.format != "binary") in_.fail("DataArray format '" + a.format + "' is not supported");
    const auto bytes = base64_decode(std::string_view(d).substr(begin, end - begin));
    if (!bytes) in_.fail("invalid base64 data");
    const std::size_t header = header64_ ? 8 : 4;
    if (bytes->size() < header) in_.fail("binary DataArray too short");
    std::uint64_t announced = 0;
    std::memcpy(&announced, bytes->data(), header);
    if (announced != bytes->size() - header || announced != count * static_cast<std::size_t>(type->bytes))
      in_.fail("binary DataArray holds " + std::to_string(bytes->size() - header) + " bytes, expected " +
               std::to_string(count * type->bytes));
    a.values.resize(count);
    const char* p = bytes->data() + header;
    for (std::size_t i = 0; i < count; ++i, p += type->bytes) {
      double v = 0;
      if (type->real) {
        if (type->bytes == 4) { float f; std::memcpy(&f, p, 4); v = f; }
        else std::memcpy(&v, p, 8);
      } else {
        std::uint64_t u = 0;
        std::memcpy(&u, p, type->bytes);
        if (type->is_signed && type->bytes < 8 && (u >> (8 * type->bytes - 1)) & 1)
          u |= ~std::uint64_t(0) << (8 * type->bytes);
        v = type->is_signed ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
      }
      a.values[i] = v;
    }
  }

  ByteReader in_;
  bool header64_ = false;
};

}  // namespace

MeshFile parse_vtu(std::string label, std::string content) {
  return Parser(std::move(label), std::move(content)).parse();
}

MeshFile read_vtu(const std::filesystem::path& path) {
  ByteReader file = ByteReader::from_file(path);
  return parse_vtu(path.string(), file.data());
}

template <int K>
void write_vtu(const std::filesystem::path& path, const CellMesh<K>& mesh, const WriteOptions& options) {
  AtomicFile file(path, true);
  std::ostream& out = file.stream();
  const bool bin = options.binary;
  const std::size_t n = static_cast<std::size_t>(mesh.num_points());
  const std::size_t m = static_cast<std::size_t>(mesh.num_cells());
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
         "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << m << "\">\n";
  out << "      <PointData" << (mesh.has_fixed() ? " Scalars=\"fixed\"" : "") << ">\n";
  if (mesh.has_fixed())
    write_array<std::int32_t>(out, "Int32", "fixed", 1, [&](std::size_t i) { return mesh.fixed[i]; }, n, bin);
  for (const Field& f : options.point_fields)
    write_array<double>(out, "Float64", f.name, f.components, [&](std::size_t i) { return f.values[i]; },
                        f.values.size(), bin);
  out << "      </PointData>\n      <CellData"
      << (options.cell_fields.empty() ? std::string() : " Scalars=\"" + options.cell_fields[0].name + "\"")
      << ">\n";
  for (const Field& f : options.cell_fields)
    write_array<double>(out, "Float64", f.name, f.components, [&](std::size_t i) { return f.values[i]; },
                        f.values.size(), bin);
  out << "      </CellData>\n      <Points>\n";
  write_array<double>(out, "Float64", "Points", 3,
                      [&](std::size_t i) { return mesh.points(static_cast<Eigen::Index>(i % 3), static_cast<Eigen::Index>(i / 3)); },
                      3 * n, bin);
  out << "      </Points>\n      <Cells>\n";
  write_array<std::int64_t>(out, "Int64", "connectivity", 1,
                            [&](std::size_t i) { return mesh.cells[i / K][i % K]; }, K * m, bin);
  write_array<std::int64_t>(out, "Int64", "offsets", 1, [&](std::size_t i) { return K * (i + 1); }, m, bin);
  write_array<std::uint8_t>(out, "UInt8", "types", 1, [&](std::size_t) { return K == 8 ? kVtkHex : kVtkQuad; },
                            m, bin);
  out << "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  file.commit();
}

template void write_vtu(const std::filesystem::path&, const CellMesh<8>&, const WriteOptions&);
template void write_vtu(const std::filesystem::path&, const CellMesh<4>&, const WriteOptions&);

}  // namespace hexshape::mesh
