#pragma once
// Loading a user's mesh for a command: hexes when the file has any, otherwise quads (or the kind
// asked for), with a note on stderr about cells that were skipped.
#include "mesh/cell_mesh.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace hexshape::cli {

struct InputMesh {
  std::string source;
  std::optional<mesh::HexMesh> hex;
  std::optional<mesh::QuadMesh> quad;
  std::size_t skipped = 0;
};

// kind: "auto", "hex" or "quad". fixed_nodeset: when not empty, the nodes of that node set (Exodus
// node set, gmsh physical group) are fixed too.
InputMesh load_mesh(const std::filesystem::path& path, const std::string& kind, bool quiet,
                    const std::string& fixed_nodeset = "");

}  // namespace hexshape::cli
