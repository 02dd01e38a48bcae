#include "cli/mesh_input.hpp"

#include "cli/arguments.hpp"
#include "mesh/error.hpp"
#include "mesh/mesh_file.hpp"

#include <iostream>

namespace hexshape::cli {

InputMesh load_mesh(const std::filesystem::path& path, const std::string& kind, bool quiet,
                    const std::string& fixed_nodeset) {
  if (kind != "auto" && kind != "hex" && kind != "quad") throw UsageError("--kind: expected auto, hex or quad, got '" + kind + "'");
  mesh::MeshFile file = mesh::read_mesh_file(path);
  if (!fixed_nodeset.empty()) mesh::mark_fixed_nodes(file, fixed_nodeset);
  InputMesh input;
  input.source = path.string();
  const bool hex = kind == "hex" || (kind == "auto" && !file.hexes.empty());
  input.skipped = file.other_cells + (hex ? file.quads.size() : file.hexes.size());
  if (hex) input.hex = mesh::take_hex_mesh(std::move(file));
  else input.quad = mesh::take_quad_mesh(std::move(file));
  if (input.skipped > 0 && !quiet)
    std::cerr << path.string() << ": skipped " << input.skipped << " cells that are not "
              << (hex ? "hexahedra" : "quadrilaterals") << "\n";
  return input;
}

}  // namespace hexshape::cli
