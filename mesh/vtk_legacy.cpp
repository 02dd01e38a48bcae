#include "mesh/vtk_legacy.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/reader_checks.hpp"
#include "mesh/text_format.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <span>
#include <string>

namespace hexshape::mesh {
namespace {

constexpr int kVtkQuad = 9;
constexpr int kVtkHex = 12;

enum class Scalar { kBit, kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kInt64, kUInt64, kFloat, kDouble };

Scalar parse_scalar(ByteReader& in, std::string_view name) {
  struct Entry {
    std::string_view name;
    Scalar scalar;
  };
  static constexpr Entry kTable[] = {
      {"bit", Scalar::kBit},          {"char", Scalar::kInt8},        {"signed_char", Scalar::kInt8},
      {"unsigned_char", Scalar::kUInt8}, {"short", Scalar::kInt16},   {"unsigned_short", Scalar::kUInt16},
      {"int", Scalar::kInt32},        {"unsigned_int", Scalar::kUInt32}, {"long", Scalar::kInt64},
      {"unsigned_long", Scalar::kUInt64}, {"vtktypeint64", Scalar::kInt64},
      {"vtktypeuint64", Scalar::kUInt64}, {"vtkidtype", Scalar::kInt64},
      {"float", Scalar::kFloat},      {"double", Scalar::kDouble}};
  for (const auto& e : kTable)
    if (iequals(e.name, name)) return e.scalar;
  in.fail("unknown data type '" + printable(name) + "'");
}

std::size_t scalar_bytes(Scalar s) {
  switch (s) {
    case Scalar::kBit: return 0;
    case Scalar::kInt8: case Scalar::kUInt8: return 1;
    case Scalar::kInt16: case Scalar::kUInt16: return 2;
    case Scalar::kInt32: case Scalar::kUInt32: case Scalar::kFloat: return 4;
    default: return 8;
  }
}

class Parser {
 public:
  Parser(std::string label, std::string content) : in_(std::move(label), std::move(content)) {}

  MeshFile parse() {
    file_.source = in_.label();
    header();
    while (!in_.at_end()) section();
    if (!have_points_) in_.fail("no POINTS section");
    if (!have_cells_) in_.fail("no CELLS section");
    if (!have_types_) in_.fail("no CELL_TYPES section");
    assemble();
    return std::move(file_);
  }

 private:
  void header() {
    const std::string_view first = in_.line();
    if (first.rfind("# vtk DataFile", 0) != 0) in_.fail("not a legacy VTK file (no '# vtk DataFile' header)");
    in_.line();  // title
    const std::string_view mode = in_.token();
    if (iequals(mode, "BINARY")) {
      binary_ = true;
    } else if (!iequals(mode, "ASCII")) {
      in_.fail("expected ASCII or BINARY, found '" + printable(mode) + "'");
    }
    in_.line();
    if (!iequals(in_.token(), "DATASET")) in_.fail("expected DATASET");
    const std::string_view kind = in_.token();
    if (!iequals(kind, "UNSTRUCTURED_GRID"))
      in_.fail("dataset " + printable(kind) + " is not supported (only UNSTRUCTURED_GRID)");
    in_.line();
  }

  std::size_t count(std::string_view what) {
    const long long n = in_.integer();
    if (n < 0) in_.fail(std::string(what) + ": negative count");
    return static_cast<std::size_t>(n);
  }

  std::size_t num_cells() const { return cell_offsets_.empty() ? 0 : cell_offsets_.size() - 1; }

  // After a keyword line in a binary file the data starts right after its newline.
  void end_keyword_line() {
    const std::string_view rest = in_.line();
    if (!rest.empty() && binary_) in_.fail("unexpected text after keyword: '" + printable(rest) + "'");
  }

  double read_real(Scalar s) {
    if (!binary_) return in_.real();
    switch (s) {
      case Scalar::kFloat: return std::bit_cast<float>(in_.big_endian<std::uint32_t>());
      case Scalar::kDouble: return std::bit_cast<double>(in_.big_endian<std::uint64_t>());
      default: return static_cast<double>(read_integer(s));
    }
  }

