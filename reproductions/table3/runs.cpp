// Table III's other runs: every reading of the ambiguities, the numerical gradient against the
// analytic one, the other optimizers, converged Laplacian smoothing.
#include "reproductions/embedded.hpp"
#include "reproductions/table3/table3.hpp"

#include "mesh/error.hpp"
#include "optimizers/registry.hpp"

#include <cmath>
#include <limits>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

std::string floor_name(const json& floor, double p, const std::string& measure) {
  const std::string where = measure == "rms" ? " per element" : " per corner";
  if (floor.is_null()) return "p² = " + fmt(p * p) + where;
  const double v = floor.get<double>();
  if (v == 0.0) return "0 (never binds)";
  if (v == p) return "p = " + fmt(p) + where;
  return fmt(v) + where;
}

bool is_worst_floor_p2(const RunRecord& r) {
  const auto& p = r.run.request.problem;
  return p.measure == optimizers::ElementMeasure::kWorstCorner && !p.floor && p.cull;
}

json reading_value(const RunRecord& r, double cutoff) {
  const auto& p = r.run.request.problem;
  const std::string measure = optimizers::to_string(p.measure);
  json x = run_value(r);
  x["measure"] = measure;
  x["floor"] = r.run.resolved["problem"].contains("floor") ? r.run.resolved["problem"]["floor"] : json(nullptr);
  x["floor_name"] = floor_name(x["floor"], p.p, measure);
  x["name"] = measure + " / " + x["floor_name"].get<std::string>();
  x["below_by_own_measure"] = (measure == "rms" ? r.result.after.rms_condition.max : r.result.after.condition.max) < cutoff;
  x["unfloored"] = {r.unfloored_initial ? json(*r.unfloored_initial) : json(nullptr), r.unfloored_final ? json(*r.unfloored_final) : json(nullptr)};
  x["mean"] = {driving_mean(r, true), driving_mean(r, false)};
  x["never_binds"] = p.measure == optimizers::ElementMeasure::kWorstCorner && p.floor && *p.floor == 0.0;
  x["objective_change"] = relative_change(r.result.summary.initial_objective, r.result.summary.final_objective);
  return x;
}

}  // namespace

void measure_readings(const experiments::ExperimentResult& readings, json& v) {
  const double cutoff = v["cutoff"].get<double>();
  v["readings"] = json::array();
  v["reached_readings"] = json::array();
  v["never_binds_readings"] = json::array();
  double best = std::numeric_limits<double>::infinity();
  for (const RunRecord& r : readings.runs) {
    const json x = reading_value(r, cutoff);
    v["readings"].push_back(x);
    if (worst_after(r) < cutoff) v["reached_readings"].push_back(x["name"]);
    if (x["never_binds"] == true) v["never_binds_readings"].push_back(x);
    if (worst_after(r) < best) {
      best = worst_after(r);
      v["best_reading"] = {{"worst_after", best}, {"name", x["name"]}};
    }
    v["data"]["readings"].push_back({{"measure", x["measure"]}, {"floor", x["floor"]}, {"status", x["status"]},
                                     {"iterations", x["iterations"]}, {"worst_after", x["worst_after"]}, {"rms_after", x["rms_after"]},
                                     {"objective", {x["initial_objective"], x["final_objective"]}},
                                     {"min_scaled_jacobian_after", x["sj_after"]}});
  }
  if (!v.contains("best_reading")) v["best_reading"] = {{"worst_after", best}, {"name", ""}};
  v["readings_count"] = readings.runs.size();
}

