#include "mesh/obj_off.hpp"

#include "mesh/atomic_file.hpp"
#include "mesh/byte_reader.hpp"
#include "mesh/reader_checks.hpp"
#include "mesh/text_format.hpp"

#include <charconv>
#include <string>

namespace hexshape::mesh {
namespace {

// Splits one line into whitespace-separated words.
std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' || line[i] == '\v')) ++i;
    const std::size_t begin = i;
    while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' || line[i] == '\v')) ++i;
    if (i > begin) words.push_back(line.substr(begin, i - begin));
  }
  return words;
}

class ObjParser {
 public:
  ObjParser(std::string label, std::string content) : in_(std::move(label), std::move(content)) {}

  MeshFile parse() {
    file_.source = in_.label();
    std::vector<double> coordinates;
    while (in_.remaining() > 0) {
      line_ = in_.line_number();
      const std::string_view l = in_.line();
      const std::vector<std::string_view> w = words_of(l.substr(0, l.find('#')));
      if (w.empty()) continue;
      if (w[0] == "v") {
        if (w.size() < 4) fail("a vertex needs three coordinates");
        for (int d = 1; d <= 3; ++d) coordinates.push_back(real(w[d]));
      } else if (w[0] == "f") {
        face(w, static_cast<long long>(coordinates.size() / 3));
      } else if (w[0] == "l" || w[0] == "p") {
        ++file_.other_cells;
      } else if (!(w[0] == "vt" || w[0] == "vn" || w[0] == "vp" || w[0] == "o" || w[0] == "g" || w[0] == "s" ||
                   w[0] == "usemtl" || w[0] == "mtllib")) {
        fail("unknown OBJ statement '" + printable(w[0]) + "'");
      }
    }
    file_.points.resize(3, static_cast<Eigen::Index>(coordinates.size() / 3));
    for (std::size_t i = 0; i < coordinates.size(); ++i)
      file_.points(static_cast<Eigen::Index>(i % 3), static_cast<Eigen::Index>(i / 3)) = coordinates[i];
    return std::move(file_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(in_.label() + ":" + std::to_string(line_) + ": " + what);
  }

  double real(std::string_view t) const {
    double v = 0;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || ptr != t.data() + t.size()) fail("expected a number, found '" + printable(t) + "'");
    if (!std::isfinite(v)) fail("coordinate is not a finite number");
    return v;
  }

  // A vertex reference i, i/t, i//n or i/t/n: 1-based, or negative counting back from the last
  // vertex read so far.
  int vertex(std::string_view t, long long vertices) const {
    const std::string_view i = t.substr(0, t.find('/'));
    long long id = 0;
    const auto [ptr, ec] = std::from_chars(i.data(), i.data() + i.size(), id);
    if (ec != std::errc() || ptr != i.data() + i.size() || id == 0)
      fail("bad vertex reference '" + printable(t) + "'");
    const long long index = id > 0 ? id - 1 : vertices + id;
    if (index < 0 || index >= vertices)
      fail("vertex " + std::to_string(id) + " out of range (" + std::to_string(vertices) + " vertices so far)");
    return static_cast<int>(index);
  }

  void face(const std::vector<std::string_view>& w, long long vertices) {
    if (w.size() < 4) fail("a face needs at least three vertices");
    if (w.size() != 5) {
      for (std::size_t k = 1; k < w.size(); ++k) vertex(w[k], vertices);
      ++file_.other_cells;
      return;
    }
    std::array<int, 4> quad;
    for (int k = 0; k < 4; ++k) quad[k] = vertex(w[k + 1], vertices);
    if (const int node = repeated_node(quad); node >= 0)
      fail("face uses vertex " + std::to_string(node + 1) + " twice");
    file_.quads.push_back(quad);
  }

  ByteReader in_;
  MeshFile file_;
  int line_ = 1;
};

class OffParser {
 public:
  OffParser(std::string label, std::string content) : in_(std::move(label), std::move(content)) {}