  long long read_integer(Scalar s) {
    if (!binary_) {
      if (s == Scalar::kFloat || s == Scalar::kDouble) return checked_integral(in_, in_.real(), "integer data");
      return in_.integer();
    }
    switch (s) {
      case Scalar::kInt8: return static_cast<std::int8_t>(in_.big_endian<std::uint8_t>());
      case Scalar::kUInt8: return in_.big_endian<std::uint8_t>();
      case Scalar::kInt16: return static_cast<std::int16_t>(in_.big_endian<std::uint16_t>());
      case Scalar::kUInt16: return in_.big_endian<std::uint16_t>();
      case Scalar::kInt32: return static_cast<std::int32_t>(in_.big_endian<std::uint32_t>());
      case Scalar::kUInt32: return in_.big_endian<std::uint32_t>();
      case Scalar::kInt64: return static_cast<long long>(in_.big_endian<std::uint64_t>());
      case Scalar::kUInt64: {
        const std::uint64_t v = in_.big_endian<std::uint64_t>();
        if (v > static_cast<std::uint64_t>(INT64_MAX)) in_.fail("integer out of range");
        return static_cast<long long>(v);
      }
      case Scalar::kFloat: case Scalar::kDouble: return checked_integral(in_, read_real(s), "integer data");
      case Scalar::kBit: break;
    }
    in_.fail("bit arrays are only supported as point flags");
  }

  // Errors about what a keyword line announces name that line.
  [[noreturn]] void fail_header(const std::string& what) const { in_.fail_at(header_at_, what); }

  std::size_t product(std::size_t a, std::size_t b, std::string_view what) const {
    if (b != 0 && a > SIZE_MAX / b) fail_header(std::string(what) + ": size too large");
    return a * b;
  }

  // Fails unless `values` values of type `s` can still follow.
  void require(std::size_t values, Scalar s, std::string_view what) {
    const bool room = binary_ ? in_.has_room(values, std::max<std::size_t>(scalar_bytes(s), 1)) : in_.has_tokens(values);
    if (!room) fail_header(ByteReader::too_short(what, values));
  }

  // Reads `n` values of a point or cell array, keeping them only when `keep` is given (and then
  // checking that each is finite).
  void values(std::size_t n, Scalar s, std::vector<double>* keep, std::string_view what) {
    if (binary_ && s == Scalar::kBit) {
      const std::size_t bytes = n / 8 + (n % 8 != 0);
      if (!in_.has_room(bytes, 1)) fail_header(ByteReader::too_short(what, n));
      const std::size_t start = in_.position();
      if (keep) {
        keep->resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const auto byte = static_cast<unsigned char>(in_.data()[start + i / 8]);
          (*keep)[i] = (byte >> (7 - i % 8)) & 1;
        }
      }
      in_.skip_bytes(bytes);
      return;
    }
    require(n, s, what);
    if (!keep) {
      if (binary_) {
        in_.skip_bytes(n * scalar_bytes(s));  // require() bounds the product by the bytes left
      } else {
        for (std::size_t i = 0; i < n; ++i) in_.token();
      }
      return;
    }
    keep->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      (*keep)[i] = s == Scalar::kBit ? static_cast<double>(in_.integer()) : read_real(s);
      if (!std::isfinite((*keep)[i])) in_.fail(std::string(what) + ": value " + std::to_string(i) + " is not a finite number");
    }
  }

