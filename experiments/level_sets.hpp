#pragma once
// Level sets of the quad objective for one free node shared by four quadrilaterals (paper,
// Section 3, Figs. 2-3): F(x) = 1/(4N) sum_n sum_k mu(T_nk) - 1 with N = 4, sampled on a regular
// grid of positions x of the centre node of a 3x3 node patch whose 8 boundary nodes are fixed.
// Unlike the paper, which set F to 0 outside the feasible region, infeasible positions (some corner
// determinant <= 0) are written as infeasible: NaN in memory, null in JSON, "nan" in CSV.
//
// Spec (validated by parse_level_set_spec; every error names its JSON path):
//   {"type": "level-set",
//    "configuration": "fig2" | "fig3" | "regular" | {"nodes": [[x, y] x 9]},  (default "fig2")
//    "metric": "condition",          any registry metric (default "condition")
//    "grid": 201,                    samples per axis, 2..2001 (default 201)
//    "range": [xmin, xmax, ymin, ymax],  (default: the boundary nodes' box plus 5%)
//    "name": "stem"}                 output file stem (default "levelset-<configuration>-<metric>")
// Custom nodes are listed with id i + 3 j (i, j = 0..2 along x, y; counter-clockwise quads);
// the centre entry (id 4) is only the start of the search for the minimum.
//
// "fig2" and "fig3" are NOT digitized from the paper (its figures are not legible in our copy):
// they are two distinct irregular configurations chosen to look like the paper's, read
// approximately. The result says so in its "note".
#include "experiments/node_patch.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace hexshape::experiments {

// The named 3x3 configurations ("fig2", "fig3", "regular") as quad-1 patches; throws InputError
// for other names.
NodePatch level_set_configuration(const std::string& name);
std::vector<std::string> level_set_configuration_names();

struct LevelSetSpec {
  std::string name;           // output file stem
  std::string configuration;  // "fig2", "fig3", "regular" or "custom"
  NodePatch patch;            // quad-1
  std::string metric = "condition";
  int grid = 201;
  std::array<double, 4> range{};  // xmin, xmax, ymin, ymax
};

LevelSetSpec parse_level_set_spec(const nlohmann::json& spec);

// The sampled level set as JSON: configuration, note, metric, formula, grid, range, x [grid],
// y [grid], F [grid rows (y) of grid values (x)] with null for infeasible, nodes [[x, y] x 9]
// (centre at the minimum), cells, free_node, boundary_nodes, minimum {x, y, F} (null when no
// grid point is feasible), feasible_fraction.
nlohmann::json run_level_set(const LevelSetSpec& spec);
nlohmann::json run_level_set(const nlohmann::json& spec);

// Writes <dir>/<name>.json and <dir>/<name>.csv (columns x, y, F, feasible) atomically; returns
// the paths written.
std::vector<std::filesystem::path> write_level_set(const nlohmann::json& result, const std::filesystem::path& dir);

}  // namespace hexshape::experiments
