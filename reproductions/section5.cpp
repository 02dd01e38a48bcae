// Section 5, first paragraph: the uniform unit-cube grid halts at once; a randomly perturbed
// one converges back to the uniform grid.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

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

std::string claim_text(const json& paper, const std::string& id) {
  for (const auto& c : paper["claims"])
    if (c["id"] == id) return c["text"].get<std::string>();
  return "";
}

}  // namespace

ReproductionResult reproduce_section5(const ReproduceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ReproductionResult out;
  out.id = "section5";
  out.title = "Section 5: the uniform and the perturbed unit-cube grid";
  const json paper = paper_data("section5");
  json uniform = experiment_file("section5-uniform");
  json perturbed = experiment_file("section5-perturbed");
  if (options.quick) perturbed["repetitions"] = {{"count", 1}, {"first_seed", 1}};

  std::ostringstream md;
  md << "Source: " << paper["source"]["document"].get<std::string>() << ", Section " << paper["source"]["section"].get<std::string>()
     << " (line " << paper["source"]["line"] << ").\n\n";
  md << "> " << claim_text(paper, "uniform-halts") << " " << claim_text(paper, "perturbed-converges") << "\n\n";

  // The setup must be the paper's: its grid, the unit cube.
  Check setup = make_check("section5.setup", "A structured 10x10x10 mesh of the unit cube (paper).",
                           "the experiment files use the paper's cell counts and the unit cube exactly",
                           "a setup fact, not a measurement: it either matches or the experiment is not the paper's");
  const bool same_cells = uniform["mesh"]["cells"] == paper["mesh"]["cells"] && perturbed["mesh"]["cells"] == paper["mesh"]["cells"];
  const bool unit = uniform["mesh"]["lo"] == json::array({0, 0, 0}) && uniform["mesh"]["hi"] == json::array({1, 1, 1}) &&
                    perturbed["mesh"]["lo"] == json::array({0, 0, 0}) && perturbed["mesh"]["hi"] == json::array({1, 1, 1});
  decide(setup, same_cells && unit, "cells " + uniform["mesh"]["cells"].dump() + " on [0,1]^3");
  out.checks.push_back(setup);

  const experiments::ExperimentResult u = run_spec(uniform, options);
  Check halts = make_check("section5.uniform-halts", claim_text(paper, "uniform-halts"),
                           "0 iterations in every configuration",
                           "the uniform grid is the exact minimizer (every corner has kappa/3 = 1, F = 0), so the stopping "
                           "tests hold before any step; one iteration would already be a failure, so no tolerance");
  Check still = make_check("section5.uniform-still", "Nothing moves on the uniform grid.",
                           "max node displacement exactly 0",
                           "no step may be accepted at a minimizer, so the positions must be bit-identical; any "
                           "tolerance would hide a step");
  MarkdownTable ut({"configuration", "status", "iterations", "evaluations", "worst κ/3 before → after",
                    "max displacement"});
  bool all_zero_iterations = !u.runs.empty(), all_still = !u.runs.empty();
  std::string measured_halts, measured_still;
  for (const RunRecord& r : u.runs) {
    const auto& s = r.result.summary;
    all_zero_iterations = all_zero_iterations && s.iterations == 0;
    all_still = all_still && r.max_displacement == 0.0;
    measured_halts += (measured_halts.empty() ? "" : "; ") + r.run.label + ": " + std::to_string(s.iterations) +
                      " iterations (" + optimizers::to_string(s.status) + ")";
    measured_still += (measured_still.empty() ? "" : "; ") + r.run.label + ": " + fmt(r.max_displacement);
    ut.row({r.run.label, optimizers::to_string(s.status), std::to_string(s.iterations), std::to_string(s.evaluations),
            fmt(worst_before(r)) + " → " + fmt(worst_after(r)), fmt(r.max_displacement)});
  }
  decide(halts, all_zero_iterations, measured_halts);
  decide(still, all_still, measured_still);
  out.checks.push_back(halts);
  out.checks.push_back(still);
  md << "**Uniform grid** (`experiments/section5-uniform.json`):\n\n" << ut.str() << "\n";

  const experiments::ExperimentResult p = run_spec(perturbed, options, true);
  const double tolerance = 1e-3;
  Check converges = make_check(
      "section5.perturbed-converges", claim_text(paper, "perturbed-converges"),
      "max node distance to the uniform position <= " + fmt(tolerance) + " h for every seed (h = grid spacing), run "
      "to convergence (no stop at target, floor 0, no culling)",
      "the uniform grid is the unique minimizer (F = 0) and the iteration converges towards it, so a converged run "
      "ends orders of magnitude closer than 1e-3 h; 1e-3 h is invisible in any picture and hundreds of times smaller "
      "than the perturbation, so it separates converged from stuck without depending on the stopping tolerance");
  MarkdownTable pt({"seed", "status", "iterations", "max distance / h before", "after", "worst κ/3 before → after",
                    "F after"});
  bool all_converged = !p.runs.empty();
  std::string measured;
  for (const RunRecord& r : p.runs) {
    const auto& s = r.result.summary;
    const double after = r.grid_distance_max && r.spacing > 0 ? *r.grid_distance_max / r.spacing : std::nan("");
    all_converged = all_converged && after <= tolerance;
    const std::string seed = r.run.seed ? std::to_string(*r.run.seed) : "–";
    measured += (measured.empty() ? "" : "; ") + std::string("seed ") + seed + ": " + fmt(after, 3) + " h after " +
                std::to_string(s.iterations) + " iterations";
    pt.row({seed, optimizers::to_string(s.status), std::to_string(s.iterations), fmt(initial_grid_distance_over_h(r), 3),
            fmt(after, 3), fmt(worst_before(r)) + " → " + fmt(worst_after(r), 8), fmt(s.final_objective, 3)});
    out.data["perturbed"].push_back({{"seed", r.run.seed ? json(*r.run.seed) : json(nullptr)},
                                     {"iterations", s.iterations},
                                     {"distance_over_h_before", initial_grid_distance_over_h(r)},
                                     {"distance_over_h_after", after},
                                     {"final_objective", s.final_objective}});
  }
  decide(converges, all_converged, measured);
  out.checks.push_back(converges);
  md << "**Perturbed grid** (`experiments/section5-perturbed.json`" << (options.quick ? ", quick: seed 1 only" : "")
     << "):\n\n" << pt.str() << "\n";

  for (const experiments::ExperimentResult* r : {&u, &p})
    for (const auto& run : r->runs) out.interrupted = out.interrupted || run.interrupted;

  const json amplitude = perturbed["mesh"]["perturb"]["amplitude"];
  out.interpretations.push_back(
      {"section5-perturbation", "Section 5: what \"a random perturbation of the nodes of the uniform mesh\" is.",
       "The interior nodes only (boundary nodes fixed, so the domain stays the unit cube), each coordinate offset by a "
       "uniform random amount in [-a h, a h] with a = " + amplitude.dump() + " and h the node's shortest edge, redrawn "
       "whenever it would tangle an element; seeds 1 to 3 (1 in the quick run)."});
  out.interpretations.push_back(
      {"section5-convergence", "Section 5: what \"halts immediately\" and \"converges to the uniform mesh\" mean.",
       "Halts: zero iterations and no node moved, both with the paper's defaults (p = 2, floor p^2, culling, stop at "
       "target) and with nothing that could stop it early (floor 0, no culling, no stop at target). Converges: run "
       "without the target stop, with floor 0 and no culling (the floor and culling would leave good-enough elements "
       "alone and stop far from the grid) until the gradient vanishes or no descent step exists; then the largest "
       "node distance to its grid position is at most 1e-3 h."});
  out.markdown = md.str();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hexshape::reproductions