  void section() {
    in_.skip_whitespace();
    header_at_ = in_.position();
    const std::string keyword(in_.token());
    if (iequals(keyword, "POINTS")) return points();
    if (iequals(keyword, "CELLS")) return cells();
    if (iequals(keyword, "CELL_TYPES")) return cell_types();
    if (iequals(keyword, "POINT_DATA")) {
      attribute_size_ = count("POINT_DATA");
      if (have_points_ && attribute_size_ != static_cast<std::size_t>(file_.points.cols()))
        fail_header("POINT_DATA " + std::to_string(attribute_size_) + " does not match POINTS " +
                 std::to_string(file_.points.cols()));
      point_mode_ = true;
      return end_keyword_line();
    }
    if (iequals(keyword, "CELL_DATA")) {
      attribute_size_ = count("CELL_DATA");
      if (have_cells_ && attribute_size_ != num_cells())
        fail_header("CELL_DATA " + std::to_string(attribute_size_) + " does not match CELLS " +
                 std::to_string(num_cells()));
      point_mode_ = false;
      return end_keyword_line();
    }
    if (iequals(keyword, "SCALARS")) return scalars();
    if (iequals(keyword, "VECTORS") || iequals(keyword, "NORMALS")) return attribute(3);
    if (iequals(keyword, "TENSORS")) return attribute(9);
    if (iequals(keyword, "TEXTURE_COORDINATES")) {
      in_.token();
      const std::size_t dim = count("TEXTURE_COORDINATES");
      return attribute_data(dim, parse_scalar(in_, in_.token()));
    }
    if (iequals(keyword, "COLOR_SCALARS")) {
      in_.token();
      const std::size_t dim = count("COLOR_SCALARS");
      return attribute_data(dim, binary_ ? Scalar::kUInt8 : Scalar::kFloat);
    }
    if (iequals(keyword, "LOOKUP_TABLE")) {
      in_.token();
      const std::size_t size = count("LOOKUP_TABLE");
      end_keyword_line();
      return values(product(4, size, "LOOKUP_TABLE"), binary_ ? Scalar::kUInt8 : Scalar::kFloat, nullptr,
                    "LOOKUP_TABLE");
    }
    if (iequals(keyword, "FIELD")) return field();
    if (iequals(keyword, "METADATA")) return metadata();
    if (iequals(keyword, "GLOBAL_IDS") || iequals(keyword, "PEDIGREE_IDS")) return attribute(1);
    in_.fail("unknown section '" + printable(keyword) + "'");
  }

  void points() {
    if (have_points_) in_.fail("a second POINTS section");
    const std::size_t n = count("POINTS");
    const Scalar s = parse_scalar(in_, in_.token());
    end_keyword_line();
    if (n > static_cast<std::size_t>(INT32_MAX)) fail_header("too many points");
    require(3 * n, s, "POINTS");
    file_.points.resize(3, static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i)
      for (int d = 0; d < 3; ++d) file_.points(d, static_cast<Eigen::Index>(i)) = checked_coordinate(in_, read_real(s));
    have_points_ = true;
  }

  // Where the next value starts, for errors found later about the cell that begins there.
  std::size_t value_position() {
    if (!binary_) in_.skip_whitespace();
    return in_.position();
  }

  void cells() {
    if (!have_points_) in_.fail("CELLS before POINTS");
    if (have_cells_) in_.fail("a second CELLS section");
    const std::size_t n = count("CELLS");
    const std::size_t size = count("CELLS");
    end_keyword_line();
    if (iequals(in_.peek_token(), "OFFSETS")) return cells_v5(n, size);
    if (size < n) fail_header("CELLS size is smaller than the number of cells");
    require(size, Scalar::kInt32, "CELLS");
    cell_offsets_.resize(n + 1);
    cell_offsets_[0] = 0;
    cell_starts_.resize(n);
    connectivity_.reserve(size - n);
    for (std::size_t c = 0; c < n; ++c) {
      cell_starts_[c] = value_position();
      const long long npts = read_integer(Scalar::kInt32);
      if (npts < 0 || static_cast<std::size_t>(npts) > size) in_.fail("cell " + std::to_string(c) + ": bad node count");
      if (connectivity_.size() + n + static_cast<std::size_t>(npts) > size)
        in_.fail("cell " + std::to_string(c) + ": cell list longer than the CELLS size");
      for (long long i = 0; i < npts; ++i)
        connectivity_.push_back(checked_index(in_, read_integer(Scalar::kInt32), file_.points.cols()));
      cell_offsets_[c + 1] = connectivity_.size();
    }
    if (connectivity_.size() + n != size) fail_header("CELLS size does not match the cell list");
    have_cells_ = true;
  }

