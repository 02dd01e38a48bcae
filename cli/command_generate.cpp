#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/help_lists.hpp"
#include "mesh/generators.hpp"
#include "mesh/mesh_file.hpp"

#include <iostream>

namespace hexshape::cli {

int command_generate(const Args& argv) {
  std::string output, cells = "10", lo_text, hi_text;
  double perturb = 0.0;
  int seed = 1;
  bool quad = false, ascii = false, quiet = false;
  Arguments args("generate", "OUT [options]",
                 "Writes a structured hex box (or quad rectangle) mesh, optionally with its interior nodes\n"
                 "randomly perturbed. The perturbation moves each interior node by a uniform offset in\n"
                 "[-a h, a h] per coordinate (h: its shortest edge) and redraws any offset that would tangle\n"
                 "an element, so the result is never tangled. The format follows OUT's extension (below)." +
                     help_section("File formats", file_formats_help()));
  args.positional("OUT", "output mesh (a format below)", &output);
  args.option("--cells", "N|NX,NY[,NZ]", "cells per direction (default 10)", &cells);
  args.option("--lo", "X,Y[,Z]", "lower corner (default 0)", &lo_text);
  args.option("--hi", "X,Y[,Z]", "upper corner (default 1)", &hi_text);
  args.option("--perturb", "A", "perturbation amplitude as a fraction of the local edge length", &perturb);
  args.option("--seed", "S", "random seed for the perturbation (default 1)", &seed);
  args.flag("--quad", "a quad rectangle in the z = 0 plane instead of a hex box", &quad);
  args.flag("--ascii", "write ASCII instead of binary (VTK, VTU)", &ascii);
  args.flag("--quiet", "print nothing", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (perturb < 0) throw UsageError("--perturb: must be >= 0");
  if (seed < 0) throw UsageError("--seed: must be >= 0");

  const int dim = quad ? 2 : 3;
  const std::vector<int> n = parse_int_list("--cells", cells, dim);
  for (int v : n)
    if (v < 1) throw UsageError("--cells: counts must be positive");
  std::vector<double> lo(dim, 0.0), hi(dim, 1.0);
  if (!lo_text.empty()) lo = parse_double_list("--lo", lo_text, dim);
  if (!hi_text.empty()) hi = parse_double_list("--hi", hi_text, dim);
  for (int d = 0; d < dim; ++d)
    if (!(hi[d] > lo[d])) throw UsageError("--hi must be greater than --lo in every coordinate");

  mesh::PerturbOptions perturb_options;
  perturb_options.amplitude = perturb;
  perturb_options.seed = static_cast<std::uint64_t>(seed);
  mesh::WriteOptions write_options;
  write_options.binary = !ascii;
  mesh::PerturbReport report;
  int cell_count = 0;
  if (quad) {
    mesh::QuadMesh m = mesh::structured_rectangle(n[0], n[1], {lo[0], lo[1]}, {hi[0], hi[1]});
    if (perturb > 0) report = mesh::perturb_free_nodes(m, perturb_options);
    mesh::write_mesh(output, m, write_options);
    cell_count = m.num_cells();
  } else {
    mesh::HexMesh m = mesh::structured_box(n[0], n[1], n[2], {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]});
    if (perturb > 0) report = mesh::perturb_free_nodes(m, perturb_options);
    mesh::write_mesh(output, m, write_options);
    cell_count = m.num_cells();
  }
  if (!quiet) {
    std::cerr << "wrote " << output << ": " << cell_count << (quad ? " quads" : " hexes");
    if (perturb > 0)
      std::cerr << ", " << report.moved << " nodes perturbed (amplitude " << perturb << ", seed " << seed << ", "
                << report.redraws << " offsets redrawn, " << report.left_alone << " nodes left in place)";
    std::cerr << "\n";
  }
  return kExitOk;
}

}  // namespace hexshape::cli
