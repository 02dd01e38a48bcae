// Table III: the paper's optimizer on unstructured meshes with a few bad elements (public
// stand-ins for the paper's unpublished mesh), the trace beside the paper's, the behaviour the
// paper reports, every reading of the ambiguities, hexshape's worst-element method on the
// cutoff claim, the Laplacian comparison, and the findings where the paper's method falls short.
// Measures; the checks are checks.cpp, the prose report.md beside this file.
#include "reproductions/embedded.hpp"
#include "reproductions/table3/table3.hpp"

#include <algorithm>
#include <cmath>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

// A paper row [iteration, F, max_gradient, mean, max, min JSC] by name.
json paper_row(const json& row) {
  return {{"iteration", row[0]}, {"F", row[1]}, {"grad", row[2]}, {"mean", row[3]}, {"max", row[4]}, {"jsc", row[5]}};
}

json spec_checked(const Experiments& ex, const std::string& key, double cutoff) {
  json spec = ex.spec(key);
  if (spec["problem"]["p"].get<double>() != cutoff)
    throw std::logic_error("experiments/" + ex.spec(key)["name"].get<std::string>() + ".json: p differs from the paper's cutoff");
  return spec;
}

// One mesh under the paper's method, with hexshape's worst-element method beside it.
json mesh_value(const RunRecord& r, const RunRecord* w, const json& v) {
  const double cutoff = v["cutoff"].get<double>();
  json m = run_value(r);
  m["mesh_id"] = mesh_id(r.run.label);
  m["facts"] = mesh_facts(r, cutoff);
  m["worst"] = w ? run_value(*w) : json(nullptr);
  m["mean"] = {driving_mean(r, true), driving_mean(r, false)};
  m["mean_change"] = relative_change(m["mean"][0].get<double>(), m["mean"][1].get<double>());
  m["objective_change"] = relative_change(m["initial_objective"].get<double>(), m["final_objective"].get<double>());
  // "F and the mean change little" is explained in the paper by the method moving only the few
  // bad elements and their neighbours; on a mesh where many elements are bad it does not apply.
  const int hexes = m["facts"]["hexes"].get<int>();
  m["share"] = hexes ? static_cast<double>(m["facts"]["above_worst"].get<int>()) / hexes : 0.0;
  m["paper_share"] = v["paper"]["mesh"]["elements_above_cutoff"].get<double>() / v["paper"]["mesh"]["hexes"].get<double>();
  m["few_bad"] = m["share"].get<double>() <= 3.0 * m["paper_share"].get<double>();
  m["cutoff_data"] = json::object();
  if (w) {
    auto brief = [](const json& run) {
      return json{{"optimizer", run["optimizer"]}, {"status", run["status"]}, {"worst_after", run["worst_after"]}, {"iterations", run["iterations"]}};
    };
    m["cutoff_data"] = {{"worst_cg", brief(m["worst"])}, {"paper_cg", brief(m)}};
  }
  return m;
}

// The trace of the first mesh beside the paper's rows: the first 13 rows, the last, and about 8 between.
json trace_value(const RunRecord& r, const Experiments& ex, const json& v) {
  const auto& trace = r.result.summary.trace;
  json t = {{"label", r.run.label}, {"size", trace.size()}, {"rows", json::array()}};
  for (std::size_t i = 0; i < trace.size(); ++i) {
    const bool head = i <= 12, tail = i + 1 == trace.size();
    const bool sampled = trace.size() > 13 && (i - 12) % std::max<std::size_t>(1, (trace.size() - 13) / 8) == 0;
    if (!(head || tail || sampled)) continue;
    json paper = nullptr;
    for (const auto& row : v["paper"]["rows"])
      if (row[0].get<int>() == trace[i].iteration) paper = paper_row(row);
    t["rows"].push_back({{"ours", optimizers::to_json(trace[i])}, {"paper", paper}});
  }
  t["sampled"] = t["rows"].size() < trace.size();
  t["link"] = ex.output_link(ex.spec("primary"), "trace-" + r.id + ".csv");
  return t;
}

