#include "boundary/surface_deviation.hpp"
#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/help_lists.hpp"
#include "cli/mesh_input.hpp"
#include "mesh/atomic_file.hpp"
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "optimizers/optimize.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>

namespace hexshape::cli {
namespace {

std::string fixed3(double v) {
  if (std::isnan(v)) return "-";
  if (std::isinf(v)) return "inf";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4f", v);
  return buffer;
}

void print_deviation(const std::string& reference, const boundary::SurfaceDeviation& d) {
  std::printf("\nboundary deviation from %s (fractions of its bounding-box diagonal %s):\n", reference.c_str(),
              fixed3(d.diagonal).c_str());
  std::printf("  two-sided max (Hausdorff) %.4f %%   mean %.4f %%\n", 100 * d.max, 100 * d.mean);
  std::printf("  this mesh's boundary nodes to that surface %.4f %%   its boundary nodes to this mesh's %.4f %%\n",
              100 * d.max_forward, 100 * d.max_backward);
  std::cout << std::flush;
}

void print_report(const std::string& source, const metrics::QualitySummary& s, bool hex) {
  const char* n = hex ? "3" : "2";
  std::cout << "mesh: " << source << "\n"
            << "cells: " << s.cells << (hex ? " hexahedra" : " quadrilaterals") << "   nodes: " << s.nodes
            << "   tangled: " << s.tangled << "\n\n";
  std::printf("%-34s %10s %10s %10s\n", "", "min", "mean", "max");
  auto row = [](const std::string& name, const metrics::Stats& st) {
    std::printf("%-34s %10s %10s %10s\n", name.c_str(), fixed3(st.min).c_str(), fixed3(st.mean).c_str(),
                fixed3(st.max).c_str());
  };
  std::cout << std::flush;
  row(std::string("condition (worst corner kappa/") + n + ")", s.condition);
  row(std::string("condition (RMS corner kappa/") + n + ")", s.rms_condition);
  row("shape f", s.shape);
  row("scaled Jacobian", s.scaled_jacobian);
  std::printf("\nobjective F = (1/N) sum 1/f - 1: %s\n", fixed3(s.objective).c_str());
  std::printf("(condition and shape over %d untangled cells; scaled Jacobian over all %d)\n\n", s.condition.count,
              s.cells);
  std::printf("worst-corner kappa/%s histogram:\n", n);
  int most = 1;
  for (const auto& b : s.condition_histogram) most = std::max(most, b.count);
  for (const auto& b : s.condition_histogram) {
    char range[40];
    if (std::isinf(b.hi)) std::snprintf(range, sizeof range, "[%g, inf)", b.lo);
    else std::snprintf(range, sizeof range, "[%g, %g)", b.lo, b.hi);
    std::printf("  %-12s %8d  %s\n", range, b.count, std::string(static_cast<std::size_t>(40.0 * b.count / most), '#').c_str());
  }
  if (s.tangled) std::printf("  %-12s %8d\n", "tangled", s.tangled);
  std::cout << std::flush;
}

// One row per cell, in the mesh's cell order, for plots (histograms before and after). Tangled
// cells have no condition or shape: those fields are empty and `tangled` is 1.
void write_cells_csv(const std::string& file, const std::vector<metrics::ElementQuality>& q) {
  mesh::AtomicFile out(file);
  auto& s = out.stream();
  s.precision(std::numeric_limits<double>::max_digits10);
  s << "cell,condition,rms_condition,shape,scaled_jacobian,tangled\n";
  for (std::size_t i = 0; i < q.size(); ++i) {
    s << i << ',';
    if (q[i].tangled) s << ",,";
    else s << q[i].worst_condition << ',' << q[i].rms_condition << ',' << q[i].shape;
    s << ',' << q[i].scaled_jacobian << ',' << (q[i].tangled ? 1 : 0) << '\n';
  }
  out.commit();
}

}  // namespace

int command_quality(const Args& argv) {
  std::string input, kind = "auto", vtu, cells, fixed_nodeset, reference;
  bool json = false;
  Arguments args("quality", "MESH [options]",
                 "Reports the shape quality of the hexahedra (or quadrilaterals) of a mesh: cell, node and\n"
                 "tangled counts; min/mean/max of worst-corner kappa/3, RMS-corner kappa/3, shape f and\n"
                 "scaled Jacobian; the paper's objective F; a histogram of worst-corner kappa/3." +
                     help_section("File formats", file_formats_help()));
  args.positional("MESH", "the mesh file", &input);
  args.flag("--json", "print one JSON object instead of the table", &json);
  args.option("--kind", "auto|hex|quad", "which cells to read (auto: hexes when there are any)", &kind);
  args.option("--fixed-nodeset", "NAME", "also fix the nodes of this node set (Exodus node set, gmsh physical group)",
              &fixed_nodeset);
  args.option("--vtu", "FILE", "also write the mesh with per-cell quality arrays (ParaView)", &vtu);
  args.option("--cells", "FILE", "also write one CSV row per cell (worst and RMS corner condition, shape, SJ)",
              &cells);
  args.option("--reference", "FILE",
              "also report the boundary deviation from FILE's boundary surface (two-sided vertex-to-surface\n"
              "distances as fractions of FILE's bounding-box diagonal; hex meshes, e.g. the input of a\n"
              "--boundary slide run or of a published optimized mesh)",
              &reference);
  if (!args.parse(argv)) return kExitOk;

  const InputMesh mesh = load_mesh(input, kind, json, fixed_nodeset);
  std::optional<boundary::SurfaceDeviation> deviation;
  if (!reference.empty()) {
    if (!mesh.hex) throw InputError(input + ": --reference compares hex meshes' boundary surfaces; this mesh has no hexahedra");
    const InputMesh ref = load_mesh(reference, "hex", true);
    if (!ref.hex) throw InputError(reference + ": --reference needs a hex mesh; it has no hexahedra");
    deviation = boundary::surface_deviation(*ref.hex, *mesh.hex);
  }
  std::vector<metrics::ElementQuality> q =
      mesh.hex ? metrics::cell_qualities(*mesh.hex) : metrics::cell_qualities(*mesh.quad);
  const int nodes = mesh.hex ? mesh::count_used_nodes(*mesh.hex) : mesh::count_used_nodes(*mesh.quad);
  const metrics::QualitySummary summary = metrics::summarize(q, nodes);
  if (!vtu.empty()) {
    mesh::WriteOptions options;
    options.cell_fields = metrics::quality_fields(q);
    if (mesh.hex) mesh::write_mesh(vtu, *mesh.hex, options);
    else mesh::write_mesh(vtu, *mesh.quad, options);
  }
  if (!cells.empty()) write_cells_csv(cells, q);
  if (json) {
    nlohmann::json j = metrics::to_json(summary);
    j["mesh"] = mesh.source;
    j["kind"] = mesh.hex ? "hex" : "quad";
    j["skipped_cells"] = mesh.skipped;
    if (deviation) {
      j["deviation"] = optimizers::to_json(*deviation);
      j["deviation"]["reference"] = reference;
    }
    std::cout << j.dump(2) << "\n";
  } else {
    print_report(mesh.source, summary, mesh.hex.has_value());
    if (deviation) print_deviation(reference, *deviation);
  }
  return kExitOk;
}

}  // namespace hexshape::cli
