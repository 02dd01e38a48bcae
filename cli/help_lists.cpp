#include "cli/help_lists.hpp"

#include "experiments/experiment_types.hpp"
#include "mesh/mesh_file.hpp"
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

// The mesh formats by extension, from the registry mesh/mesh_file.cpp dispatches by.
Rows format_rows() {
  Rows rows;
  for (const auto& e : mesh::mesh_formats().entries()) {
    std::string extensions;
    for (const auto& x : e.value.extensions) extensions += (extensions.empty() ? "" : " ") + x;
    rows.emplace_back(extensions, e.description);
  }
  return rows;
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
