#include "mesh/vtu.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/base64.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/reader_checks.hpp"
#include "mesh/text_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <stdexcept>

namespace hexshape::mesh {
namespace {

constexpr int kVtkQuad = 9;
constexpr int kVtkHex = 12;
constexpr long long kExact = 1LL << 53;  // integers up to this are exact as doubles

template <class T>
void append_raw(std::string& bytes, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  bytes.append(raw, sizeof(T));
}

// The most items per block handed to a thread (1-3 MB of text). Blocks are whole multiples of 3
// items, so that every block but the last encodes to whole base64 groups and the blocks' base64
// joined is the base64 of the whole array.
constexpr std::size_t kBlock = 3 << 16;

// One <DataArray> element; `values` are converted to T.
template <class T, class Values>
void write_array(std::ostream& out, const char* type, const std::string& name, int components,
                 const Values& values, std::size_t count, bool binary) {
  out << "        <DataArray type=\"" << type << "\"";
  if (!name.empty()) out << " Name=\"" << name << "\"";
  out << " NumberOfComponents=\"" << components << "\" format=\"" << (binary ? "binary" : "ascii")
      << "\">\n";
  if (binary) {
    std::string header, text;
    append_raw<std::uint64_t>(header, count * sizeof(T));
    base64_encode(header, text);
    out << text;
    write_in_blocks(out, count, kBlock, 3, [&](std::size_t first, std::size_t last, std::string& block) {
      std::string bytes((last - first) * sizeof(T), '\0');
      for (std::size_t i = first; i < last; ++i) {
        const T v = static_cast<T>(values(i));
        std::memcpy(bytes.data() + (i - first) * sizeof(T), &v, sizeof(T));
      }
      base64_encode(bytes, block);
    });
  } else {
    write_in_blocks(out, count, kBlock, 3, [&](std::size_t first, std::size_t last, std::string& block) {
      append_numbers(block, last - first, [&](char* p, std::size_t k) {
        const std::size_t i = first + k;
        if constexpr (std::is_floating_point_v<T>) return put_number(p, static_cast<double>(values(i)), (i + 1) % 6 == 0 ? '\n' : ' ');
        else return put_number(p, static_cast<long long>(values(i)), (i + 1) % 12 == 0 ? '\n' : ' ');
      });
    });
  }
  out << "\n        </DataArray>\n";
}

void write_integer_arrays(std::ostream& out, const std::vector<IntegerField>& fields, std::size_t count, bool binary) {
  for (const IntegerField& f : fields) {
    if (f.values.size() != count)
      throw std::invalid_argument("VTU array " + f.name + ": " + std::to_string(f.values.size()) + " values for " +
                                  std::to_string(count) + " items");
    const auto value = [&](std::size_t i) { return f.values[i]; };
    switch (f.type) {
      case IntegerField::Type::kUInt8: write_array<std::uint8_t>(out, "UInt8", f.name, 1, value, count, binary); break;
      case IntegerField::Type::kInt32: write_array<std::int32_t>(out, "Int32", f.name, 1, value, count, binary); break;
      case IntegerField::Type::kInt64: write_array<std::int64_t>(out, "Int64", f.name, 1, value, count, binary); break;
    }
  }
}

struct Array {
  std::string type, name, format;
  int components = 1;
  std::size_t at = 0;  // where its <DataArray> starts, for errors about its values
  std::vector<double> values;         // Check::kFinite
  std::vector<long long> integers;  // Check::kInteger
};

// What every value of an array must be.
enum class Check { kFinite, kInteger };

// Where an element's text lies in the file: `begin` at '<', `close` at its '>', `end` just past
// its closing tag (or `close` + 1 when it is self-closing, <Tag/>).
struct Element {
  std::size_t begin = 0, close = 0, end = 0;
  bool empty = false;
};

class Parser {
 public:
  Parser(std::string label, std::string content) : in_(std::move(label), std::move(content)) {}