  // VTK 5.1: CELLS <number of offsets> <connectivity size>, then the two arrays.
  void cells_v5(std::size_t num_offsets, std::size_t num_connectivity) {
    if (num_offsets == 0) fail_header("CELLS: no offsets");
    in_.skip_whitespace();
    header_at_ = in_.position();
    in_.token();  // OFFSETS
    Scalar s = parse_scalar(in_, in_.token());
    end_keyword_line();
    require(num_offsets, s, "OFFSETS");
    cell_offsets_.resize(num_offsets);
    for (std::size_t i = 0; i < num_offsets; ++i) {
      const long long v = read_integer(s);
      if (v < 0 || static_cast<std::size_t>(v) > num_connectivity ||
          (i > 0 && static_cast<std::size_t>(v) < cell_offsets_[i - 1]))
        in_.fail("OFFSETS: offset " + std::to_string(v) + " out of order or range");
      cell_offsets_[i] = static_cast<std::size_t>(v);
    }
    if (cell_offsets_.front() != 0 || cell_offsets_.back() != num_connectivity)
      fail_header("OFFSETS do not span the connectivity");
    in_.skip_whitespace();
    header_at_ = in_.position();
    if (!iequals(in_.token(), "CONNECTIVITY")) in_.fail("expected CONNECTIVITY");
    s = parse_scalar(in_, in_.token());
    end_keyword_line();
    require(num_connectivity, s, "CONNECTIVITY");
    connectivity_.resize(num_connectivity);
    cell_starts_.assign(num_offsets - 1, in_.position());
    std::size_t next_cell = 0;
    for (std::size_t i = 0; i < num_connectivity; ++i) {
      const std::size_t at = value_position();
      for (; next_cell < cell_starts_.size() && cell_offsets_[next_cell] == i; ++next_cell) cell_starts_[next_cell] = at;
      connectivity_[i] = checked_index(in_, read_integer(s), file_.points.cols());
    }
    have_cells_ = true;
  }

  void cell_types() {
    if (!have_cells_) in_.fail("CELL_TYPES before CELLS");
    if (have_types_) in_.fail("a second CELL_TYPES section");
    const std::size_t n = count("CELL_TYPES");
    end_keyword_line();
    if (n != num_cells())
      fail_header("CELL_TYPES " + std::to_string(n) + " does not match CELLS " + std::to_string(num_cells()));
    require(n, Scalar::kInt32, "CELL_TYPES");
    types_.resize(n);
    for (std::size_t c = 0; c < n; ++c) {
      const long long type = read_integer(Scalar::kInt32);
      types_[c] = type == kVtkHex || type == kVtkQuad ? static_cast<int>(type) : 0;
      const std::size_t npts = cell_offsets_[c + 1] - cell_offsets_[c];
      if ((type == kVtkHex && npts != 8) || (type == kVtkQuad && npts != 4))
        in_.fail("cell " + std::to_string(c) + " of type " + std::to_string(type) + " has " +
                 std::to_string(npts) + " nodes");
      if (type == kVtkHex || type == kVtkQuad) {
        const int* ids = connectivity_.data() + cell_offsets_[c];
        const int node = type == kVtkHex ? repeated_node(std::span<const int, 8>(ids, 8))
                                         : repeated_node(std::span<const int, 4>(ids, 4));
        if (node >= 0) in_.fail_at(cell_starts_[c], repeated_node_message(static_cast<long long>(c), node));
      }
    }
    have_types_ = true;
  }

