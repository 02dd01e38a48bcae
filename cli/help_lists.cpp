#include "cli/help_lists.hpp"

#include "experiments/experiment_types.hpp"
#include "metrics/registry.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"

#include <algorithm>
#include <utility>
#include <vector>

namespace hexshape::cli {
namespace {

using Rows = std::vector<std::pair<std::string, std::string>>;

std::string shown(const std::string& name) { return name.back() == ':' ? name + "<ALGORITHM>" : name; }

template <class Entries>
Rows rows_of(const Entries& entries) {
  Rows rows;
  for (const auto& e : entries) rows.emplace_back(shown(e.name), e.description);
  return rows;
}

std::string table(const Rows& rows) {
  std::size_t width = 0;
  for (const auto& [name, _] : rows) width = std::max(width, name.size());
  std::string out;
  for (const auto& [name, description] : rows)
    out += "  " + name + std::string(width - name.size() + 2, ' ') + description + "\n";
  return out;
}

std::string list(const Rows& rows) {
  std::string out;
  for (const auto& [name, _] : rows) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// The mesh formats by extension, as mesh/mesh_file.cpp dispatches them. TODO(formats): from
// mesh::mesh_formats() once the branch with the format registry is merged.
Rows format_rows() {
  return {{".vtk", "legacy VTK, hexes and quads (read, write; binary or --ascii)"},
          {".vtu", "VTK XML unstructured grid, hexes and quads (read, write)"},
          {".mesh", "Medit ASCII, hexes and quads (read, write)"},
          {".obj", "Wavefront OBJ, quad surfaces (read, write; OpenMesh)"},
          {".off", "OFF, quad surfaces (read, write; OpenMesh)"},
          {".ply", "PLY, quad surfaces (read, write; OpenMesh)"},
          {".stl", "STL, quad surfaces (read, write; OpenMesh)"}};
}

Rows experiment_type_rows(bool studies_only) {
  Rows rows = rows_of(experiments::experiment_types().entries());
  if (studies_only) std::erase_if(rows, [](const auto& row) { return row.first == "optimize"; });
  return rows;
}

}  // namespace

std::string metrics_help() { return table(rows_of(metrics::metric_entries())); }
std::string optimizers_help() { return table(rows_of(optimizers::optimizer_entries())); }
std::string presets_help() { return table(rows_of(optimizers::presets().entries())); }
std::string experiment_types_help(bool studies_only) { return table(experiment_type_rows(studies_only)); }
std::string file_formats_help() { return table(format_rows()); }

std::string help_section(const std::string& title, const std::string& table) {
  std::string text = "\n\n" + title + ":\n" + table;
  if (text.back() == '\n') text.pop_back();
  return text;
}

std::string metric_names_help() { return list(rows_of(metrics::metric_entries())); }
std::string optimizer_names_help() { return list(rows_of(optimizers::optimizer_entries())); }
std::string preset_names_help() { return list(rows_of(optimizers::presets().entries())); }
std::string experiment_type_names_help(bool studies_only) { return list(experiment_type_rows(studies_only)); }

}  // namespace hexshape::cli
