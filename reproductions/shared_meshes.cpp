#include "reproductions/shared_meshes.hpp"

#include "mesh/mesh_file.hpp"
#include "metrics/quality.hpp"
#include "reproductions/check.hpp"

#include <algorithm>
#include <vector>

namespace hexshape::reproductions {

SharedMeshTable shared_mesh_table(const std::filesystem::path& shared) {
  SharedMeshTable table;
  MarkdownTable md({"mesh", "cells", "nodes", "tangled", "worst κ/n max", "mean", "shape f min", "mean", "SJ min", "F"});
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  const std::filesystem::path root = shared / "meshes";
  if (std::filesystem::is_directory(root, ec))
    for (const auto& e : std::filesystem::recursive_directory_iterator(root, ec))
      if (e.path().extension() == ".vtk") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    const std::string name = std::filesystem::relative(file, root, ec).string();
    try {
      mesh::MeshFile f = mesh::read_mesh_file(file);
      metrics::QualitySummary q;
      std::string kind;
      if (!f.hexes.empty()) {
        q = metrics::summarize(mesh::take_hex_mesh(std::move(f)));
        kind = "hex";
      } else {
        q = metrics::summarize(mesh::take_quad_mesh(std::move(f)));
        kind = "quad";
      }
      md.row({name, std::to_string(q.cells) + " " + kind, std::to_string(q.nodes), std::to_string(q.tangled), fmt(q.condition.max),
              fmt(q.condition.mean), fmt(q.shape.min), fmt(q.shape.mean), fmt(q.scaled_jacobian.min), fmt(q.objective)});
      nlohmann::json j = metrics::to_json(q);
      j["mesh"] = name;
      j["kind"] = kind;
      table.json.push_back(j);
    } catch (const std::exception& e) {
      md.row({name, "cannot read: " + std::string(e.what()), "", "", "", "", "", "", "", ""});
      table.json.push_back({{"mesh", name}, {"error", e.what()}});
    }
  }
  table.markdown = files.empty() ? "No meshes found under " + root.string() + ".\n" : md.str();
  return table;
}

}  // namespace hexshape::reproductions