  void scalars() {
    const std::string name(in_.token());
    const Scalar s = parse_scalar(in_, in_.token());
    std::size_t components = 1;
    const std::string rest(in_.line());
    if (!rest.empty()) {
      ByteReader sub(in_.label(), rest, in_.line_number() - 1);
      const long long c = sub.integer();
      if (c < 1 || c > 4 || !sub.at_end()) sub.fail("SCALARS: bad number of components");
      components = static_cast<std::size_t>(c);
    }
    if (iequals(in_.peek_token(), "LOOKUP_TABLE")) {
      in_.token();
      in_.token();
      end_keyword_line();
    }
    const bool wanted = point_mode_ && name == "fixed" && components == 1;
    attribute_values(components, s, wanted);
  }

  void attribute(std::size_t components) {
    in_.token();  // name
    const Scalar s = parse_scalar(in_, in_.token());
    end_keyword_line();
    attribute_values(components, s, false);
  }

  void attribute_data(std::size_t components, Scalar s) {
    end_keyword_line();
    values(product(components, attribute_size_, "attribute data"), s, nullptr, "attribute data");
  }

  void attribute_values(std::size_t components, Scalar s, bool is_fixed) {
    if (!is_fixed) return values(product(components, attribute_size_, "attribute data"), s, nullptr, "attribute data");
    read_fixed(attribute_size_, s);
  }

  void read_fixed(std::size_t n, Scalar s) {
    fixed_at_ = header_at_;
    std::vector<double> flags;
    values(n, s, &flags, "fixed");
    file_.fixed.resize(flags.size());
    for (std::size_t i = 0; i < flags.size(); ++i) file_.fixed[i] = flags[i] != 0.0;
  }

  void field() {
    in_.token();  // name
    const std::size_t arrays = count("FIELD");
    end_keyword_line();
    for (std::size_t a = 0; a < arrays; ++a) {
      if (iequals(in_.peek_token(), "METADATA")) {
        in_.token();
        metadata();
      }
      in_.skip_whitespace();
      header_at_ = in_.position();
      const std::string name(in_.token());
      const std::size_t components = count("FIELD array");
      const std::size_t tuples = count("FIELD array");
      const Scalar s = parse_scalar(in_, in_.token());
      end_keyword_line();
      if (point_mode_ && name == "fixed" && components == 1) {
        if (tuples != attribute_size_)
          fail_header("fixed: " + std::to_string(tuples) + " tuples, but POINT_DATA announces " +
                      std::to_string(attribute_size_));
        read_fixed(tuples, s);
      } else {
        values(product(components, tuples, "FIELD array"), s, nullptr, "FIELD array");
      }
    }
  }

  // METADATA blocks (VTK 5.x) run until an empty line.
  void metadata() {
    in_.line();
    while (in_.remaining() > 0) {
      const std::string_view l = in_.line();
      if (l.empty()) break;
    }
  }

  void assemble() {
    for (std::size_t c = 0; c < types_.size(); ++c) {
      const int* ids = connectivity_.data() + cell_offsets_[c];
      if (types_[c] == kVtkHex) {
        std::array<int, 8> cell;
        std::copy(ids, ids + 8, cell.begin());
        file_.hexes.push_back(cell);
      } else if (types_[c] == kVtkQuad) {
        std::array<int, 4> cell;
        std::copy(ids, ids + 4, cell.begin());
        file_.quads.push_back(cell);
      } else {
        ++file_.other_cells;
      }
    }
    if (!file_.fixed.empty() && file_.fixed.size() != static_cast<std::size_t>(file_.points.cols()))
      in_.fail_at(fixed_at_, "the fixed array does not have one value per point");
  }

  ByteReader in_;
  MeshFile file_;
  bool binary_ = false;
  bool have_points_ = false, have_cells_ = false, have_types_ = false;
  bool point_mode_ = true;
  std::size_t attribute_size_ = 0;
  std::size_t header_at_ = 0;  // where the keyword line being read starts
  std::size_t fixed_at_ = 0;   // where the fixed array's keyword line starts
  std::vector<std::size_t> cell_offsets_;
  std::vector<std::size_t> cell_starts_;  // where each cell's entry begins in the file
  std::vector<int> connectivity_;
  std::vector<int> types_;  // kVtkHex, kVtkQuad, or 0 for any other kind
};

