// Table III's findings: where the paper's method as written stops against the cutoff, and the
// average, the worst element, the peers and Laplace on the first mesh.
#include "reproductions/table3/table3.hpp"

#include <algorithm>
#include <cmath>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

double final_floored_objective(const RunRecord& r, double p) {
  if (!r.final_mesh) return std::nan("");
  return floored_objective(std::get<mesh::HexMesh>(r.final_mesh->mesh), p);
}

// 1: the paper's method as written and the cutoff, on every mesh.
void paper_method_cutoff(const experiments::ExperimentResult& primary, const experiments::ExperimentResult& worst, json& v) {
  const double cutoff = v["cutoff"].get<double>();
  json f = {{"rows", json::array()}, {"reached", 0}, {"local_minima", 0}, {"mesh_count", primary.runs.size()},
            {"worst_reached", 0}, {"worst_meshes", worst.runs.size()}};
  json data = json::object();
  for (const RunRecord& r : primary.runs) {
    const RunRecord* w = by_label(worst, r.run.label);
    const double f_paper = final_floored_objective(r, cutoff), f_worst = w ? final_floored_objective(*w, cutoff) : std::nan("");
    f["reached"] = f["reached"].get<int>() + (worst_after(r) < cutoff);
    f["local_minima"] = f["local_minima"].get<int>() + (r.result.summary.status == optimizers::Status::kLocalMinimum);
    f["rows"].push_back({{"paper", run_value(r)}, {"worst", w ? run_value(*w) : json(nullptr)}, {"paper_floored", f_paper},
                         {"worst_floored", f_worst}});
    data["meshes"].push_back({{"mesh", r.run.label}, {"paper_cg_worst", worst_after(r)},
                              {"paper_cg_status", optimizers::to_string(r.result.summary.status)},
                              {"paper_cg_floored_objective", number_or_null(f_paper)},
                              {"worst_cg_worst", w ? json(worst_after(*w)) : json(nullptr)},
                              {"worst_cg_floored_objective", number_or_null(f_worst)}});
  }
  for (const RunRecord& w : worst.runs) f["worst_reached"] = f["worst_reached"].get<int>() + (worst_after(w) < cutoff);
  f["all_reached"] = f["reached"] == f["mesh_count"];
  f["not_reached"] = f["mesh_count"].get<int>() - f["reached"].get<int>();
  for (const json& s : v["gradient_spread"])
    data["gradient_spread"] = {{"numerical", s["numerical"]["worst_after"]}, {"analytic", s["analytic"]["worst_after"]}};
  f["data"] = data;
  v["findings"]["table3.paper-method-cutoff"] = f;
}

// 2: the average, the worst element, Mesquite and Laplace on the first mesh.
void average_and_worst(const experiments::ExperimentResult& converged, json& v) {
  if (v["meshes"].empty()) return;
  const json& cg = v["meshes"][0];
  const json average = converged.runs.size() > 0 ? run_value(converged.runs[0]) : json(nullptr);
  const json completion = converged.runs.size() > 1 ? run_value(converged.runs[1]) : json(nullptr);
  const json &w = cg["worst"], &l = cg["laplace_run"];
  const bool peers_here = v["mesquite_cg"]["mesh"] == cg["label"];
  const double mesquite = peers_here ? v["mesquite_cg"]["worst_condition"].get<double>() : std::nan("");
  double best = cg["worst_after"].get<double>();
  for (const json* r : {&w, &average, &completion})
    if (!r->is_null()) best = std::min(best, (*r)["worst_after"].get<double>());
  json f = {{"cg", cg}, {"average", average}, {"completion", completion}, {"worst", w}, {"laplace", l},
            {"peers_here", peers_here}, {"cg_below", cg["worst_after"].get<double>() < v["cutoff"].get<double>()}};
  f["cross_check"] = !average.is_null() && std::isfinite(mesquite)
                         ? json{{"gap", std::abs(average["worst_after"].get<double>() - mesquite) / mesquite}}
                         : json(nullptr);
  f["laplace_ratio"] = l.is_null() ? std::nan("") : l["worst_after"].get<double>() / best;
  auto at = [](const json& r) { return r.is_null() ? json(nullptr) : r["worst_after"]; };
  f["data"] = {{"paper_cg", cg["worst_after"]}, {"worst_cg", at(w)}, {"average_converged", at(average)},
               {"worst_cg_completion", at(completion)}, {"laplace", at(l)}, {"mesquite", number_or_null(mesquite)},
               {"mesquite_laplace", peers_here ? v["mesquite_laplace"]["worst_condition"] : json(nullptr)}};
  v["findings"]["table3.average-and-worst"] = f;
}

}  // namespace

void measure_findings(const experiments::ExperimentResult& primary, const experiments::ExperimentResult& worst,
                      const experiments::ExperimentResult& converged, json& v) {
  paper_method_cutoff(primary, worst, v);
  average_and_worst(converged, v);
}

}  // namespace hexshape::reproductions
