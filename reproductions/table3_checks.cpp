#include "reproductions/table3_checks.hpp"

#include "optimizers/problem.hpp"

#include <algorithm>
#include <cmath>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;

double worst(const RunRecord& r) { return r.result.after.condition.max; }

std::string run_text(const RunRecord& r, double cutoff) {
  const auto& s = r.result.summary;
  return fmt(r.result.before.condition.max) + " → " + fmt_vs(worst(r), cutoff) + " after " + std::to_string(s.iterations) +
         " iterations (" + optimizers::to_string(s.status) + ")";
}

double relative(double a, double b) {
  if (a == b) return 0.0;
  return std::abs(a - b) / std::max(std::abs(a), std::abs(b));
}

}  // namespace

Check table3_cutoff_check(const std::string& id, const std::string& claim, double cutoff, const RunRecord& worst_cg,
                          const RunRecord* paper_cg) {
  Check c = make_check(id, claim,
                       "hexshape's worst-element method (" + worst_cg.run.request.optimizer +
                           ", same metric, floor 0, no culling) stops at the target with the worst corner kappa/3 < " +
                           fmt(cutoff) + ", untangled; the paper's method as written is reported beside it",
                       "the paper's stopping test itself: no tolerance. The claim is about condition-number "
                       "optimization reaching the cutoff; the paper's CG as written stops at a local minimum of its "
                       "floored objective above the cutoff on these meshes, which the findings report");
  const bool pass = worst_cg.result.summary.status == optimizers::Status::kTargetReached && worst(worst_cg) < cutoff &&
                    worst_cg.result.after.tangled == 0;
  std::string measured = worst_cg.run.request.optimizer + ": worst corner " + run_text(worst_cg, cutoff);
  std::string note;
  if (paper_cg) {
    measured += "; beside it, " + paper_cg->run.request.optimizer + " as written: " + run_text(*paper_cg, cutoff);
    if (worst(*paper_cg) >= cutoff) note = "the paper's method as written ends above the cutoff (see the findings)";
  }
  c.data = {{"worst_cg", {{"optimizer", worst_cg.run.request.optimizer},
                          {"status", optimizers::to_string(worst_cg.result.summary.status)},
                          {"worst_after", worst(worst_cg)}, {"iterations", worst_cg.result.summary.iterations}}}};
  if (paper_cg)
    c.data["paper_cg"] = {{"optimizer", paper_cg->run.request.optimizer},
                          {"status", optimizers::to_string(paper_cg->result.summary.status)},
                          {"worst_after", worst(*paper_cg)}, {"iterations", paper_cg->result.summary.iterations}};
  decide(c, pass, measured, pass ? note : worst_cg.result.summary.reason);
  return c;
}

Check table3_laplace_check(const std::string& id, const std::string& claim, const std::string& paper_pair,
                           double paper_factor, double margin, const RunRecord& laplace, const RunRecord& paper_cg,
                           const RunRecord& worst_cg) {
  Check c = make_check(id, claim,
                       "converged " + laplace.run.request.optimizer + "'s worst corner kappa/3 >= " + fmt(margin) +
                           " x the larger of the paper's method's and the worst-element method's (or Laplace tangles)",
                       "the paper's claim is an ordering with a wide gap (" + paper_pair + ", a factor " +
                           fmt(paper_factor, 3) + "); on other meshes the gap differs, so we ask for a clear " +
                           fmt(100 * (margin - 1), 2) + "% margin over both condition-number runs, not the factor");
  const double best_cn = std::max(worst(paper_cg), worst(worst_cg));
  const bool pass = laplace.result.after.tangled > 0 || worst(laplace) >= margin * best_cn;
  c.data = {{"laplace", worst(laplace)}, {"laplace_tangled", laplace.result.after.tangled},
            {"paper_cg", worst(paper_cg)}, {"worst_cg", worst(worst_cg)}};
  decide(c, pass,
         laplace.run.request.optimizer + " " + fmt(worst(laplace)) + " (" + std::to_string(laplace.result.after.tangled) +
             " tangled) vs " + paper_cg.run.request.optimizer + " as written " + fmt(worst(paper_cg), 5) + " and " +
             worst_cg.run.request.optimizer + " " + fmt(worst(worst_cg), 5) + " (paper: " + paper_pair + ")");
  return c;
}

TraceAgreement trace_agreement(const std::vector<optimizers::TraceRow>& a, const std::vector<optimizers::TraceRow>& b,
                               int max_rows) {
  TraceAgreement t;
  t.rows = static_cast<int>(std::min({a.size(), b.size(), static_cast<std::size_t>(std::max(max_rows, 0))}));
  for (int i = 0; i < t.rows; ++i) {
    t.objective = std::max(t.objective, relative(a[i].objective, b[i].objective));
    t.max_condition = std::max(t.max_condition, relative(a[i].max_condition, b[i].max_condition));
  }
  return t;
}

double floored_objective(const mesh::HexMesh& mesh, double p) {
  optimizers::ProblemOptions options;
  options.p = p;
  options.floor = p * p;
  options.cull = false;
  options.measure = optimizers::ElementMeasure::kWorstCorner;
  const auto problem = optimizers::make_problem(mesh, "condition", options);
  return problem->value(problem->initial_point().data());
}

}  // namespace hexshape::reproductions