template <class T>
void put_big_endian(std::ostream& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::little)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  out.write(bytes, sizeof(T));
}

}  // namespace

MeshFile parse_vtk_legacy(std::string label, std::string content) {
  return Parser(std::move(label), std::move(content)).parse();
}

MeshFile read_vtk_legacy(const std::filesystem::path& path) {
  return parse_vtk_legacy(path.string(), ByteReader::read_file(path));
}

template <int K>
void write_vtk_legacy(const std::filesystem::path& path, const CellMesh<K>& mesh,
                      const WriteOptions& options) {
  AtomicFile file(path, true);
  std::ostream& out = file.stream();
  const bool bin = options.binary;
  const int n = mesh.num_points();
  const int m = mesh.num_cells();
  out << "# vtk DataFile Version 3.0\nhexshape\n" << (bin ? "BINARY" : "ASCII")
      << "\nDATASET UNSTRUCTURED_GRID\nPOINTS " << n << " double\n";
  std::string text;
  for (int i = 0; i < n; ++i) {
    if (bin) {
      for (int d = 0; d < 3; ++d) put_big_endian(out, mesh.points(d, i));
    } else {
      text.clear();
      for (int d = 0; d < 3; ++d) append_real(text, mesh.points(d, i), d == 2 ? '\n' : ' ');
      out << text;
    }
  }
  out << (bin ? "\n" : "") << "CELLS " << m << ' ' << static_cast<long long>(m) * (K + 1) << '\n';
  for (const auto& cell : mesh.cells) {
    if (bin) {
      put_big_endian<std::int32_t>(out, K);
      for (int v : cell) put_big_endian<std::int32_t>(out, v);
    } else {
      out << K;
      for (int v : cell) out << ' ' << v;
      out << '\n';
    }
  }
  out << (bin ? "\n" : "") << "CELL_TYPES " << m << '\n';
  for (int c = 0; c < m; ++c) {
    if (bin) put_big_endian<std::int32_t>(out, K == 8 ? kVtkHex : kVtkQuad);
    else out << (K == 8 ? kVtkHex : kVtkQuad) << '\n';
  }
  if (bin) out << '\n';
  auto write_fields = [&](const std::vector<Field>& fields, int size) {
    for (const Field& f : fields) {
      out << "SCALARS " << f.name << " double " << f.components << "\nLOOKUP_TABLE default\n";
      for (std::size_t i = 0; i < f.values.size(); ++i) {
        if (bin) {
          put_big_endian(out, f.values[i]);
        } else {
          text.clear();
          append_real(text, f.values[i], '\n');
          out << text;
        }
      }
      if (bin) out << '\n';
    }
    (void)size;
  };
  if (mesh.has_fixed() || !options.point_fields.empty()) {
    out << "POINT_DATA " << n << '\n';
    if (mesh.has_fixed()) {
      out << "SCALARS fixed int 1\nLOOKUP_TABLE default\n";
      for (int i = 0; i < n; ++i) {
        if (bin) put_big_endian<std::int32_t>(out, mesh.fixed[i]);
        else out << int(mesh.fixed[i]) << '\n';
      }
      if (bin) out << '\n';
    }
    write_fields(options.point_fields, n);
  }
  if (!options.cell_fields.empty()) {
    out << "CELL_DATA " << m << '\n';
    write_fields(options.cell_fields, m);
  }
  file.commit();
}

template void write_vtk_legacy(const std::filesystem::path&, const CellMesh<8>&, const WriteOptions&);
template void write_vtk_legacy(const std::filesystem::path&, const CellMesh<4>&, const WriteOptions&);

}  // namespace hexshape::mesh