  MeshFile parse() {
    const std::string& d = in_.data();
    index_tags();
    if (find_tag("<VTKFile") == std::string::npos) in_.fail("not a VTK XML file (no <VTKFile>)");
    if (d.rfind("</VTKFile>") == std::string::npos) {  // from the end, where it is
      in_.seek(d.size());
      in_.fail("the file ends before </VTKFile> (truncated?)");
    }
    auto vtk = attributes_of("VTKFile");
    if (vtk["type"] != "UnstructuredGrid") in_.fail("VTKFile type is not UnstructuredGrid");
    if (vtk.count("compressor")) in_.fail("compressed VTU data is not supported");
    if (vtk.count("byte_order") && vtk["byte_order"] != "LittleEndian")
      in_.fail("big-endian VTU data is not supported");
    if (vtk.count("header_type") && vtk["header_type"] != "UInt64" && vtk["header_type"] != "UInt32")
      in_.fail("header_type must be UInt32 or UInt64");
    header64_ = vtk.count("header_type") && vtk["header_type"] == "UInt64";
    if (find_tag("<AppendedData") != std::string::npos) in_.fail("appended VTU data is not supported");
    auto piece = attributes_of("Piece");
    const long long np = to_count(piece["NumberOfPoints"], "NumberOfPoints");
    const long long nc = to_count(piece["NumberOfCells"], "NumberOfCells");
    if (find_tag("<Piece", find_tag("<Piece") + 1) != std::string::npos) in_.fail("more than one Piece");

    MeshFile file;
    file.source = in_.label();
    const Element points_section = section("Points");
    const Array points = array_in(points_section, "Points", "", np, 3, Check::kFinite);
    file.points = Eigen::Map<const Eigen::Matrix3Xd>(points.values.data(), 3, np);
    // Values of these three were checked to be integers, so the conversions below are exact.
    const Element cells_section = section("Cells");
    const Array offsets = array_in(cells_section, "Cells", "offsets", nc, 1, Check::kInteger);
    const Array types = array_in(cells_section, "Cells", "types", nc, 1, Check::kInteger);
    const long long nconn = nc == 0 ? 0 : offsets.integers.back();
    if (nconn < 0) in_.fail_at(offsets.at, "negative cell offset " + std::to_string(nconn));
    const Array conn = array_in(cells_section, "Cells", "connectivity", nconn, 1, Check::kInteger);
    file.hexes.reserve(static_cast<std::size_t>(std::count(types.integers.begin(), types.integers.end(), kVtkHex)));
    file.quads.reserve(static_cast<std::size_t>(std::count(types.integers.begin(), types.integers.end(), kVtkQuad)));
    long long previous = 0;
    for (long long c = 0; c < nc; ++c) {
      const long long end = offsets.integers[c];
      if (end < previous || end > nconn)
        in_.fail_at(offsets.at, "cell offset " + std::to_string(end) + " out of order (cell " + std::to_string(c) + ")");
      const long long type = types.integers[c];
      const long long size = end - previous;
      auto take = [&](auto& cell) {
        if (size != static_cast<long long>(cell.size()))
          in_.fail_at(offsets.at, "cell " + std::to_string(c) + " of type " + std::to_string(type) + " has " +
                                      std::to_string(size) + " nodes");
        for (std::size_t k = 0; k < cell.size(); ++k) {
          const long long id = conn.integers[previous + k];
          if (id < 0 || id >= np)
            in_.fail_at(conn.at, "cell " + std::to_string(c) + ": node index " + std::to_string(id) + " out of range [0, " +
                                     std::to_string(np) + ")");
          cell[k] = static_cast<int>(id);
        }
        if (const int node = repeated_node(cell); node >= 0) in_.fail_at(conn.at, repeated_node_message(c, node));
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
    const std::optional<Element> point_data = optional_section("PointData");
    if (point_data && find_array(*point_data, "fixed")) {
      const Array fixed = array_in(*point_data, "PointData", "fixed", np, 1, Check::kFinite);
      file.fixed.resize(np);
      for (long long i = 0; i < np; ++i) file.fixed[i] = fixed.values[i] != 0.0;
    }
    file.point_integers = integer_arrays(point_data, "PointData", np);
    file.cell_integers = integer_arrays(optional_section("CellData"), "CellData", nc);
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
    if (v > INT32_MAX) in_.fail(std::string(what) + " is too large");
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

  // The '>' that ends the tag opened at `at`. A '<' before it is an error: looking past it
  // for every one of many broken tags would take quadratic time.
  std::size_t tag_end(std::size_t at) {
    const std::size_t close = in_.data().find_first_of("<>", at + 1);
    if (close == std::string::npos || in_.data()[close] != '>') {
      in_.seek(at);
      in_.fail("unterminated tag");
    }
    return close;
  }

  std::map<std::string, std::string> attributes_of(const char* tag) {
    const std::size_t at = find_tag(std::string("<") + tag);
    if (at == std::string::npos) in_.fail(std::string("no <") + tag + "> element");
    in_.seek(at);
    return parse_attributes(at + std::strlen(tag) + 1, tag_end(at));
  }

  // The first <tag ...> element (followed by a blank, '>' or '/', so <Points> is not <PointData>).
  std::optional<Element> optional_section(const std::string& tag) {
    const std::string& d = in_.data();
    const std::string open = "<" + tag;
    for (std::size_t at = find_tag(open); at != std::string::npos; at = find_tag(open, at + 1)) {
      const std::size_t after = at + open.size();
      if (after < d.size() && d[after] != '>' && d[after] != '/' && !std::isspace(static_cast<unsigned char>(d[after])))
        continue;
      Element e;
      e.begin = at;
      e.close = tag_end(at);
      e.empty = d[e.close - 1] == '/';
      if (e.empty) {
        e.end = e.close + 1;
      } else {
        const std::size_t closing = find_tag("</" + tag, e.close);
        if (closing == std::string::npos) {
          in_.seek(at);
          in_.fail("<" + tag + "> is not closed");
        }
        e.end = closing;
      }
      return e;
    }
    return std::nullopt;
  }

  Element section(const std::string& tag) {
    const std::optional<Element> e = optional_section(tag);
    if (!e) in_.fail("no <" + tag + "> element");
    return *e;
  }

  // The DataArray inside `sec` whose Name is `name` (any name when empty), as the position of
  // its '<'.
  std::optional<std::size_t> find_array(const Element& sec, const std::string& name) {
    if (sec.empty) return std::nullopt;
    for (std::size_t at = find_tag("<DataArray", sec.close); at != std::string::npos && at < sec.end;
         at = find_tag("<DataArray", at + 1)) {
      const std::size_t close = tag_end(at);
      if (name.empty() || parse_attributes(at + 10, close)["Name"] == name) return at;
    }
    return std::nullopt;
  }

  Array array_in(const Element& sec, const char* section, const std::string& name, long long count, int components,
                 Check check) {
    const std::optional<std::size_t> found = find_array(sec, name);
    if (!found) in_.fail(std::string("no DataArray ") + (name.empty() ? "" : "'" + name + "' ") + "in <" + section + ">");
    return array_at(*found, sec, count, components, check);
  }

  // Every one-component integer DataArray of `sec` but `fixed` (read as a flag), by its type:
  // UInt8 stays UInt8, types of up to 32 bits are held as Int32, wider ones as Int64.
  std::vector<IntegerField> integer_arrays(const std::optional<Element>& sec, const char* section, long long count) {
    std::vector<IntegerField> fields;
    if (!sec || sec->empty) return fields;
    for (std::size_t at = find_tag("<DataArray", sec->close); at != std::string::npos && at < sec->end;
         at = find_tag("<DataArray", at + 1)) {
      auto attrs = parse_attributes(at + 10, tag_end(at));
      const std::string& type = attrs["type"];
      const std::string& name = attrs["Name"];
      static const char* const kIntegers[] = {"Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64"};
      if (name.empty() || name == "fixed" || std::find(std::begin(kIntegers), std::end(kIntegers), type) == std::end(kIntegers))
        continue;
      if (attrs.count("NumberOfComponents") && attrs["NumberOfComponents"] != "1") continue;
      if (find_field(fields, name)) {
        in_.seek(at);
        in_.fail(std::string("two DataArrays named '") + printable(name) + "' in <" + section + ">");
      }
      Array a = array_at(at, *sec, count, 1, Check::kInteger);
      IntegerField f;
      f.name = name;
      f.type = type == "UInt8" ? IntegerField::Type::kUInt8
               : type == "UInt32" || type.find("64") != std::string::npos ? IntegerField::Type::kInt64
                                                                           : IntegerField::Type::kInt32;
      f.values.assign(a.integers.begin(), a.integers.end());
      fields.push_back(std::move(f));
    }
    return fields;
  }

  // The DataArray whose '<' is at `at`, inside `sec`.
  Array array_at(std::size_t at, const Element& sec, long long count, int components, Check check) {
    const std::string& d = in_.data();
    const std::size_t close = tag_end(at);
    in_.seek(at);
    auto attrs = parse_attributes(at + 10, close);
    Array a;
    a.at = at;
    a.type = attrs["type"];
    a.name = printable(attrs["Name"]);  // only for messages
    a.format = attrs.count("format") ? attrs["format"] : "ascii";
    const long long announced = attrs.count("NumberOfComponents") ? to_count(attrs["NumberOfComponents"], "NumberOfComponents") : 1;
    if (announced != components)
      in_.fail("DataArray " + a.name + ": expected " + std::to_string(components) + " components");
    a.components = components;
    if (d[close - 1] == '/') in_.fail("DataArray " + a.name + " has no data");
    const std::size_t body_end = find_tag("</DataArray>", close);
    if (body_end == std::string::npos || body_end > sec.end) in_.fail("unterminated <DataArray>");
    in_.seek(close + 1);
    read_values(a, close + 1, body_end,
                in_.product(static_cast<std::size_t>(count), static_cast<std::size_t>(components), "DataArray"), check);
    return a;
  }

  void read_values(Array& a, std::size_t begin, std::size_t end, std::size_t count, Check check) {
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
    if (!type) in_.fail("unknown DataArray type '" + printable(a.type) + "'");
    const std::string what = "DataArray " + a.name;
    auto checked = [&](const ByteReader& at, double v) {
      if (check == Check::kFinite && !std::isfinite(v)) at.fail(what + ": value is not a finite number");
      // Integers beyond 2^53 do not survive as doubles; no mesh needs them.
      if (check == Check::kInteger || !type->real) checked_integral(at, v, what);
      return v;
    };
    // Called only once `count` is known to fit the data (so hostile counts allocate nothing).
    const auto allocate = [&] {
      if (check == Check::kInteger) a.integers.resize(count);
      else a.values.resize(count);
    };
    if (a.format == "ascii") {
      // Integers within 2^53 are what the double the value-by-value loop reads would hold.
      if (count <= (end - begin + 1) / 2) {
        allocate();
        in_.seek(begin);
        if (check == Check::kInteger ? in_.parse_integers(count, a.integers.data(), -kExact, kExact, end, true)
                                     : in_.parse_reals(count, a.values.data(), !type->real, end, true))
          return;
      }
      ByteReader body(in_.label(), d.substr(begin, end - begin), in_.line_number());
      body.require_tokens(count, what);
      allocate();
      for (std::size_t i = 0; i < count; ++i) {
        if (body.at_end())
          body.fail(what + " holds " + std::to_string(i) + " values, expected " + std::to_string(count));
        store(a, i, checked(body, body.real()), check);
      }
      if (!body.at_end()) body.fail("more values than expected in DataArray " + a.name);
      return;
    }
    if (a.format != "binary") in_.fail("DataArray format '" + printable(a.format) + "' is not supported");
    const auto bytes = base64_decode(std::string_view(d).substr(begin, end - begin));
    if (!bytes) in_.fail("invalid base64 data");
    const std::size_t header = header64_ ? 8 : 4;
    if (bytes->size() < header) in_.fail("binary DataArray too short");
    const std::size_t held = bytes->size() - header;
    std::uint64_t announced = 0;
    std::memcpy(&announced, bytes->data(), header);
    if (count > held / static_cast<std::size_t>(type->bytes) || announced != held ||
        held != count * static_cast<std::size_t>(type->bytes))
      in_.fail("binary DataArray " + a.name + " holds " + std::to_string(held) + " bytes (header says " +
               std::to_string(announced) + "), expected " + std::to_string(count) + " values of " +
               std::to_string(type->bytes) + " bytes");
    allocate();
    if (fast_binary(a, bytes->data() + header, count, *type, check)) return;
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
        // An (U)Int64 beyond 2^63 rounds to 2^63 or more: not an index, and not convertible back.
        if (!(v < 0x1p63)) in_.fail("DataArray " + a.name + ": integer out of range");
      }
      store(a, i, checked(in_, v), check);
    }
  }

  // A checked value; integers were checked to be whole numbers in [-2^63, 2^63).
  static void store(Array& a, std::size_t i, double v, Check check) {
    if (check == Check::kInteger) a.integers[i] = static_cast<long long>(v);
    else a.values[i] = v;
  }

  // The binary values of type T converted as the loop in read_values converts them, provided
  // that every one passes its checks (and, as an integer, lies within 2^53, where the double the
  // loop reads it as is exact); false otherwise, and the loop then names the fault.
  template <class T>
  static bool fast_binary_as(Array& a, const char* p, std::size_t count, Check check) {
    const auto n = static_cast<std::ptrdiff_t>(count);
    bool ok = true;
#pragma omp parallel for reduction(&& : ok) if (count > (1 << 16))
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, p + i * static_cast<std::ptrdiff_t>(sizeof(T)), sizeof(T));
      if constexpr (std::is_floating_point_v<T>) {
        const double x = v;
        if (check == Check::kInteger || !std::isfinite(x)) ok = false;  // reals as integers: the loop
        else a.values[i] = x;
      } else {
        if (static_cast<double>(v) > kExact || static_cast<double>(v) < -kExact) {
          ok = false;
        } else if (check == Check::kInteger) {
          a.integers[i] = static_cast<long long>(v);
        } else {
          a.values[i] = static_cast<double>(v);
        }
      }
    }
    return ok;
  }

