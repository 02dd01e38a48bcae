#pragma once
// Table III's decisions, apart from the runs so they can be tested on made-up records: the cutoff
// claim judged on hexshape's worst-element method with the paper's method beside it, the Laplace
// comparison against both, and the agreement of two traces (numerical against analytic gradient).
#include "experiments/runner.hpp"
#include "reproductions/check.hpp"

#include <string>
#include <vector>

namespace hexshape::reproductions {

// "Condition-number optimization brings the worst element below p": PASS when the worst-element
// run stops at the target with the worst corner below `cutoff`, untangled. The paper's method as
// written (`paper_cg`, may be null) is reported beside it and never decides the outcome: that it
// stops above the cutoff is a finding, not a failure to reproduce the claim.
Check table3_cutoff_check(const std::string& id, const std::string& claim, double cutoff,
                          const experiments::RunRecord& worst_cg, const experiments::RunRecord* paper_cg);

// Converged Laplace ends clearly worse than condition-number optimization: its worst corner is
// at least `margin` times the larger of the two condition-number runs' (or Laplace tangles).
Check table3_laplace_check(const std::string& id, const std::string& claim, const std::string& paper_pair,
                           double paper_factor, double margin, const experiments::RunRecord& laplace,
                           const experiments::RunRecord& paper_cg, const experiments::RunRecord& worst_cg);

struct TraceAgreement {
  int rows = 0;                 // rows compared (the first ones both traces have, at most the limit)
  double objective = 0;         // max relative difference of F over those rows
  double max_condition = 0;     // max relative difference of the worst element condition
};
TraceAgreement trace_agreement(const std::vector<optimizers::TraceRow>& a, const std::vector<optimizers::TraceRow>& b,
                               int max_rows);

// The paper's floored objective over the whole mesh: F = (1/N) sum_n (1/8) sum_k max((kappa_k/3)^2, p^2) - 1
// (worst-corner measure, floor p^2 per corner, no culling). It is >= p^2 - 1, with equality
// exactly when every corner is below p.
double floored_objective(const mesh::HexMesh& mesh, double p);

}  // namespace hexshape::reproductions
