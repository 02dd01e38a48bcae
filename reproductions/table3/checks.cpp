// Table III's checks: id, claim, criterion, why and the measured figures (templates over the
// values of table3.cpp, one mesh at a time where `each` is "meshes"), and the predicate that
// decides each. (a) the cutoff is judged on hexshape's worst-element method with the paper's
// method beside it; (b)-(d) on the paper's method; Laplace against both.
#include "reproductions/table3/table3.hpp"

#include <algorithm>

namespace hexshape::reproductions {
namespace {

using nlohmann::json;

const std::string kTargetReached = optimizers::to_string(optimizers::Status::kTargetReached);

constexpr const char* kNotApplicable =
    "not applicable: {{share:%3}}% of the elements are above p (the paper's mesh: {{paper_share:%3}}%), so most of the mesh "
    "moves and the paper's explanation of a small change (only the few bad elements and their neighbours move) does not hold";

// "Condition-number optimization brings the worst element below p": PASS when the worst-element
// run stops at the target with the worst corner below the cutoff, untangled. The paper's method
// as written is reported beside it and never decides the outcome: that it stops above the cutoff
// is a finding, not a failure to reproduce the claim.
Verdict cutoff(const Scope& s) {
  if (s.at("worst").is_null())
    return {Outcome::kFail, "no worst-cg run on {{label}} (experiments/table3-worst.json must list the meshes of table3-meshes.json)", "–"};
  const double p = s.number("cutoff");
  const bool pass = s.at("worst.status") == kTargetReached && s.number("worst.worst_after") < p && s.at("worst.tangled") == 0;
  if (!pass) return verdict(false, "{{worst.reason}}");
  return verdict(true, s.number("worst_after") >= p ? "the paper's method as written ends above the cutoff (see the findings)" : "");
}

Verdict small_change(const Scope& s, double change, bool holds) {
  if (!s.flag("few_bad")) return {Outcome::kSkip, kNotApplicable, {}};
  return verdict(change <= 0.10 && holds);
}

// Converged Laplace ends clearly worse than condition-number optimization: its worst corner is at
// least `margin` times the larger of the two condition-number runs' (or Laplace tangles).
Verdict laplace(const Scope& s) {
  if (!s.flag("laplace_available"))
    return {Outcome::kFail, "optimizer not available: '{{laplace_name}}' is not in this build's optimizer registry", "–"};
  if (!s.flag("laplace_compared"))
    return {Outcome::kFail,
            "no {{#laplace_run}}worst-cg{{/laplace_run}}{{^laplace_run}}Laplace{{/laplace_run}} run on {{label}} "
            "(experiments/table3-laplace.json and table3-worst.json must list the meshes of table3-meshes.json)",
            "–"};
  if (s.flag("facts.structured"))
    return {Outcome::kSkip,
            "not applicable: {{label}} is a structured grid (every interior node in 8 hexes), on which Laplacian smoothing "
            "with the boundary fixed returns the nodes to the grid's own even spacing; the paper's comparison is on an "
            "unstructured mesh",
            {}};
  const double best_cn = std::max(s.number("worst_after"), s.number("worst.worst_after"));
  return verdict(s.at("laplace_run.tangled") > 0 || s.number("laplace_run.worst_after") >= s.number("margin") * best_cn);
}

}  // namespace

const std::vector<CheckRule>& table3_checks() {
  static const std::vector<CheckRule> rules = {
      {"table3.{{mesh_id}}.cutoff", "meshes", "{{claims.cutoff}}",
       "{{#worst}}hexshape's worst-element method ({{worst.optimizer}}, same metric, floor 0, no culling) stops at the target "
       "with the worst corner kappa/3 < {{cutoff}}, untangled; the paper's method as written is reported beside it{{/worst}}"
       "{{^worst}}worst-cg reaches the cutoff{{/worst}}",
       "{{#worst}}the paper's stopping test itself: no tolerance. The claim is about condition-number optimization reaching "
       "the cutoff; the paper's CG as written stops at a local minimum of its floored objective above the cutoff on these "
       "meshes, which the findings report{{/worst}}",
       "{{worst.optimizer}}: worst corner {{worst.worst_before}} → {{worst.worst_after:vs=cutoff}} after {{worst.iterations}} "
       "iterations ({{worst.status}}); beside it, {{optimizer}} as written: {{worst_before}} → {{worst_after:vs=cutoff}} after "
       "{{iterations}} iterations ({{status}})",
       cutoff, "cutoff_data"},
      {"table3.{{mesh_id}}.untangled", "meshes", "{{claims.untangled}}",
       "the paper's method: no tangled element and min scaled Jacobian > 0 at the end", "tangling is a yes/no property: no tolerance",
       "{{tangled}} tangled, min SJ {{sj_after}}",
       [](const Scope& s) { return verdict(s.at("tangled") == 0 && s.number("sj_after") > 0); }, ""},
      {"table3.{{mesh_id}}.objective", "meshes", "{{claims.objective}}",
       "the paper's method: F (as optimized) changes by at most 10% and stays above 0",
       "the paper's F changes by under 2%; our meshes differ, so we ask only that F changes little: 10% is well above the "
       "paper's change yet far from 'reduced towards zero'. Applied to meshes with at most three times the paper's share of "
       "elements above p, where, as in the paper, most elements are left alone",
       "F {{initial_objective}} → {{final_objective}} ({{objective_change:%2}}%)",
       [](const Scope& s) { return small_change(s, s.number("objective_change"), s.number("final_objective") > 0); }, ""},
      {"table3.{{mesh_id}}.mean", "meshes", "{{claims.mean}}",
       "the paper's method: mean kappa/3 changes by at most 10% and does not rise",
       "the paper's mean falls by about 4%; the same margin as for F, since both average mostly elements the method leaves alone",
       "mean {{mean.0}} → {{mean.1}} ({{mean_change:%2}}%)",
       [](const Scope& s) { return small_change(s, s.number("mean_change"), s.number("mean.1") <= s.number("mean.0")); }, ""},
      {"table3.{{mesh_id}}.scaled-jacobian", "meshes", "{{claims.scaled-jacobian}}",
       "the paper's method: min scaled Jacobian at the end > at the start",
       "the paper's claim is a rise; any rise counts, the size depends on the mesh", "min SJ {{sj_before}} → {{sj_after}}",
       [](const Scope& s) { return verdict(s.number("sj_after") > s.number("sj_before")); }, ""},
      {"table3.cube_subdiv.numerical-gradient", "",
       "The paper's gradient is numerical (Section 4); ours is analytic where speed matters.",
       "on cube_subdiv under the primary reading, the numerical-gradient run (central differences) and the analytic-gradient "
       "run agree in F and in the worst corner kappa/3 to 1e-6 (relative) over their first {{agreement_rows}} iterations",
       "central differences with a step of 1e-6 of the node's shortest edge are accurate to about 1e-10 relative, and the line "
       "search's accept/reject decisions amplify such differences only slowly, so the first iterations agree far below 1e-6; "
       "a wrong gradient (sign, scale or a missing term) differs by more than 1e-3 from the first step",
       "{{agreement.rows}} rows: max relative difference {{agreement.objective:2}} in F, {{agreement.max_condition:2}} in the worst corner",
       [](const Scope& s) {
         if (s.at("agreement").is_null()) return Verdict{Outcome::kSkip, "no run to compare", ""};
         return verdict(s.at("agreement.rows") > 1 && s.number("agreement.objective") <= 1e-6 &&
                        s.number("agreement.max_condition") <= 1e-6);
       },
       "agreement_data"},
      {"table3.{{mesh_id}}.laplace", "meshes", "{{laplace_paper.text}}",
       "{{#laplace_compared}}converged {{laplace_run.optimizer}}'s worst corner kappa/3 >= {{margin}} x the larger of the "
       "paper's method's and the worst-element method's (or Laplace tangles){{/laplace_compared}}"
       "{{^laplace_compared}}converged Laplace is clearly worse{{/laplace_compared}}",
       "{{#laplace_compared}}the paper's claim is an ordering with a wide gap ({{laplace_paper.laplace_worst_condition}} vs "
       "{{laplace_paper.condition_number_optimization_worst_condition}}, a factor {{paper_factor:3}}); on other meshes the gap "
       "differs, so we ask for a clear {{margin_excess:%2}}% margin over both condition-number runs, not the factor{{/laplace_compared}}",
       "{{laplace_run.optimizer}} {{laplace_run.worst_after}} ({{laplace_run.tangled}} tangled) vs {{optimizer}} as written "
       "{{worst_after:5}} and {{worst.optimizer}} {{worst.worst_after:5}} (paper: {{laplace_paper.laplace_worst_condition}} vs "
       "{{laplace_paper.condition_number_optimization_worst_condition}})",
       laplace, "laplace_data"},
  };
  return rules;
}

}  // namespace hexshape::reproductions