  template <class Type>
  bool fast_binary(Array& a, const char* p, std::size_t count, const Type& type, Check check) {
    if (type.real) return type.bytes == 4 ? fast_binary_as<float>(a, p, count, check) : fast_binary_as<double>(a, p, count, check);
    switch (type.bytes * (type.is_signed ? 1 : -1)) {
      case 1: return fast_binary_as<std::int8_t>(a, p, count, check);
      case -1: return fast_binary_as<std::uint8_t>(a, p, count, check);
      case 2: return fast_binary_as<std::int16_t>(a, p, count, check);
      case -2: return fast_binary_as<std::uint16_t>(a, p, count, check);
      case 4: return fast_binary_as<std::int32_t>(a, p, count, check);
      case -4: return fast_binary_as<std::uint32_t>(a, p, count, check);
      case 8: return fast_binary_as<std::int64_t>(a, p, count, check);
      default: return fast_binary_as<std::uint64_t>(a, p, count, check);
    }
  }

  // Where every '<' of the file is, so that finding a tag skips long array bodies instead of
  // searching them again for each tag. A file with very many '<' is searched as text instead.
  void index_tags() {
    const std::string& d = in_.data();
    const std::size_t most = d.size() / 64 + 4096;
    for (const char* p = d.data(); (p = static_cast<const char*>(std::memchr(p, '<', d.size() - static_cast<std::size_t>(p - d.data())))); ++p) {
      if (tags_.size() == most) {
        tags_.clear();
        return;
      }
      tags_.push_back(static_cast<std::size_t>(p - d.data()));
    }
    indexed_ = true;
  }

