#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/help_lists.hpp"
#include "cli/mesh_input.hpp"
#include "mesh/mesh_file.hpp"
#include "mesh/openmesh_bridge.hpp"

#include <iostream>

namespace hexshape::cli {

int command_convert(const Args& argv) {
  std::string input, output, kind = "auto", fixed_nodeset;
  bool ascii = false, quiet = false;
  Arguments args("convert", "IN OUT [options]",
                 "Converts a mesh between formats, chosen by extension (below). Node numbering and the\n"
                 "`fixed` flags are kept where the format can carry them (OpenMesh formats carry no flags)." +
                     help_section("File formats", file_formats_help()));
  args.positional("IN", "input mesh", &input);
  args.positional("OUT", "output mesh", &output);
  args.option("--kind", "auto|hex|quad", "which cells to read (auto: hexes when there are any)", &kind);
  args.flag("--ascii", "write ASCII instead of binary (VTK, VTU, gmsh)", &ascii);
  args.option("--fixed-nodeset", "NAME", "also fix the nodes of this node set (Exodus node set, gmsh physical group)",
              &fixed_nodeset);
  args.flag("--quiet", "print nothing", &quiet);
  if (!args.parse(argv)) return kExitOk;
  const InputMesh mesh = load_mesh(input, kind, quiet, fixed_nodeset);
  mesh::WriteOptions options;
  options.binary = !ascii;
  if (mesh.hex) mesh::write_mesh(output, *mesh.hex, options);
  else mesh::write_mesh(output, *mesh.quad, options);
  if (!quiet) std::cerr << "wrote " << output << "\n";
  return kExitOk;
}

int command_surface(const Args& argv) {
  std::string input, output;
  bool quiet = false;
  Arguments args("surface", "HEXMESH OUT [options]",
                 "Extracts the boundary surface of a hex mesh (faces used by one hex, oriented outward) as\n"
                 "a quad surface mesh; OUT's extension picks the format (below)." +
                     help_section("File formats", file_formats_help()));
  args.positional("HEXMESH", "input hex mesh", &input);
  args.positional("OUT", "output surface mesh", &output);
  args.flag("--quiet", "print nothing", &quiet);
  if (!args.parse(argv)) return kExitOk;
  const InputMesh mesh = load_mesh(input, "hex", quiet);
  std::vector<int> ids;
  const mesh::SurfaceMesh surface = mesh::boundary_surface(*mesh.hex, &ids);
  if (mesh::openmesh_handles(output)) {
    mesh::write_openmesh(output, surface);
  } else {
    mesh::write_mesh(output, mesh::take_quad_mesh(mesh::to_mesh_file(surface, output)));
  }
  if (!quiet)
    std::cerr << "wrote " << output << ": " << surface.n_faces() << " boundary quads, " << surface.n_vertices()
              << " nodes\n";
  return kExitOk;
}

}  // namespace hexshape::cli
