#pragma once
// Table III's measures (table3.cpp, facts.cpp, runs.cpp, findings.cpp) and checks (checks.cpp);
// the values they fill are read by report.md beside these files.
#include "reproductions/reproduction.hpp"

#include <string>
#include <vector>

namespace hexshape::reproductions {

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

// Counts over a run's initial mesh that its summary does not carry (hexes, free nodes, elements
// above `cutoff` by either measure, nodes of the kept hexes, whether the grid is structured).
nlohmann::json mesh_facts(const experiments::RunRecord& r, double cutoff);
// A run's figures as the templates read them (label, optimizer, status, iterations, worst_after, ...).
nlohmann::json run_value(const experiments::RunRecord& r);
double relative_change(double before, double after);
// The mean of the driving measure over all elements at the first or the last trace row (NaN without a trace).
double driving_mean(const experiments::RunRecord& r, bool first);
std::string mesh_id(const std::string& label);
const experiments::RunRecord* by_label(const experiments::ExperimentResult& r, const std::string& label);

nlohmann::json measure_table3(Experiments& experiments);
void measure_readings(const experiments::ExperimentResult& readings, nlohmann::json& values);
void measure_gradient_agreement(Experiments& experiments, const experiments::ExperimentResult& primary,
                                const experiments::ExperimentResult& readings, nlohmann::json& values);
void measure_optimizers(Experiments& experiments, nlohmann::json& values);
void measure_laplace(Experiments& experiments, const experiments::ExperimentResult& primary,
                     const experiments::ExperimentResult& worst, nlohmann::json& values);
void measure_findings(const experiments::ExperimentResult& primary, const experiments::ExperimentResult& worst,
                      const experiments::ExperimentResult& converged, nlohmann::json& values);
const std::vector<CheckRule>& table3_checks();

}  // namespace hexshape::reproductions