void measure_meshes(const experiments::ExperimentResult& primary, const experiments::ExperimentResult& worst,
                    const Experiments& ex, json& v) {
  v["meshes"] = json::array();
  for (const RunRecord& r : primary.runs) v["meshes"].push_back(mesh_value(r, by_label(worst, r.run.label), v));
  v["trace"] = nullptr;
  if (primary.runs.empty()) return;
  const RunRecord& first = primary.runs.front();
  v["trace"] = trace_value(first, ex, v);
  for (const auto& t : first.result.summary.trace) v["data"]["trace"].push_back(optimizers::to_json(t));
  const auto& t = first.result.summary.trace;
  v["caveat"] = t.size() > 1 ? json{{"rises", t[1].max_condition > t[0].max_condition}, {"max", {t[0].max_condition, t[1].max_condition}},
                                    {"mean", {t[0].mean_condition, t[1].mean_condition}}}
                             : json(nullptr);
}

json paper_values() {
  json v = {{"paper", paper_data("table3")}, {"laplace_paper", paper_data("laplace")}};
  const json& p = v["paper"];
  v["claims"] = claims_by_id(p);
  v["cutoff"] = p["cutoff"];
  const double cutoff = p["cutoff"].get<double>();
  v["cutoff_squared"] = cutoff * cutoff;
  v["floor_bound"] = cutoff * cutoff - 1;
  v["paper_first"] = paper_row(p["rows"].front());
  v["paper_last"] = paper_row(p["rows"].back());
  v["paper_rows"] = p["rows"].size();
  double min_f = std::numeric_limits<double>::infinity(), max_f = 0;
  for (const auto& row : p["rows"]) {
    min_f = std::min(min_f, row[1].get<double>());
    max_f = std::max(max_f, row[1].get<double>());
  }
  v["paper_F"] = {{"min", min_f}, {"max", max_f}, {"min_plus_one", min_f + 1}, {"change", (max_f - min_f) / max_f}};
  const json t4 = paper_data("table4")["rows"].front();
  const long n = std::lround(std::cbrt(t4[1].get<double>()));
  v["table4_first"] = {{"hexes", t4[1]}, {"kept", t4[2]}, {"free", t4[3]}, {"interior", (n - 1) * (n - 1) * (n - 1)}};
  const json l = v["laplace_paper"];
  v["paper_factor"] = l["laplace_worst_condition"].get<double>() / l["condition_number_optimization_worst_condition"].get<double>();
  return v;
}

}  // namespace

json measure_table3(Experiments& ex) {
  json v = paper_values();
  const double cutoff = v["cutoff"].get<double>();
  v["agreement_rows"] = ex.settings()["agreement_rows"];
  v["margin"] = ex.settings()["laplace_margin"];
  v["margin_excess"] = v["margin"].get<double>() - 1;
  const json primary_spec = spec_checked(ex, "primary", cutoff), worst_spec = spec_checked(ex, "worst", cutoff);
  v["primary_gradient"] = primary_spec["problem"]["gradient"];
  v["worst_optimizer"] = worst_spec["optimizer"];
  const experiments::ExperimentResult primary = ex.run("primary", primary_spec), worst = ex.run("worst", worst_spec);
  measure_meshes(primary, worst, ex, v);
  const experiments::ExperimentResult readings = ex.run("readings");
  measure_readings(readings, v);
  measure_gradient_agreement(ex, primary, readings, v);
  measure_optimizers(ex, v);
  const experiments::ExperimentResult converged = ex.runs("converged") ? ex.run("converged") : experiments::ExperimentResult{};
  measure_laplace(ex, primary, worst, v);
  v["first_mesh"] = v["meshes"].empty() ? json(nullptr) : v["meshes"][0];
  measure_findings(primary, worst, converged, v);
  return v;
}

Reproduction table3_reproduction() { return {measure_table3, table3_checks}; }

}  // namespace hexshape::reproductions
