#pragma once
// The quality of every mesh in the shared folder (what `hexshape quality` prints), for the
// report: one Markdown row and one JSON object per file.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace hexshape::reproductions {

struct SharedMeshTable {
  std::string markdown;
  nlohmann::json json = nlohmann::json::array();
};

// Every .vtk under shared/meshes, sorted; a file that cannot be read gets a row saying why.
SharedMeshTable shared_mesh_table(const std::filesystem::path& shared);

}  // namespace hexshape::reproductions
