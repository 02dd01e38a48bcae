// Section 5, first paragraph: the uniform unit-cube grid halts at once; a randomly perturbed
// one converges back to the uniform grid. Measures; the prose is report.md beside this file.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"

#include <cmath>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

// Max node distance between a kept mesh and its grid, over h.
double initial_grid_distance_over_h(const RunRecord& r) {
  if (!r.initial_mesh || !r.initial_mesh->unperturbed || r.spacing <= 0) return std::nan("");
  const auto& m = std::get<mesh::HexMesh>(r.initial_mesh->mesh);
  return (m.points - *r.initial_mesh->unperturbed).colwise().norm().maxCoeff() / r.spacing;
}

json uniform_run(const RunRecord& r) {
  const auto& s = r.result.summary;
  return {{"label", r.run.label}, {"status", optimizers::to_string(s.status)}, {"iterations", s.iterations},
          {"evaluations", s.evaluations}, {"worst_before", worst_before(r)}, {"worst_after", worst_after(r)},
          {"max_displacement", r.max_displacement}};
}

json perturbed_run(const RunRecord& r) {
  const auto& s = r.result.summary;
  const double after = r.grid_distance_max && r.spacing > 0 ? *r.grid_distance_max / r.spacing : std::nan("");
  return {{"seed", r.run.seed ? json(*r.run.seed) : json(nullptr)}, {"status", optimizers::to_string(s.status)},
          {"iterations", s.iterations}, {"distance_before", initial_grid_distance_over_h(r)}, {"distance_after", after},
          {"worst_before", worst_before(r)}, {"worst_after", worst_after(r)}, {"final_objective", s.final_objective}};
}

json measure(Experiments& ex) {
  json v = {{"paper", paper_data("section5")}, {"tolerance", ex.settings()["tolerance"]}};
  v["claims"] = claims_by_id(v["paper"]);
  const json uniform = ex.spec("uniform"), perturbed = ex.spec("perturbed");
  const json& cells = v["paper"]["mesh"]["cells"];
  const json lo = json::array({0, 0, 0}), hi = json::array({1, 1, 1});
  v["setup"] = {{"cells", uniform["mesh"]["cells"]},
                {"paper_cells", uniform["mesh"]["cells"] == cells && perturbed["mesh"]["cells"] == cells},
                {"unit_cube", uniform["mesh"]["lo"] == lo && uniform["mesh"]["hi"] == hi && perturbed["mesh"]["lo"] == lo &&
                                  perturbed["mesh"]["hi"] == hi}};
  v["amplitude"] = perturbed["mesh"]["perturb"]["amplitude"];
  v["uniform"] = json::array();
  for (const RunRecord& r : ex.run("uniform").runs) v["uniform"].push_back(uniform_run(r));
  v["perturbed"] = json::array();
  for (const RunRecord& r : ex.run("perturbed").runs) {
    const json p = perturbed_run(r);
    v["perturbed"].push_back(p);
    v["data"]["perturbed"].push_back({{"seed", p["seed"]}, {"iterations", p["iterations"]},
                                      {"distance_over_h_before", p["distance_before"]},
                                      {"distance_over_h_after", p["distance_after"]}, {"final_objective", p["final_objective"]}});
  }
  return v;
}

bool all_of(const json& runs, bool (*pred)(const json&)) {
  if (runs.empty()) return false;
  for (const json& r : runs)
    if (!pred(r)) return false;
  return true;
}

const std::vector<CheckRule>& checks() {
  static const std::vector<CheckRule> rules = {
      {"section5.setup", "", "A structured 10x10x10 mesh of the unit cube (paper).",
       "the experiment files use the paper's cell counts and the unit cube exactly",
       "a setup fact, not a measurement: it either matches or the experiment is not the paper's",
       "cells {{setup.cells:json}} on [0,1]^3",
       [](const Scope& s) { return verdict(s.flag("setup.paper_cells") && s.flag("setup.unit_cube")); }, ""},
      {"section5.uniform-halts", "", "{{claims.uniform-halts}}", "0 iterations in every configuration",
       "the uniform grid is the exact minimizer (every corner has kappa/3 = 1, F = 0), so the stopping tests hold before "
       "any step; one iteration would already be a failure, so no tolerance",
       "{{#uniform}}{{^@first}}; {{/@first}}{{label}}: {{iterations}} iterations ({{status}}){{/uniform}}",
       [](const Scope& s) { return verdict(all_of(s.at("uniform"), [](const json& r) { return r["iterations"] == 0; })); }, ""},
      {"section5.uniform-still", "", "Nothing moves on the uniform grid.", "max node displacement exactly 0",
       "no step may be accepted at a minimizer, so the positions must be bit-identical; any tolerance would hide a step",
       "{{#uniform}}{{^@first}}; {{/@first}}{{label}}: {{max_displacement}}{{/uniform}}",
       [](const Scope& s) {
         return verdict(all_of(s.at("uniform"), [](const json& r) { return r["max_displacement"].get<double>() == 0.0; }));
       }, ""},
      {"section5.perturbed-converges", "", "{{claims.perturbed-converges}}",
       "max node distance to the uniform position <= {{tolerance}} h for every seed (h = grid spacing), run to convergence "
       "(no stop at target, floor 0, no culling)",
       "the uniform grid is the unique minimizer (F = 0) and the iteration converges towards it, so a converged run ends "
       "orders of magnitude closer than 1e-3 h; 1e-3 h is invisible in any picture and hundreds of times smaller than the "
       "perturbation, so it separates converged from stuck without depending on the stopping tolerance",
       "{{#perturbed}}{{^@first}}; {{/@first}}seed {{seed}}: {{distance_after:3}} h after {{iterations}} iterations{{/perturbed}}",
       [](const Scope& s) {
         const double tolerance = s.number("tolerance");
         bool ok = !s.at("perturbed").empty();
         for (const json& r : s.at("perturbed")) ok = ok && r["distance_after"].is_number() && r["distance_after"].get<double>() <= tolerance;
         return verdict(ok);
       }, ""},
  };
  return rules;
}

}  // namespace

Reproduction section5_reproduction() { return {measure, checks}; }

}  // namespace hexshape::reproductions
