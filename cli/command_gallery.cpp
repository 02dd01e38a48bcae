#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "experiments/file_name.hpp"
#include "experiments/hex_gallery.hpp"
#include "mesh/error.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>

namespace hexshape::cli {

int command_gallery(const Args& argv) {
  std::string out_dir, family = "pinch", targets_text, name = "hex-gallery";
  bool quiet = false;
  Arguments args("gallery", "--out DIR [options]",
                 "Writes hexes of prescribed shape f = 8 / sum_k (kappa_k/3)^2 (paper Fig. 1 / Table II): a unit\n"
                 "cube distorted along a one-parameter family, the parameter found by bisection. Writes\n"
                 "DIR/<name>.json (nodes, f, worst kappa/3, scaled Jacobian per hex) and DIR/<name>.csv.");
  args.option("--out", "DIR", "output folder (created if missing)", &out_dir);
  args.option("--family", "NAME", "pinch (default), shear-pinch or shear", &family);
  args.option("--shapes", "F1,F2,...", "target shapes (default: Table II's 0.15,0.31,...,0.97)", &targets_text);
  args.option("--name", "STEM", "output file stem (default hex-gallery)", &name);
  args.flag("--quiet", "print nothing", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (out_dir.empty()) throw UsageError("gallery: --out DIR is required");
  bool known = false;
  for (const auto& f : experiments::hex_family_names()) known = known || f == family;
  if (!known) throw UsageError("--family: unknown family '" + family + "' (known: pinch, shear-pinch, shear)");
  if (const std::string why = experiments::why_not_plain_name(name); !why.empty()) throw UsageError("--name: " + why);
  std::vector<double> targets = experiments::kTableTwoShapes;
  if (!targets_text.empty()) {
    targets.clear();
    for (std::size_t start = 0;;) {
      const auto comma = targets_text.find(',', start);
      targets.push_back(parse_double("--shapes", targets_text.substr(start, comma == std::string::npos ? comma : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    for (double t : targets)
      if (!(t > 0.0 && t <= 1.0)) throw UsageError("--shapes: each shape must be in (0, 1]");
  }

  const std::vector<experiments::GalleryHex> hexes = experiments::hex_gallery(family, targets);
  std::filesystem::create_directories(out_dir);
  const auto written = experiments::write_gallery(experiments::gallery_json(family, hexes), out_dir, name);
  if (!quiet) {
    std::printf("%8s %12s %12s %12s %12s\n", "target", "parameter", "shape f", "max kappa/3", "scaled Jac");
    for (const auto& h : hexes)
      std::printf("%8.2f %12.6f %12.8f %12.6f %12.6f\n", h.target, h.parameter, h.shape, h.worst_condition,
                  h.scaled_jacobian);
    for (const auto& p : written) std::printf("wrote %s\n", p.string().c_str());
  }
  return kExitOk;
}

}  // namespace hexshape::cli