// The numerical gradient against the analytic one on the same problem: in the quick run a short
// numerical run against the analytic primary run, in the full run the numerical primary run
// against the readings matrix's analytic run of the primary reading.
void measure_gradient_agreement(Experiments& ex, const experiments::ExperimentResult& primary,
                                const experiments::ExperimentResult& readings, json& v) {
  const RunRecord *numerical = nullptr, *analytic = nullptr;
  experiments::ExperimentResult numerical_runs;
  if (ex.runs("numerical")) {
    numerical_runs = ex.run("numerical");
    if (!numerical_runs.runs.empty()) numerical = &numerical_runs.runs.front();
    if (!primary.runs.empty()) analytic = &primary.runs.front();
  } else {
    if (!primary.runs.empty()) numerical = &primary.runs.front();
    for (const RunRecord& r : readings.runs)
      if (is_worst_floor_p2(r)) analytic = &r;
  }
  v["agreement"] = nullptr;
  if (numerical && analytic) {
    const TraceAgreement a = trace_agreement(numerical->result.summary.trace, analytic->result.summary.trace, v["agreement_rows"].get<int>() + 1);
    v["agreement"] = {{"rows", a.rows}, {"objective", a.objective}, {"max_condition", a.max_condition}};
  }
  v["agreement_data"] = v["agreement"].is_null() ? json::object() : v["agreement"];
  // The same method with the other gradient: where each ends shows how flat the valley it stops in is.
  v["gradient_spread"] = json::array();
  if (!primary.runs.empty() && primary.runs[0].run.request.problem.gradient == optimizers::GradientMode::kNumerical)
    for (const RunRecord& r : readings.runs)
      if (is_worst_floor_p2(r)) v["gradient_spread"].push_back({{"numerical", run_value(primary.runs[0])}, {"analytic", run_value(r)}});
}

// Other optimizers under the primary reading, those this build has (full run only).
void measure_optimizers(Experiments& ex, json& v) {
  v["optimizers"] = json::array();
  if (!ex.runs("optimizers")) return;
  json spec = ex.spec("optimizers");
  const json names = spec["sweep"]["values"];
  spec.erase("sweep");
  for (const auto& value : names) {
    const std::string name = value.get<std::string>();
    json row = {{"name", name}, {"available", optimizers::has_optimizer(name)}, {"error", nullptr}, {"runs", json::array()}};
    if (row["available"] == true) {
      json one = spec;
      one["optimizer"] = name;
      one["name"] = "table3-optimizers-" + mesh_id(name);
      try {
        for (const RunRecord& run : ex.run("optimizers", one).runs) {
          row["runs"].push_back(run_value(run));
          v["data"]["optimizers"].push_back({{"optimizer", name}, {"status", optimizers::to_string(run.result.summary.status)},
                                             {"worst_after", worst_after(run)}, {"tangled", run.result.after.tangled}});
        }
      } catch (const InputError& e) {
        row["error"] = e.what();
      }
    }
    v["optimizers"].push_back(row);
  }
}

// Laplacian smoothing, converged, on every mesh, against both condition-number runs.
void measure_laplace(Experiments& ex, const experiments::ExperimentResult& primary, const experiments::ExperimentResult& worst,
                     json& v) {
  const json spec = ex.spec("laplace");
  v["laplace_name"] = spec["optimizer"];
  v["laplace_available"] = optimizers::has_optimizer(spec["optimizer"].get<std::string>());
  const experiments::ExperimentResult laplace = v["laplace_available"] == true ? ex.run("laplace", spec) : experiments::ExperimentResult{};
  v["mesquite_laplace"] = peer_run("mesquite-laplace-cube_subdiv");
  v["mesquite_cg"] = peer_run("mesquite-condition-cg-cube_subdiv");
  for (std::size_t i = 0; i < primary.runs.size(); ++i) {
    json& m = v["meshes"][i];
    const RunRecord* l = by_label(laplace, primary.runs[i].run.label);
    m["laplace_run"] = l ? run_value(*l) : json(nullptr);
    m["laplace_compared"] = l && by_label(worst, primary.runs[i].run.label);
    m["mesquite_laplace_here"] = v["mesquite_laplace"]["mesh"] == primary.runs[i].run.label;
    m["laplace_data"] = json::object();
    if (m["laplace_compared"] == true)
      m["laplace_data"] = {{"laplace", m["laplace_run"]["worst_after"]}, {"laplace_tangled", m["laplace_run"]["tangled"]},
                           {"paper_cg", m["worst_after"]}, {"worst_cg", m["worst"]["worst_after"]}};
  }
}

}  // namespace hexshape::reproductions