  // The first occurrence of `pattern` (which begins with '<') at or after `from`, as
  // std::string::find would find it.
  std::size_t find_tag(std::string_view pattern, std::size_t from = 0) const {
    const std::string& d = in_.data();
    if (!indexed_) return d.find(pattern, from);
    for (auto it = std::lower_bound(tags_.begin(), tags_.end(), from); it != tags_.end(); ++it)
      if (d.compare(*it, pattern.size(), pattern) == 0) return *it;
    return std::string::npos;
  }

  ByteReader in_;
  bool header64_ = false;
  std::vector<std::size_t> tags_;  // where each '<' is, when indexed_
  bool indexed_ = false;
};

}  // namespace

MeshFile parse_vtu(std::string label, std::string content) {
  return Parser(std::move(label), std::move(content)).parse();
}

MeshFile read_vtu(const std::filesystem::path& path) {
  return parse_vtu(path.string(), ByteReader::read_file(path));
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
  write_integer_arrays(out, options.point_integers, n, bin);
  out << "      </PointData>\n      <CellData"
      << (options.cell_fields.empty() ? std::string() : " Scalars=\"" + options.cell_fields[0].name + "\"")
      << ">\n";
  for (const Field& f : options.cell_fields)
    write_array<double>(out, "Float64", f.name, f.components, [&](std::size_t i) { return f.values[i]; },
                        f.values.size(), bin);
  write_integer_arrays(out, options.cell_integers, m, bin);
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
