// Table IV's checks: id, claim, criterion, why and the measured figures (templates over the
// values of table4.cpp), and the predicate that decides each.
#include "reproductions/table4/table4.hpp"

#include <cmath>

namespace hexshape::reproductions {
namespace {

using nlohmann::json;

// Every row with a paper row satisfies `within`; false without rows.
bool every_matched(const Scope& s, bool (*within)(const json& row)) {
  if (s.at("rows").empty()) return false;
  for (const json& r : s.at("matched"))
    if (!within(r)) return false;
  return true;
}

// Stopped at the target, worst corner below it, untangled, in every run (and at least one).
bool all_reached(const json& runs, double target) {
  if (runs.empty()) return false;
  for (const json& r : runs)
    if (r["status"] != optimizers::to_string(optimizers::Status::kTargetReached) || !(r["worst_after"].get<double>() < target) ||
        r["tangled"] != 0)
      return false;
  return true;
}

constexpr const char* kTargetMeasured =
    "{{#runs}}{{^@first}}; {{/@first}}{{hexes}} hexes: {{status}}, worst {{worst_before}} → {{worst_after:vs=target}}, "
    "tangled {{tangled}}{{/runs}}";

std::string runs_measured(const std::string& runs) {
  std::string t = kTargetMeasured;
  t.replace(t.find("{{#runs}}"), 9, "{{#" + runs + "}}");
  t.replace(t.find("{{/runs}}"), 9, "{{/" + runs + "}}");
  return t;
}

}  // namespace

const std::vector<CheckRule>& table4_checks() {
  static const std::vector<CheckRule> rules = {
      {"table4.setup", "", "A brick of side 10 meshed at sizes 1.0 to 0.5: 1000 to 8000 hexes (Table IV).",
       "every run's hex count equals the paper's for that size", "a setup fact (cells per direction), not a measurement",
       "hexes {{#rows}}{{^@first}}, {{/@first}}{{hexes}}{{/rows}}",
       [](const Scope& s) {
         bool ok = !s.at("rows").empty();
         for (const json& r : s.at("rows")) ok = ok && !r["paper"].is_null();
         return verdict(ok);
       }, ""},
      {"table4.culled", "", "Hexes not culled (Table IV, third column).",
       "|hexes kept - paper| <= 1% of the hexes at every size",
       "the paper's perturbation is unknown; ours is random, and changing only the seed moves the kept count by several "
       "hexes at these sizes, so an exact match would be luck; 1% of the hexes is a few times that spread and still far "
       "below what a wrong amplitude gives (see the study)",
       "kept {{#matched}}{{^@first}}, {{/@first}}{{kept}} (paper {{paper.kept}}){{/matched}} at amplitude {{data.amplitude}}",
       [](const Scope& s) {
         return verdict(every_matched(s, [](const json& r) {
           return std::abs(r["kept"].get<int>() - r["paper"]["kept"].get<int>()) <= 0.01 * r["paper"]["hexes"].get<int>();
         }));
       }, ""},
      {"table4.free-nodes", "", "Number of nodes after culling (Table IV, fourth column).",
       "|free nodes - paper| <= 3% of the paper's count at every size",
       "the free nodes are the non-boundary nodes of the elements above p, so their count follows the number of bad "
       "elements, which the random perturbation sets only up to a few percent (the study's rows move by about that "
       "between neighbouring amplitudes); 3% still separates the reading of culling that fits the paper from one that "
       "frees every interior node of a kept hex",
       "free nodes {{#matched}}{{^@first}}, {{/@first}}{{free_nodes}} (paper {{paper.nodes}}){{/matched}} at amplitude {{data.amplitude}}",
       [](const Scope& s) {
         return verdict(every_matched(s, [](const json& r) {
           return std::abs(r["free_nodes"].get<int>() - r["paper"]["nodes"].get<int>()) <= 0.03 * r["paper"]["nodes"].get<int>();
         }));
       }, ""},
      {"table4.target.paper", "", "Every mesh improved until the worst condition number is below 2.",
       "paper-faithful configuration: stops at the target, worst corner kappa/3 < 2, untangled, at every size",
       "the stopping rule itself: no tolerance", runs_measured("target_paper"),
       [](const Scope& s) { return verdict(all_reached(s.at("target_paper"), s.number("target"))); }, ""},
      {"table4.target.fast", "", "Every mesh improved until the worst condition number is below 2.",
       "fast configuration: stops at the target, worst corner kappa/3 < 2, untangled, at every size of the paper",
       "the stopping rule itself: no tolerance", runs_measured("target_fast"),
       [](const Scope& s) { return verdict(all_reached(s.at("target_fast"), s.number("target"))); }, ""},
      {"table4.exponent", "", "CPU = 0.01 N^1.2 gives a very good fit to the data (Table IV).",
       "our paper-faithful fit's exponent a within 0.3 of the paper's",
       "the exponent is set by how the iteration count grows with N, which does not depend on the machine (the constant c "
       "does, and is only reported); our runs take seconds on a shared machine, whose timing noise moves a fitted "
       "exponent over this range of N by about 0.1, and our line search need not take the paper's number of evaluations "
       "per iteration, so we allow 0.3",
       "a = {{fits.faithful.a:3}}, c = {{fits.faithful.c:3}} (paper a = {{fits.paper_stated.a}})",
       [](const Scope& s) {
         if (s.flag("quick"))
           return Verdict{Outcome::kSkip, "quick run: three sizes on a shared CI machine are too few and too short to fit an exponent", ""};
         return verdict(std::abs(s.number("fits.faithful.a") - s.number("fits.paper_stated.a")) <= 0.3);
       }, ""},
      {"table4.large", "", "(beyond the paper) The fast configuration reaches the target on 40^3 and 100^3 hexes.",
       "stops at the target, worst corner kappa/3 < 2, untangled{{#quick}} (quick run: 40^3 only){{/quick}}",
       "the stopping rule itself: no tolerance", runs_measured("large"),
       [](const Scope& s) {
         if (!s.at("missing_large").is_null())
           return verdict(false, "experiments/table4-fast.json: sweep: no run with {{missing_large}} hexes");
         return verdict(all_reached(s.at("large"), s.number("target")));
       }, ""},
  };
  return rules;
}

Reproduction table4_reproduction() { return {measure_table4, table4_checks}; }

}  // namespace hexshape::reproductions
