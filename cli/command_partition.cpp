#include "cli/arguments.hpp"
#include "cli/commands.hpp"
#include "cli/help_lists.hpp"
#include "cli/mesh_input.hpp"
#include "mesh/error.hpp"
#include "mesh/pvtu.hpp"
#include "parallel/partitioned_io.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace hexshape::cli {
namespace {

nlohmann::json to_json(const parallel::PartitionFigures& f) {
  nlohmann::json parts = nlohmann::json::array();
  std::vector<int> elements, ghosts;
  long halo = 0;
  double worst_ratio = 0;
  for (std::size_t p = 0; p < f.per_part.size(); ++p) {
    const parallel::PartFigures& q = f.per_part[p];
    elements.push_back(q.own_cells);
    ghosts.push_back(q.ghost_cells);
    halo += q.halo_bytes();
    const double ratio = q.own_cells ? static_cast<double>(q.ghost_cells) / q.own_cells : 0.0;
    worst_ratio = std::max(worst_ratio, ratio);
    parts.push_back({{"part", p},
                     {"own_cells", q.own_cells},
                     {"ghost_cells", q.ghost_cells},
                     {"ghost_to_own", ratio},
                     {"nodes", q.nodes},
                     {"own_nodes", q.own_nodes},
                     {"shared_nodes", q.shared_nodes},
                     {"send_nodes", q.send_nodes},
                     {"receive_nodes", q.receive_nodes},
                     {"neighbours", q.neighbours},
                     {"halo_bytes_per_exchange", q.halo_bytes()}});
  }
  return {{"parts", f.parts},
          {"cells", f.cells},
          {"nodes", f.nodes},
          {"edge_cut", f.cut_faces},
          {"shared_nodes", f.shared_nodes},
          {"elements_per_part", elements},
          {"ghost_cells_per_part", ghosts},
          {"max_ghost_to_own", worst_ratio},
          {"halo_bytes_per_exchange", halo},
          {"per_part", parts}};
}

void print_table(const std::string& source, const std::filesystem::path& index, const parallel::PartitionFigures& f) {
  std::cout << "mesh: " << source << "   cells: " << f.cells << "   nodes: " << f.nodes << "\n"
            << "wrote: " << index.string() << " and " << f.parts << " pieces (" << mesh::pvtu_piece_path(index, 0).filename().string()
            << (f.parts > 1 ? " ... " + mesh::pvtu_piece_path(index, f.parts - 1).filename().string() : std::string()) << ")\n"
            << "parts: " << f.parts << "   edge cut: " << f.cut_faces << " faces   shared nodes: " << f.shared_nodes << "\n\n";
  std::printf("%6s %10s %10s %8s %10s %10s %12s %10s %11s\n", "part", "own cells", "ghosts", "ghost/own", "nodes",
              "own nodes", "shared nodes", "neighbours", "halo bytes");
  long cells = 0, ghosts = 0;
  for (std::size_t p = 0; p < f.per_part.size(); ++p) {
    const parallel::PartFigures& q = f.per_part[p];
    std::printf("%6zu %10d %10d %8.3f %10d %10d %12d %10d %11ld\n", p, q.own_cells, q.ghost_cells,
                q.own_cells ? static_cast<double>(q.ghost_cells) / q.own_cells : 0.0, q.nodes, q.own_nodes, q.shared_nodes,
                q.neighbours, q.halo_bytes());
    cells += q.own_cells;
    ghosts += q.ghost_cells;
  }
  std::printf("%6s %10ld %10ld\n\n(halo bytes: the positions a part sends per exchange, 3 doubles per node)\n", "total",
              cells, ghosts);
  std::cout << std::flush;
}

}  // namespace

int command_partition(const Args& argv) {
  std::string input, outdir, kind = "auto", fixed_nodeset;
  int parts = 0;
  bool json = false, ascii = false, quiet = false;
  Arguments args("partition", "IN OUTDIR --parts N [options]",
                 "Partitions the cells of a mesh with METIS (the dual graph: cells joined by a face) and\n"
                 "writes OUTDIR/<stem>.pvtu, ParaView's parallel format, with one piece per part,\n"
                 "OUTDIR/<stem>_<k>.vtu: the part's own cells, then one layer of ghost cells (the cells of\n"
                 "other parts sharing a node with it), with the point arrays GlobalNodeIds, OwnerRank and\n"
                 "vtkGhostType and the cell arrays GlobalCellIds, OwnerRank and vtkGhostType. A node is\n"
                 "owned by the lowest part among its cells. Every piece is written atomically and the index\n"
                 "last. Prints the cells per part, ghost cells, shared nodes, neighbours, the bytes of one\n"
                 "halo exchange and METIS's edge cut (faces between parts), or --json. Any command reads\n"
                 "the .pvtu back as one mesh." +
                     help_section("File formats", file_formats_help()));
  args.positional("IN", "input mesh", &input);
  args.positional("OUTDIR", "folder for the index and the pieces (created if missing)", &outdir);
  args.option("--parts", "N", "number of parts (1 to the number of cells)", &parts);
  args.flag("--json", "print one JSON object instead of the table", &json);
  args.flag("--ascii", "write ASCII pieces instead of base64", &ascii);
  args.option("--kind", "auto|hex|quad", "which cells to read (auto: hexes when there are any)", &kind);
  args.option("--fixed-nodeset", "NAME", "also fix the nodes of this node set (Exodus node set, gmsh physical group)",
              &fixed_nodeset);
  args.flag("--quiet", "print nothing but --json", &quiet);
  if (!args.parse(argv)) return kExitOk;
  if (!args.given("--parts")) throw UsageError("partition: --parts N is required");
  if (parts < 1) throw UsageError("--parts: expected a positive number of parts, got " + std::to_string(parts));

  const InputMesh mesh = load_mesh(input, kind, quiet || json, fixed_nodeset);
  std::error_code ec;
  std::filesystem::create_directories(outdir, ec);
  if (ec || !std::filesystem::is_directory(outdir)) throw InputError(outdir + ": cannot create the folder");
  const std::filesystem::path index = std::filesystem::path(outdir) / (std::filesystem::path(input).stem().string() + ".pvtu");
  if (std::filesystem::exists(index) && std::filesystem::equivalent(index, input))
    throw InputError(index.string() + ": would overwrite the input");
  const parallel::PartitionFigures figures =
      mesh.hex ? parallel::write_partitioned(index, *mesh.hex, parallel::partition_cells(*mesh.hex, parts), !ascii)
               : parallel::write_partitioned(index, *mesh.quad, parallel::partition_cells(*mesh.quad, parts), !ascii);
  if (json) {
    nlohmann::json j = to_json(figures);
    j["mesh"] = mesh.source;
    j["kind"] = mesh.hex ? "hex" : "quad";
    j["index"] = index.string();
    nlohmann::json pieces = nlohmann::json::array();
    for (int k = 0; k < parts; ++k) pieces.push_back(mesh::pvtu_piece_path(index, k).string());
    j["pieces"] = pieces;
    std::cout << j.dump(2) << "\n";
  } else if (!quiet) {
    print_table(mesh.source, index, figures);
  }
  return kExitOk;
}

}  // namespace hexshape::cli