  MeshFile parse() {
    file_.source = in_.label();
    skip_comments();
    const std::string_view magic = in_.token();
    if (magic != "OFF") {
      if (magic.size() > 3 && magic.substr(magic.size() - 3) == "OFF")
        in_.fail("only plain OFF is supported, not " + printable(magic));
      in_.fail("not an OFF file (no OFF header)");
    }
    if (iequals(in_.peek_token(), "BINARY")) in_.fail("binary OFF is not supported");
    skip_comments();
    const std::size_t header = in_.position();
    // Errors about what the counts announce name the line they are on.
    auto require_tokens = [&](std::size_t tokens, const char* what) {
      if (!in_.has_tokens(tokens)) in_.fail_at(header, ByteReader::too_short(what, tokens));
    };
    auto product = [&](std::size_t a, std::size_t b, const char* what) {
      if (b != 0 && a > SIZE_MAX / b) in_.fail_at(header, std::string(what) + ": size too large");
      return a * b;
    };
    const long long nv = count("vertex count");
    const long long nf = count("face count");
    count("edge count");
    if (nv > INT32_MAX) in_.fail_at(header, "too many vertices");
    require_tokens(product(static_cast<std::size_t>(nv), 3, "vertices"), "vertices");
    const std::size_t face_tokens = product(static_cast<std::size_t>(nf), 4, "faces");
    if (face_tokens > SIZE_MAX - 3 * static_cast<std::size_t>(nv)) in_.fail_at(header, "faces: size too large");
    require_tokens(face_tokens + 3 * static_cast<std::size_t>(nv), "faces");
    file_.points.resize(3, nv);
    for (long long i = 0; i < nv; ++i) {
      skip_comments();
      for (int d = 0; d < 3; ++d) file_.points(d, i) = checked_coordinate(in_, in_.real());
      in_.line();  // per-vertex extras (colours) to the end of the line
    }
    for (long long f = 0; f < nf; ++f) {
      skip_comments();
      const long long n = in_.integer();
      if (n < 3) in_.fail("face " + std::to_string(f) + " has " + std::to_string(n) + " vertices");
      in_.require_tokens(static_cast<std::size_t>(n), "face");
      std::array<int, 4> quad{};
      for (long long k = 0; k < n; ++k) {
        const int v = checked_index(in_, in_.integer(), nv);
        if (k < 4) quad[k] = v;
      }
      if (n == 4) {
        if (const int node = repeated_node(quad); node >= 0)
          in_.fail(repeated_node_message(f, node));
        file_.quads.push_back(quad);
      } else {
        ++file_.other_cells;
      }
      in_.line();  // per-face colour
    }
    skip_comments();
    if (!in_.at_end()) in_.fail("more data than the header announces");
    return std::move(file_);
  }

 private:
  long long count(const char* what) {
    skip_comments();
    const long long n = in_.integer();
    if (n < 0) in_.fail(std::string(what) + ": negative");
    return n;
  }

  void skip_comments() {
    while (true) {
      in_.skip_whitespace();
      if (in_.remaining() == 0 || in_.data()[in_.position()] != '#') return;
      in_.line();
    }
  }

  ByteReader in_;
  MeshFile file_;
};

}  // namespace

MeshFile parse_obj(std::string label, std::string content) {
  return ObjParser(std::move(label), std::move(content)).parse();
}

MeshFile parse_off(std::string label, std::string content) {
  return OffParser(std::move(label), std::move(content)).parse();
}

MeshFile read_obj(const std::filesystem::path& path) { return parse_obj(path.string(), ByteReader::read_file(path)); }
MeshFile read_off(const std::filesystem::path& path) { return parse_off(path.string(), ByteReader::read_file(path)); }

void write_obj(const std::filesystem::path& path, const QuadMesh& mesh) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "# hexshape: " << mesh.num_points() << " vertices, " << mesh.num_cells() << " quads\n";
  std::string text;
  for (int i = 0; i < mesh.num_points(); ++i) {
    text.assign("v ");
    for (int d = 0; d < 3; ++d) append_real(text, mesh.points(d, i), d == 2 ? '\n' : ' ');
    out << text;
  }
  for (const auto& q : mesh.cells) out << "f " << q[0] + 1 << ' ' << q[1] + 1 << ' ' << q[2] + 1 << ' ' << q[3] + 1 << '\n';
  file.commit();
}

void write_off(const std::filesystem::path& path, const QuadMesh& mesh) {
  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "OFF\n" << mesh.num_points() << ' ' << mesh.num_cells() << " 0\n";
  std::string text;
  for (int i = 0; i < mesh.num_points(); ++i) {
    text.clear();
    for (int d = 0; d < 3; ++d) append_real(text, mesh.points(d, i), d == 2 ? '\n' : ' ');
    out << text;
  }
  for (const auto& q : mesh.cells) out << "4 " << q[0] << ' ' << q[1] << ' ' << q[2] << ' ' << q[3] << '\n';
  file.commit();
}

}  // namespace hexshape::mesh
