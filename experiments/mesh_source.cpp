#include "experiments/mesh_source.hpp"

#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"

#include <cstdlib>
#include <limits>
#include <sstream>

#ifndef HEXSHAPE_DEFAULT_SHARED_DIR
#define HEXSHAPE_DEFAULT_SHARED_DIR "../shared"
#endif

namespace hexshape::experiments {

std::filesystem::path shared_folder() {
  if (const char* env = std::getenv("HEXSHAPE_SHARED_DIR"); env && *env) return env;
  return HEXSHAPE_DEFAULT_SHARED_DIR;
}

std::filesystem::path resolve_spec_path(const std::string& text, const std::filesystem::path& base_dir) {
  const std::string token = "$shared";
  if (text.rfind(token, 0) == 0 && (text.size() == token.size() || text[token.size()] == '/')) {
    const std::string rest = text.size() > token.size() ? text.substr(token.size() + 1) : "";
    return (shared_folder() / rest).lexically_normal();
  }
  const std::filesystem::path p(text);
  if (p.is_absolute() || base_dir.empty()) return p;
  return (base_dir / p).lexically_normal();
}

std::string MeshSource::describe() const {
  std::ostringstream out;
  if (kind == Kind::kFile) {
    out << std::filesystem::path(file).filename().string();
    return out.str();
  }
  out << (kind == Kind::kBox ? "box " : "rectangle ");
  for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "x" : "") << cells[i];
  if (amplitude > 0) out << " perturbed " << format_number(amplitude) << " seed " << seed;
  return out.str();
}

MeshSource read_mesh_source(ObjectReader& r, const std::filesystem::path& base_dir) {
  MeshSource s;
  const bool file = r.has("file"), generator = r.has("generator");
  if (file == generator) {
    r.take("file");
    r.take("generator");
    r.fail("", file ? "give either 'file' or 'generator', not both"
                    : "expected 'generator' (box or rectangle) or 'file'");
  }
  if (file) {
    s.kind = MeshSource::Kind::kFile;
    s.file = r.required_string("file");
    s.resolved = resolve_spec_path(s.file, base_dir);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(s.resolved, ec))
      r.fail("file", "no such file: " + s.resolved.string());
    s.cell_kind = r.choice("kind", "auto", {"auto", "hex", "quad"});
    return s;
  }
  const std::string g = r.choice("generator", "box", {"box", "rectangle"});
  s.kind = g == "box" ? MeshSource::Kind::kBox : MeshSource::Kind::kRectangle;
  const int dim = s.kind == MeshSource::Kind::kBox ? 3 : 2;
  s.cells = r.positive_integers("cells", dim, std::vector<int>(dim, 10));
  long long total = 1;
  for (int c : s.cells) total *= c;
  if (total > 200'000'000) r.fail("cells", "too many cells (" + std::to_string(total) + ")");
  s.lo = r.numbers("lo", dim, std::vector<double>(dim, 0.0));
  s.hi = r.numbers("hi", dim, std::vector<double>(dim, 1.0));
  for (int d = 0; d < dim; ++d)
    if (!(s.hi[d] > s.lo[d])) r.fail("hi", "must exceed 'lo' in every coordinate");
  r.object("perturb", [&](ObjectReader& p) {
    s.amplitude = p.number("amplitude", 0.0, 0.0, 0.5);
    s.seed = static_cast<std::uint64_t>(p.integer("seed", 1, 0, std::numeric_limits<long long>::max()));
    s.max_redraws = static_cast<int>(p.integer("max_redraws", 100, 0, 100000));
  });
  return s;
}

namespace {

template <int K>
void perturb(mesh::CellMesh<K>& m, const MeshSource& s, BuiltMesh& out) {
  mesh::PerturbOptions o;
  o.amplitude = s.amplitude;
  o.seed = s.seed;
  o.max_redraws = s.max_redraws;
  const mesh::PerturbReport report = mesh::perturb_free_nodes(m, o);
  out.perturbed_nodes = report.moved;
  out.redraws = report.redraws;
  out.left_alone = report.left_alone;
}

}  // namespace

BuiltMesh build_mesh(const MeshSource& s) {
  BuiltMesh out;
  if (s.kind == MeshSource::Kind::kFile) {
    mesh::MeshFile file = mesh::read_mesh_file(s.resolved);
    const bool hex = s.cell_kind == "hex" || (s.cell_kind == "auto" && !file.hexes.empty());
    if (hex) out.mesh = mesh::take_hex_mesh(std::move(file));
    else out.mesh = mesh::take_quad_mesh(std::move(file));
    return out;
  }
  out.spacing = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d < s.cells.size(); ++d) out.spacing = std::min(out.spacing, (s.hi[d] - s.lo[d]) / s.cells[d]);
  if (s.kind == MeshSource::Kind::kBox) {
    mesh::HexMesh m = mesh::structured_box(s.cells[0], s.cells[1], s.cells[2], {s.lo[0], s.lo[1], s.lo[2]},
                                           {s.hi[0], s.hi[1], s.hi[2]});
    out.unperturbed = m.points;
    if (s.perturbed()) perturb(m, s, out);
    out.mesh = std::move(m);
  } else {
    mesh::QuadMesh m = mesh::structured_rectangle(s.cells[0], s.cells[1], {s.lo[0], s.lo[1]}, {s.hi[0], s.hi[1]});
    out.unperturbed = m.points;
    if (s.perturbed()) perturb(m, s, out);
    out.mesh = std::move(m);
  }
  return out;
}

}  // namespace hexshape::experiments
