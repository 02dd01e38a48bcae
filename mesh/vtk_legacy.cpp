#include "mesh/vtk_legacy.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/reader_checks.hpp"
#include "mesh/text_format.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>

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

// A big-endian value of type T at p.
template <class T>
T load_big_endian(const char* p) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::little) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

// Runs shorter than this are converted by one thread.
constexpr std::size_t kParallelValues = 1 << 16;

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
        in_.skip_tokens(n);
      }
      return;
    }
    keep->resize(n);
    if (s != Scalar::kBit && fast_reals(n, s, keep->data())) return;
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

  // Fast paths. Each reads a whole run of values or nothing: false leaves the cursor where it was,
  // and the caller then reads the run value by value, which raises the error the file deserves.

  // `count` big-endian values of type T at the cursor, each handed to store(i, value), which
  // refuses it by returning false.
  template <class T, class Store>
  bool binary_run(std::size_t count, const Store& store) {
    if (!in_.has_room(count, sizeof(T))) return false;
    const char* p = in_.data().data() + in_.position();
    const auto n = static_cast<std::ptrdiff_t>(count);
    bool ok = true;
#pragma omp parallel for reduction(&& : ok) if (count > kParallelValues)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      if (!store(static_cast<std::size_t>(i), load_big_endian<T>(p + i * static_cast<std::ptrdiff_t>(sizeof(T)))))
        ok = false;
    if (ok) in_.skip_bytes(count * sizeof(T));
    return ok;
  }

  // What read_real(s) would give for each of `count` values, every one finite.
  bool fast_reals(std::size_t count, Scalar s, double* out) {
    if (!binary_) return in_.parse_reals(count, out);
    auto store = [out](std::size_t i, auto v) {
      out[i] = static_cast<double>(v);
      return std::isfinite(out[i]);
    };
    switch (s) {
      case Scalar::kDouble: return binary_run<double>(count, store);
      case Scalar::kFloat: return binary_run<float>(count, store);
      case Scalar::kInt32: return binary_run<std::int32_t>(count, store);
      case Scalar::kInt64: return binary_run<std::int64_t>(count, store);
      default: return false;
    }
  }

  // What read_integer(s) would give for each of `count` values, every one within [lo, hi].
  template <class Int>
  bool fast_integers(std::size_t count, Scalar s, Int* out, long long lo, long long hi) {
    if (!binary_) {
      if (s == Scalar::kFloat || s == Scalar::kDouble || s == Scalar::kBit) return false;
      return in_.parse_integers(count, out, lo, hi);
    }
    auto store = [out, lo, hi](std::size_t i, auto v) {
      if (static_cast<long long>(v) < lo || static_cast<long long>(v) > hi) return false;
      out[i] = static_cast<Int>(v);
      return true;
    };
    switch (s) {
      case Scalar::kInt32: return binary_run<std::int32_t>(count, store);
      case Scalar::kInt64: return binary_run<std::int64_t>(count, store);
      default: return false;
    }
  }

  // Back to an earlier place after a fast path read a run that then failed a check.
  void rewind(std::size_t position) { in_.seek(position); }

  void points() {
    if (have_points_) in_.fail("a second POINTS section");
    const std::size_t n = count("POINTS");
    const Scalar s = parse_scalar(in_, in_.token());
    end_keyword_line();
    if (n > static_cast<std::size_t>(INT32_MAX)) fail_header("too many points");
    require(3 * n, s, "POINTS");
    file_.points.resize(3, static_cast<Eigen::Index>(n));
    if (fast_reals(3 * n, s, file_.points.data())) {
      have_points_ = true;
      return;
    }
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
    cells_at_ = value_position();
    if (fast_cells(n, size)) {
      have_cells_ = true;
      return;
    }
    rewind(cells_at_);
    cell_offsets_.assign(n + 1, 0);
    connectivity_.clear();
    connectivity_.reserve(size - n);
    for (std::size_t c = 0; c < n; ++c) {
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

  // The legacy cell list (a node count, then the nodes, per cell) read whole, then checked as
  // cells() checks it while reading.
  bool fast_cells(std::size_t n, std::size_t size) {
    std::vector<int> list(size);
    if (!fast_integers(size, Scalar::kInt32, list.data(), INT32_MIN, INT32_MAX)) return false;
    cell_offsets_.assign(n + 1, 0);
    std::size_t k = 0;  // where cell c's entry starts in `list`
    for (std::size_t c = 0; c < n; ++c) {
      const long long npts = list[k];
      if (npts < 0 || cell_offsets_[c] + n + static_cast<std::size_t>(npts) > size) return false;
      // The nodes move down over the counts before them: connectivity only, in place.
      std::copy_n(list.begin() + static_cast<std::ptrdiff_t>(k + 1), npts,
                  list.begin() + static_cast<std::ptrdiff_t>(cell_offsets_[c]));
      cell_offsets_[c + 1] = cell_offsets_[c] + static_cast<std::size_t>(npts);
      k += 1 + static_cast<std::size_t>(npts);
    }
    if (cell_offsets_[n] + n != size) return false;
    list.resize(size - n);
    if (!all_nodes_in_range(list)) return false;
    connectivity_ = std::move(list);
    return true;
  }

  bool all_nodes_in_range(const std::vector<int>& ids) const {
    const long long points = file_.points.cols();
    const auto n = static_cast<std::ptrdiff_t>(ids.size());
    bool ok = true;
#pragma omp parallel for reduction(&& : ok) if (ids.size() > kParallelValues)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      if (ids[i] < 0 || ids[i] >= points) ok = false;
    return ok;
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
    const std::size_t offsets_at = in_.position();
    const bool fast = fast_offsets(num_offsets, num_connectivity, s);
    if (!fast) rewind(offsets_at);
    for (std::size_t i = fast ? num_offsets : 0; i < num_offsets; ++i) {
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
    v5_ = true;
    cells_at_ = in_.position();
    connectivity_bytes_ = scalar_bytes(s);
    if (!fast_integers(num_connectivity, s, connectivity_.data(), 0, file_.points.cols() - 1))
      for (std::size_t i = 0; i < num_connectivity; ++i)
        connectivity_[i] = checked_index(in_, read_integer(s), file_.points.cols());
    have_cells_ = true;
  }

  // The 5.1 offsets, read whole and then checked as cells_v5() checks them while reading.
  bool fast_offsets(std::size_t num_offsets, std::size_t num_connectivity, Scalar s) {
    std::vector<long long> offsets(num_offsets);
    if (!fast_integers(num_offsets, s, offsets.data(), 0, static_cast<long long>(num_connectivity))) return false;
    for (std::size_t i = 0; i < num_offsets; ++i) {
      if (i > 0 && offsets[i] < offsets[i - 1]) return false;
      cell_offsets_[i] = static_cast<std::size_t>(offsets[i]);
    }
    return true;
  }

  // Where cell c's entry begins in the file (the slow paths used to record this for every cell;
  // it is needed only for an error message).
  std::size_t cell_start(std::size_t c) const {
    const std::size_t index = v5_ ? cell_offsets_[c] : cell_offsets_[c] + c;
    if (binary_) return cells_at_ + index * (v5_ ? connectivity_bytes_ : 4);
    return in_.token_position(cells_at_, index);
  }

  // Cell types read whole, then checked as cell_types() checks them while reading.
  bool fast_cell_types(std::size_t n) {
    const std::size_t at = in_.position();
    types_.resize(n);
    if (!fast_integers(n, Scalar::kInt32, types_.data(), INT32_MIN, INT32_MAX)) return false;
    const auto cells = static_cast<std::ptrdiff_t>(n);
    bool ok = true;
#pragma omp parallel for reduction(&& : ok) if (n > kParallelValues / 8)
    for (std::ptrdiff_t c = 0; c < cells; ++c) {
      const int type = types_[c];
      const std::size_t npts = cell_offsets_[c + 1] - cell_offsets_[c];
      const int* ids = connectivity_.data() + cell_offsets_[c];
      if (type == kVtkHex) {
        ok = ok && npts == 8 && repeated_node(std::span<const int, 8>(ids, 8)) < 0;
      } else if (type == kVtkQuad) {
        ok = ok && npts == 4 && repeated_node(std::span<const int, 4>(ids, 4)) < 0;
      } else {
        types_[c] = 0;
      }
    }
    if (!ok) rewind(at);
    return ok;
  }

  void cell_types() {
    if (!have_cells_) in_.fail("CELL_TYPES before CELLS");
    if (have_types_) in_.fail("a second CELL_TYPES section");
    const std::size_t n = count("CELL_TYPES");
    end_keyword_line();
    if (n != num_cells())
      fail_header("CELL_TYPES " + std::to_string(n) + " does not match CELLS " + std::to_string(num_cells()));
    require(n, Scalar::kInt32, "CELL_TYPES");
    if (fast_cell_types(n)) {
      have_types_ = true;
      return;
    }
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
        if (node >= 0) in_.fail_at(cell_start(c), repeated_node_message(static_cast<long long>(c), node));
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
    const auto hexes = static_cast<std::size_t>(std::count(types_.begin(), types_.end(), kVtkHex));
    file_.hexes.reserve(hexes);
    file_.quads.reserve(static_cast<std::size_t>(std::count(types_.begin(), types_.end(), kVtkQuad)));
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
  std::size_t cells_at_ = 0;  // where the cell list (5.1: the connectivity) begins
  bool v5_ = false;
  std::size_t connectivity_bytes_ = 0;  // 5.1 binary: bytes per connectivity value
  std::vector<int> connectivity_;
  std::vector<int> types_;  // kVtkHex, kVtkQuad, or 0 for any other kind
};

// Appends `n` values, value(i) for i in [first, first + n), as big-endian T.
template <class T, class Value>
void append_big_endian(std::string& out, std::size_t first, std::size_t n, const Value& value) {
  const std::size_t at = out.size();
  out.resize(at + n * sizeof(T));
  char* p = out.data() + at;
  for (std::size_t i = 0; i < n; ++i, p += sizeof(T)) {
    const T v = static_cast<T>(value(first + i));
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    if constexpr (std::endian::native == std::endian::little) std::reverse(bytes, bytes + sizeof(T));
    std::memcpy(p, bytes, sizeof(T));
  }
}

constexpr std::size_t kBlock = 1 << 16;  // the most rows per block handed to a thread (1-4 MB of text)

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
  const int type = K == 8 ? kVtkHex : kVtkQuad;
  // `rows` rows of PerRow values, value(i) the i-th of them all: big-endian T (binary) or text,
  // blank-separated, a row to a line (ASCII).
  auto write_rows = [&]<class T, int PerRow>(std::type_identity<T>, std::integral_constant<int, PerRow>, std::size_t rows,
                                             const auto& value) {
    write_in_blocks(out, rows, kBlock, 1, [&](std::size_t first, std::size_t last, std::string& text) {
      if (bin) return append_big_endian<T>(text, first * PerRow, (last - first) * PerRow, value);
      append_numbers(text, (last - first) * PerRow, [&](char* p, std::size_t k) {
        const std::size_t i = first * PerRow + k;
        return put_number(p, value(i), k % PerRow == PerRow - 1 ? '\n' : ' ');
      });
    });
    if (bin) out << '\n';
  };
  constexpr std::integral_constant<int, 1> one;
  out << "# vtk DataFile Version 3.0\nhexshape\n" << (bin ? "BINARY" : "ASCII")
      << "\nDATASET UNSTRUCTURED_GRID\nPOINTS " << n << " double\n";
  const double* points = mesh.points.data();
  write_rows(std::type_identity<double>{}, std::integral_constant<int, 3>{}, static_cast<std::size_t>(n),
             [&](std::size_t i) { return points[i]; });
  out << "CELLS " << m << ' ' << static_cast<long long>(m) * (K + 1) << '\n';
  write_rows(std::type_identity<std::int32_t>{}, std::integral_constant<int, K + 1>{}, static_cast<std::size_t>(m),
             [&](std::size_t i) { return i % (K + 1) == 0 ? K : mesh.cells[i / (K + 1)][i % (K + 1) - 1]; });
  out << "CELL_TYPES " << m << '\n';
  write_rows(std::type_identity<std::int32_t>{}, one, static_cast<std::size_t>(m), [&](std::size_t) { return type; });
  auto write_fields = [&](const std::vector<Field>& fields) {
    for (const Field& f : fields) {
      out << "SCALARS " << f.name << " double " << f.components << "\nLOOKUP_TABLE default\n";
      write_rows(std::type_identity<double>{}, one, f.values.size(), [&](std::size_t i) { return f.values[i]; });
    }
  };
  if (mesh.has_fixed() || !options.point_fields.empty()) {
    out << "POINT_DATA " << n << '\n';
    if (mesh.has_fixed()) {
      out << "SCALARS fixed int 1\nLOOKUP_TABLE default\n";
      write_rows(std::type_identity<std::int32_t>{}, one, static_cast<std::size_t>(n),
                 [&](std::size_t i) { return static_cast<int>(mesh.fixed[i]); });
    }
    write_fields(options.point_fields);
  }
  if (!options.cell_fields.empty()) {
    out << "CELL_DATA " << m << '\n';
    write_fields(options.cell_fields);
  }
  file.commit();
}

template void write_vtk_legacy(const std::filesystem::path&, const CellMesh<8>&, const WriteOptions&);
template void write_vtk_legacy(const std::filesystem::path&, const CellMesh<4>&, const WriteOptions&);

}  // namespace hexshape::mesh
