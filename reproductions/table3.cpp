// Table III: the paper's optimizer on unstructured meshes with a few bad elements (public
// stand-ins for the paper's unpublished mesh), the trace beside the paper's, the behaviour the
// paper reports, every reading of the ambiguities, and the Laplacian comparison.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"

#include "mesh/error.hpp"
#include "mesh/topology.hpp"
#include "metrics/quality.hpp"
#include "optimizers/registry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

std::string mesh_id(const std::string& label) {
  std::string id;
  for (char c : label) id += (std::isalnum(static_cast<unsigned char>(c)) ? c : '_');
  return id;
}

std::string claim_text(const json& paper, const std::string& id) {
  for (const auto& c : paper["claims"])
    if (c["id"] == id) return c["text"].get<std::string>();
  return "";
}

// Counts over the initial mesh that the run summary does not carry.
struct MeshFacts {
  int hexes = 0, free_nodes = 0, above_worst = 0, above_rms = 0;
  double mean_worst = 0, mean_rms = 0, max_worst = 0, max_rms = 0;
};

MeshFacts facts_of(const RunRecord& r, double cutoff) {
  MeshFacts f;
  if (!r.initial_mesh) return f;
  const auto& m = std::get<mesh::HexMesh>(r.initial_mesh->mesh);
  mesh::HexMesh all = m;
  all.fixed.clear();  // the mesh's own free nodes, before any rule fixed the culled boundary
  f.hexes = m.num_cells();
  f.free_nodes = mesh::free_nodes(all, mesh::build_topology(all)).size();
  for (const auto& q : metrics::cell_qualities(m)) {
    f.above_worst += q.worst_condition >= cutoff;
    f.above_rms += q.rms_condition >= cutoff;
  }
  f.mean_worst = r.result.before.condition.mean;
  f.mean_rms = r.result.before.rms_condition.mean;
  f.max_worst = r.result.before.condition.max;
  f.max_rms = r.result.before.rms_condition.max;
  return f;
}

std::string floor_name(const json& floor, double p, const std::string& measure) {
  const std::string where = measure == "rms" ? " per element" : " per corner";
  if (floor.is_null()) return "p² = " + fmt(p * p) + where;
  const double v = floor.get<double>();
  if (v == 0.0) return "0 (never binds)";
  if (v == p) return "p = " + fmt(p) + where;
  return fmt(v) + where;
}

double driving_mean(const RunRecord& r, bool first) {
  const auto& t = r.result.summary.trace;
  if (t.empty()) return std::nan("");
  return first ? t.front().mean_condition : t.back().mean_condition;
}

double relative_change(double before, double after) { return std::abs(after - before) / std::abs(before); }

}  // namespace

ReproductionResult reproduce_table3(const ReproduceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ReproductionResult out;
  out.id = "table3";
  out.title = "Table III: an unstructured mesh with a few bad elements";
  const json paper = paper_data("table3");
  const json laplace_paper = paper_data("laplace");
  const double cutoff = paper["cutoff"].get<double>();
  std::ostringstream md;
  md << "Source: " << paper["source"]["document"].get<std::string>() << ", Table " << paper["source"]["table"].get<std::string>()
     << " (lines " << paper["source"]["lines"][0] << "–" << paper["source"]["lines"][1] << ") and Section 5 (line "
     << paper["mesh"]["source"]["line"] << "). The paper's mesh (" << paper["mesh"]["description"].get<std::string>()
     << ") is not public; we use unstructured all-hex meshes from the shared folder in its place, with its cutoff p = "
     << fmt(cutoff) << ".\n\n";

  // 1. The primary reading on each mesh.
  json primary_spec = experiment_file("table3-meshes");
  if (primary_spec["problem"]["p"].get<double>() != cutoff)
    throw std::logic_error("experiments/table3-meshes.json: p differs from the paper's cutoff");
  if (options.quick) truncate_sweep(primary_spec, 1);
  const experiments::ExperimentResult primary = run_spec(primary_spec, options, true);

  std::vector<std::string> header = {"", "paper"};
  for (const RunRecord& r : primary.runs) header.push_back(r.run.label);
  MarkdownTable mt(header);
  std::vector<MeshFacts> facts;
  for (const RunRecord& r : primary.runs) facts.push_back(facts_of(r, cutoff));
  auto fact_row = [&](const std::string& name, const std::string& paper_value, auto value) {
    std::vector<std::string> row = {name, paper_value};
    for (std::size_t i = 0; i < primary.runs.size(); ++i) row.push_back(value(primary.runs[i], facts[i]));
    mt.row(row);
  };
  const json& pm = paper["mesh"];
  fact_row("hexes", std::to_string(pm["hexes"].get<int>()), [](const RunRecord&, const MeshFacts& f) { return std::to_string(f.hexes); });
  fact_row("free nodes", std::to_string(pm["free_nodes"].get<int>()), [](const RunRecord&, const MeshFacts& f) { return std::to_string(f.free_nodes); });
  fact_row("mean condition, worst corner / RMS", fmt(pm["mean_condition"].get<double>()) + " (measure not stated)",
           [](const RunRecord&, const MeshFacts& f) { return fmt(f.mean_worst) + " / " + fmt(f.mean_rms); });
  fact_row("max condition, worst corner / RMS", fmt(pm["max_condition"].get<double>()) + " (measure not stated)",
           [](const RunRecord&, const MeshFacts& f) { return fmt(f.max_worst) + " / " + fmt(f.max_rms); });
  fact_row("elements above p, worst corner / RMS", std::to_string(pm["elements_above_cutoff"].get<int>()),
           [](const RunRecord&, const MeshFacts& f) { return std::to_string(f.above_worst) + " / " + std::to_string(f.above_rms); });
  fact_row("hexes after culling", std::to_string(paper["culling"]["hexes"].get<int>()),
           [](const RunRecord& r, const MeshFacts&) { return std::to_string(r.result.active_cells); });
  fact_row("free nodes after culling", std::to_string(paper["culling"]["free_nodes"].get<int>()),
           [](const RunRecord& r, const MeshFacts&) { return std::to_string(r.result.free_nodes); });
  fact_row("iterations", std::to_string(paper["rows"].size()), [](const RunRecord& r, const MeshFacts&) {
    return std::to_string(r.result.summary.iterations) + " (" + optimizers::to_string(r.result.summary.status) + ")";
  });
  fact_row("worst corner κ/3 after", fmt(paper["rows"].back()[4].get<double>()),
           [](const RunRecord& r, const MeshFacts&) { return fmt(worst_after(r)); });
  fact_row("CPU s", fmt(paper["cpu_seconds"].get<double>()) + " (" + paper["machine"].get<std::string>() + ")",
           [](const RunRecord& r, const MeshFacts&) { return fmt(r.result.summary.cpu_seconds, 3); });
  md << "**The meshes** under the primary reading (`experiments/table3-meshes.json`: worst corner drives p, floor and "
        "culling; floor p² per corner; the boundary of the culled list fixed; numerical gradient on cube_subdiv, analytic on the larger meshes"
     << (options.quick ? "; quick: cube_subdiv only" : "") << "):\n\n" << mt.str() << "\n";

  // The trace beside the paper's, on the first mesh.
  if (!primary.runs.empty()) {
    const RunRecord& r = primary.runs.front();
    const auto& trace = r.result.summary.trace;
    MarkdownTable tt({"iteration", "F paper", "F ours", "max grad paper", "ours", "mean κ/3 paper", "ours", "max κ/3 paper",
                      "ours", "min JSC paper", "ours"});
    std::vector<std::size_t> shown;
    for (std::size_t i = 0; i < trace.size(); ++i) {
      const bool head = i <= 12, tail = i + 1 == trace.size();
      const bool sampled = trace.size() > 13 && (i - 12) % std::max<std::size_t>(1, (trace.size() - 13) / 8) == 0;
      if (head || tail || sampled) shown.push_back(i);
    }
    for (std::size_t i : shown) {
      const auto& t = trace[i];
      const json* pr = nullptr;
      for (const auto& row : paper["rows"])
        if (row[0].get<int>() == t.iteration) pr = &row;
      auto paper_cell = [&](int column, int digits) { return pr ? fmt((*pr)[column].get<double>(), digits) : std::string(""); };
      tt.row({std::to_string(t.iteration), paper_cell(1, 4), fmt(t.objective, 4), paper_cell(2, 4), fmt(t.max_gradient, 4),
              paper_cell(3, 3), fmt(t.mean_condition, 3), paper_cell(4, 3), fmt(t.max_condition, 3), paper_cell(5, 4),
              fmt(t.min_scaled_jacobian, 4)});
    }
    const std::string link = output_link(options, primary_spec, "trace-" + r.id + ".csv");
    md << "**Trace on " << r.run.label << "** in the paper's columns (our iteration 0 is the mesh before any step; "
       << trace.size() << " rows" << (shown.size() < trace.size() ? ", a sample shown" : "")
       << (link.empty() ? "" : ", all in [" + link + "](" + link + ")") << "):\n\n" << tt.str() << "\n";
    out.data["trace"] = json::array();
    for (const auto& t : trace) out.data["trace"].push_back(optimizers::to_json(t));
  }

  // The behaviour the paper reports, per mesh.
  for (const RunRecord& r : primary.runs) {
    const std::string id = "table3." + mesh_id(r.run.label);
    const auto& s = r.result.summary;
    Check c = make_check(id + ".cutoff", claim_text(paper, "cutoff"),
                         "worst corner kappa/3 < " + fmt(cutoff) + " at the end (the run's own stopping test)",
                         "the paper's stopping test itself: no tolerance");
    decide(c, s.status == optimizers::Status::kTargetReached && worst_after(r) < cutoff,
           "worst corner " + fmt(worst_before(r)) + " → " + fmt(worst_after(r)) + " after " + std::to_string(s.iterations) +
               " iterations (" + optimizers::to_string(s.status) + ": " + s.reason + ")",
           worst_after(r) < cutoff ? ""
           : s.status == optimizers::Status::kLocalMinimum
               ? "the paper's method under this reading stops at a local minimum above the cutoff (alpha = 0 along CG "
                 "and steepest descent); see the readings matrix for the others"
               : "stopped by " + optimizers::to_string(s.status) + " while still above the cutoff (" + s.reason + ")");
    out.checks.push_back(c);

    Check t = make_check(id + ".untangled", claim_text(paper, "untangled"), "no tangled element and min scaled Jacobian > 0 at the end",
                         "tangling is a yes/no property: no tolerance");
    decide(t, r.result.after.tangled == 0 && r.result.after.scaled_jacobian.min > 0,
           std::to_string(r.result.after.tangled) + " tangled, min SJ " + fmt(r.result.after.scaled_jacobian.min));
    out.checks.push_back(t);

    // "F and the mean change little" is explained in the paper by the method moving only the few
    // bad elements and their neighbours; on a mesh where many elements are bad it does not apply.
    const MeshFacts& mf = facts[&r - primary.runs.data()];
    const double share = mf.hexes ? static_cast<double>(mf.above_worst) / mf.hexes : 0.0;
    const double paper_share = pm["elements_above_cutoff"].get<double>() / pm["hexes"].get<double>();
    const bool few_bad = share <= 3.0 * paper_share;
    const std::string scope_note = "not applicable: " + fmt(100 * share, 3) + "% of the elements are above p (the paper's mesh: " +
                                   fmt(100 * paper_share, 3) + "%), so most of the mesh moves and the paper's explanation of "
                                   "a small change (only the few bad elements and their neighbours move) does not hold";
    const double df = relative_change(s.initial_objective, s.final_objective);
    Check f = make_check(id + ".objective", claim_text(paper, "objective"), "F (as optimized) changes by at most 10% and stays above 0",
                         "the paper's F changes by under 2%; our meshes differ, so we ask only that F changes little: "
                         "10% is well above the paper's change yet far from 'reduced towards zero'. Applied to meshes "
                         "with at most three times the paper's share of elements above p, where, as in the paper, "
                         "most elements are left alone");
    const std::string f_measured = "F " + fmt(s.initial_objective) + " → " + fmt(s.final_objective) + " (" + fmt(100 * df, 2) + "%)";
    if (few_bad) decide(f, df <= 0.10 && s.final_objective > 0, f_measured);
    else {
      f.measured = f_measured;
      skip(f, scope_note);
    }
    out.checks.push_back(f);

    const double m0 = driving_mean(r, true), m1 = driving_mean(r, false);
    Check m = make_check(id + ".mean", claim_text(paper, "mean"), "mean kappa/3 changes by at most 10% and does not rise",
                         "the paper's mean falls by about 4%; the same margin as for F, since both average mostly "
                         "elements the method leaves alone");
    const std::string m_measured = "mean " + fmt(m0) + " → " + fmt(m1) + " (" + fmt(100 * relative_change(m0, m1), 2) + "%)";
    if (few_bad) decide(m, relative_change(m0, m1) <= 0.10 && m1 <= m0, m_measured);
    else {
      m.measured = m_measured;
      skip(m, scope_note);
    }
    out.checks.push_back(m);

    Check j = make_check(id + ".scaled-jacobian", claim_text(paper, "scaled-jacobian"), "min scaled Jacobian at the end > at the start",
                         "the paper's claim is a rise; any rise counts, the size depends on the mesh");
    decide(j, r.result.after.scaled_jacobian.min > r.result.before.scaled_jacobian.min,
           "min SJ " + fmt(r.result.before.scaled_jacobian.min) + " → " + fmt(r.result.after.scaled_jacobian.min));
    out.checks.push_back(j);
  }

  // 2. Every reading of the ambiguities on cube_subdiv.
  json readings_spec = experiment_file("table3-readings");
  if (options.quick) {
    json points = json::array();
    points.push_back({{"problem", {{"measure", "worst"}, {"floor", nullptr}, {"free_nodes", "culled"}}}});
    points.push_back({{"problem", {{"measure", "worst"}, {"floor", 0}, {"free_nodes", "interior"}}}});
    points.push_back({{"problem", {{"measure", "rms"}, {"floor", 0}, {"free_nodes", "interior"}}}});
    points.push_back({{"problem", {{"measure", "rms"}, {"floor", nullptr}, {"free_nodes", "interior"}}}});
    readings_spec["sweep"] = points;
  }
  const experiments::ExperimentResult readings = run_spec(readings_spec, options);
  MarkdownTable rt({"measure", "floor", "free nodes", "status", "iterations", "kept hexes / free nodes",
                    "worst corner κ/3 after", "RMS κ/3 after", "below p by its measure", "F initial → final",
                    "F without floor initial → final", "mean κ/3 (its measure)", "min SJ after", "tangled"});
  std::string reached_any, all_worst;
  double best_worst = std::numeric_limits<double>::infinity();
  double crushed_sj = std::numeric_limits<double>::infinity();
  for (const RunRecord& r : readings.runs) {
    const auto& p = r.run.request.problem;
    const std::string measure = optimizers::to_string(p.measure);
    const json floor_json = r.run.resolved["problem"].contains("floor") ? r.run.resolved["problem"]["floor"] : json(nullptr);
    const double rms_after = r.result.after.rms_condition.max;
    const double own_after = measure == "rms" ? rms_after : worst_after(r);
    const auto& s = r.result.summary;
    if (worst_after(r) < cutoff) reached_any += (reached_any.empty() ? "" : "; ") + r.run.label;
    best_worst = std::min(best_worst, worst_after(r));
    if (r.run.free_nodes == experiments::FreeNodeRule::kCulled && p.floor && *p.floor == 0.0)
      crushed_sj = std::min(crushed_sj, r.result.after.scaled_jacobian.min);
    all_worst += (all_worst.empty() ? "" : "; ") + measure + "/" + floor_name(floor_json, p.p, measure) + "/" +
                 experiments::to_string(r.run.free_nodes) + ": " + fmt(worst_after(r));
    rt.row({measure, floor_name(floor_json, p.p, measure), experiments::to_string(r.run.free_nodes), optimizers::to_string(s.status),
            std::to_string(s.iterations), std::to_string(r.result.active_cells) + " / " + std::to_string(r.result.free_nodes),
            fmt(worst_after(r)), fmt(rms_after), own_after < cutoff ? "yes" : "no",
            fmt(s.initial_objective) + " → " + fmt(s.final_objective),
            (r.unfloored_initial ? fmt(*r.unfloored_initial) : "–") + " → " + (r.unfloored_final ? fmt(*r.unfloored_final) : "–"),
            fmt(driving_mean(r, true)) + " → " + fmt(driving_mean(r, false)), fmt(r.result.after.scaled_jacobian.min),
            std::to_string(r.result.after.tangled)});
    out.data["readings"].push_back({{"measure", measure}, {"floor", floor_json}, {"free_nodes", experiments::to_string(r.run.free_nodes)},
                                    {"status", optimizers::to_string(s.status)}, {"iterations", s.iterations},
                                    {"worst_after", worst_after(r)}, {"rms_after", rms_after},
                                    {"objective", {s.initial_objective, s.final_objective}},
                                    {"min_scaled_jacobian_after", r.result.after.scaled_jacobian.min}});
  }
  md << "**Every reading** on cube_subdiv (`experiments/table3-readings.json`, analytic gradient"
     << (options.quick ? "; quick: four of the twelve readings" : "") << "):\n\n" << rt.str() << "\n";
  Check any = make_check("table3.readings.cutoff", claim_text(paper, "cutoff"),
                         "under at least one reading of the ambiguities, the paper's method ends with the worst corner kappa/3 < " + fmt(cutoff),
                         "the stopping test itself: no tolerance");
  decide(any, !reached_any.empty(), all_worst,
         reached_any.empty() ? "no reading reaches the cutoff with paper-cg on this mesh: the RMS readings stop when the "
                               "RMS condition is below p while their worst corners stay above it, and the worst-corner "
                               "readings stop at local minima (alpha = 0 along CG and steepest descent); the lowest worst "
                               "corner reached is " + fmt(best_worst)
                             : "reached by: " + reached_any);
  out.checks.push_back(any);

  // 3. Other optimizers under the primary reading, those this build has (a better one shows here).
  json optimizer_spec = experiment_file("table3-optimizers");
  const json optimizer_names = optimizer_spec["sweep"]["values"];
  optimizer_spec.erase("sweep");
  MarkdownTable ot({"optimizer", "status", "iterations", "evaluations", "worst corner κ/3 after", "mean κ/3 after",
                    "min SJ after", "tangled", "wall s"});
  for (const auto& value : optimizer_names) {
    const std::string name = value.get<std::string>();
    if (options.quick) break;
    if (!optimizers::has_optimizer(name)) {
      ot.row({name, "not available in this build", "", "", "", "", "", "", ""});
      continue;
    }
    json one = optimizer_spec;
    one["optimizer"] = name;
    one["name"] = "table3-optimizers-" + mesh_id(name);
    try {
      const experiments::ExperimentResult r = run_spec(one, options);
      for (const RunRecord& run : r.runs) {
        const auto& s = run.result.summary;
        ot.row({name, optimizers::to_string(s.status), std::to_string(s.iterations), std::to_string(s.evaluations),
                fmt(worst_after(run)), fmt(run.result.after.condition.mean), fmt(run.result.after.scaled_jacobian.min),
                std::to_string(run.result.after.tangled), fmt(s.wall_seconds, 3)});
        out.data["optimizers"].push_back({{"optimizer", name}, {"status", optimizers::to_string(s.status)},
                                          {"worst_after", worst_after(run)}, {"tangled", run.result.after.tangled}});
        out.interrupted = out.interrupted || run.interrupted;
      }
    } catch (const InputError& e) {
      ot.row({name, std::string("error: ") + e.what(), "", "", "", "", "", "", ""});
    }
  }
  md << "**Other optimizers** on cube_subdiv under the primary reading (`experiments/table3-optimizers.json`, analytic "
        "gradient; add an optimizer there to see it here):\n\n"
     << (options.quick ? std::string("Full run only.\n") : ot.str()) << "\n";

  // 4. Laplacian smoothing, converged, against the paper's method.
  json laplace_spec = experiment_file("table3-laplace");
  if (options.quick) truncate_sweep(laplace_spec, 1);
  const std::string laplace_name = laplace_spec["optimizer"].get<std::string>();
  const bool available = optimizers::has_optimizer(laplace_name);
  experiments::ExperimentResult laplace;
  if (available) laplace = run_spec(laplace_spec, options);
  MarkdownTable lt({"mesh", "Laplace: status", "iterations", "worst corner κ/3 after", "tangled", "paper-cg worst corner κ/3 after",
                    "paper: Laplace / condition-number optimization"});
  for (std::size_t i = 0; i < primary.runs.size(); ++i) {
    const RunRecord& cg = primary.runs[i];
    Check c = make_check("table3." + mesh_id(cg.run.label) + ".laplace", laplace_paper["text"].get<std::string>(),
                         "converged " + laplace_name + "'s worst corner kappa/3 >= 1.1 x paper-cg's (or Laplace tangles)",
                         "the paper's claim is an ordering with a wide gap (a factor " +
                             fmt(laplace_paper["laplace_worst_condition"].get<double>() /
                                 laplace_paper["condition_number_optimization_worst_condition"].get<double>(), 3) +
                             "); on other meshes the gap differs, so we ask for a clear 10% margin, not the factor");
    const std::string paper_pair = fmt(laplace_paper["laplace_worst_condition"].get<double>()) + " / " +
                                   fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>());
    const RunRecord* l = nullptr;
    for (const RunRecord& lr : laplace.runs)
      if (lr.run.label == cg.run.label) l = &lr;
    if (!available) {
      decide(c, false, "–", "optimizer not available: '" + laplace_name + "' is not in this build's optimizer registry");
      lt.row({cg.run.label, "optimizer not available", "–", "–", "–", fmt(worst_after(cg)), paper_pair});
    } else if (!l) {
      skip(c, options.quick ? "quick run: Laplace on cube_subdiv only" : "no Laplace run for this mesh");
    } else {
      const bool worse = l->result.after.tangled > 0 || worst_after(*l) >= 1.1 * worst_after(cg);
      decide(c, worse, laplace_name + " " + fmt(worst_after(*l)) + " (" + std::to_string(l->result.after.tangled) +
                           " tangled) vs paper-cg " + fmt(worst_after(cg)));
      lt.row({cg.run.label, optimizers::to_string(l->result.summary.status), std::to_string(l->result.summary.iterations),
              fmt(worst_after(*l)), std::to_string(l->result.after.tangled), fmt(worst_after(cg)), paper_pair});
    }
    out.checks.push_back(c);
  }
  md << "**Laplacian smoothing, converged** (`experiments/table3-laplace.json`):\n\n" << lt.str() << "\n";

  for (const experiments::ExperimentResult* r : std::initializer_list<const experiments::ExperimentResult*>{&primary, &readings, &laplace})
    for (const auto& run : r->runs) out.interrupted = out.interrupted || run.interrupted;

  // The interpretations, with the figures they rest on.
  double min_f = std::numeric_limits<double>::infinity(), max_f = 0;
  for (const auto& row : paper["rows"]) {
    min_f = std::min(min_f, row[1].get<double>());
    max_f = std::max(max_f, row[1].get<double>());
  }
  const json& first_row = paper["rows"].front();
  std::string table4_nodes;
  const json table4 = paper_data("table4");
  for (const auto& row : table4["rows"]) {
    const int n = static_cast<int>(std::lround(std::cbrt(row[1].get<double>())));
    table4_nodes += (table4_nodes.empty() ? "" : ", ") + std::to_string(row[3].get<int>()) + " < " + std::to_string((n - 1) * (n - 1) * (n - 1));
  }
  std::ostringstream a1, a2, a3;
  a1 << "The worst corner kappa/3 (Verdict's hex condition) drives p, the floor and culling, and is Table III's \"max "
        "kappa/3\". Reason: the table's first row (mean " << fmt(first_row[3].get<double>()) << ", max "
     << fmt(first_row[4].get<double>()) << ") lies above the text's figures for the same mesh (mean "
     << fmt(pm["mean_condition"].get<double>()) << ", worst " << fmt(pm["max_condition"].get<double>())
     << "), as the worst-corner measure lies above the RMS one for every element (on cube_subdiv: mean "
     << (facts.empty() ? "–" : fmt(facts[0].mean_worst) + " vs " + fmt(facts[0].mean_rms)) << ", max "
     << (facts.empty() ? "–" : fmt(facts[0].max_worst) + " vs " + fmt(facts[0].max_rms))
     << "): the text reports the RMS (sqrt(1/f_n)), the table the worst corner, and the iteration halts on the table's "
        "column. One measure then drives everything, so \"no element above p\" holds at every corner. The RMS reading is "
        "run beside it (readings matrix).";
  if (!primary.runs.empty() && primary.runs[0].result.summary.trace.size() > 1) {
    const auto& t = primary.runs[0].result.summary.trace;
    a1 << " A caveat: on cube_subdiv the worst corner rises in the first step (" << fmt(t[0].max_condition) << " → "
       << fmt(t[1].max_condition) << ") before it falls, so the max alone could also be one measure before and after "
          "iteration 1; the mean cannot (it falls slowly and monotonically in the paper and in every run here: "
       << fmt(t[0].mean_condition) << " → " << fmt(t[1].mean_condition) << "), unless the table's mean is over the "
          "culled list only.";
  }
  a2 << "If every element contributes at least the floor phi (per corner: mean_k max(mu_k, phi); per element: "
        "max(mean_k mu_k, phi)), then F >= phi - 1. Table III's F falls to " << fmt(min_f) << ", so phi <= " << fmt(min_f + 1)
     << " on the (kappa/3)^2 scale; p^2 = " << fmt(cutoff * cutoff) << " is impossible under both the per-corner and the "
        "per-element reading (F could not drop below " << fmt(cutoff * cutoff - 1) << "). Readings consistent with the table: "
        "(i) the floor is compared with the unscaled kappa^2 >= 9, so p^2 = " << fmt(cutoff * cutoff) << " never binds "
        "(equivalent to floor 0, F is the plain objective over the culled list); (ii) floor = p = " << fmt(cutoff)
     << " on (kappa/3)^2; (iii) the printed F omits the floor that shapes the search. Reading (i) is the natural one "
        "(the paper calls the floor \"the square of the condition number\" without the /3). The primary run keeps p^2 as "
        "written, because only a floor that binds does what the paper says it is for (\"not move mesh nodes adjacent to "
        "elements whose condition number is below p\") and Table IV's floor = 2 only means something on the (kappa/3)^2 "
        "scale; readings (i) and (ii) are run beside it, and the matrix shows F with and without the floor. Table III's F "
        "changes by " << fmt(100 * (max_f - min_f) / max_f, 2) << "% over its ten iterations";
  if (!primary.runs.empty()) {
    const auto& s = primary.runs.front().result.summary;
    a2 << "; on cube_subdiv F changes by " << fmt(100 * relative_change(s.initial_objective, s.final_objective), 2)
       << "% with the binding floor p^2";
  }
  for (const RunRecord& r : readings.runs) {
    const auto& p = r.run.request.problem;
    if (p.measure == optimizers::ElementMeasure::kWorstCorner && p.floor && *p.floor == 0.0 &&
        r.run.free_nodes == experiments::FreeNodeRule::kInterior)
      a2 << " and by " << fmt(100 * relative_change(r.result.summary.initial_objective, r.result.summary.final_objective), 2)
         << "% with the floor that never binds (F " << fmt(r.result.summary.initial_objective) << " → "
         << fmt(r.result.summary.final_objective) << ", against the paper's " << fmt(max_f) << " → " << fmt(min_f) << ")";
  }
  a2 << ".";
  a3 << "(not in the notes) Which nodes are free after culling. Section 3 says the nodes on the boundary of the element set "
        "are fixed, so only nodes whose elements are all in the culled list move (rule \"interior\"); the optimizers' "
        "Problem frees every non-boundary node of a kept element (rule \"culled\"). The paper's counts support the first: "
     << paper["culling"]["hexes"].get<int>() << " of " << pm["hexes"].get<int>() << " hexes kept but only "
     << paper["culling"]["free_nodes"].get<int>() << " of " << pm["free_nodes"].get<int>() << " free nodes (on cube_subdiv: "
     << (primary.runs.empty() ? "–" : std::to_string(primary.runs[0].result.active_cells) + " hexes, " +
                                          std::to_string(primary.runs[0].result.free_nodes) + " free nodes under \"interior\"")
     << "), and Table IV's node column falls short of the brick's interior node count (" << table4_nodes
     << "), which only the interior rule allows when almost nothing is culled. The "
        "culled rule also lets elements outside the list that touch a free node degrade without limit, since they are "
        "checked for tangling but are not in F"
     << (std::isfinite(crushed_sj) ? " (with floor 0 it ends with min scaled Jacobian " + fmt(crushed_sj) + ")" : "")
     << ". Primary: interior; the culled rule is in the readings matrix. The culled list itself is the paper's: every "
        "element whose condition is >= p, and every element sharing a node with one (\"neighbouring elements\"; "
        "sharing a face only would keep fewer).";
  out.interpretations.push_back({"ambiguity-1", "Ambiguity 1: which \"element condition number\" (worst corner or RMS over corners).", a1.str()});
  out.interpretations.push_back({"ambiguity-2", "Ambiguity 2: the floor and Table III's F.", a2.str()});
  out.interpretations.push_back({"free-nodes", "Free nodes after culling.", a3.str()});
  out.interpretations.push_back(
      {"table3-mesh", "Table III: the mesh.",
       "The paper's mesh is not public. cube_subdiv (gmsh, a tet mesh split into hexes) is the closest public stand-in "
       "(similar size, unstructured, a few bad elements); sphere_subdiv and the Mesquite biased block are run too in the "
       "full reproduction. Our figures are compared with the paper's behaviour, not its numbers."});
  out.interpretations.push_back(
      {"table3-columns", "Table III: iteration numbering, mean, gradient, JSC.",
       "Our iteration 0 is the mesh before any step and iteration k the mesh after k line searches; the paper's row k is "
       "set beside our row k (its first row may be the initial mesh: the reader can shift by one). Mean kappa/3 is the "
       "mean over all elements of the driving measure; max grad is max |dF/dx_i| over free coordinates; min JSC is the "
       "minimum over all elements and corners of det(A_k) / (|e1| |e2| |e3|). The gradient is numerical (central "
       "differences, step 1e-6 of the node's shortest edge) as in the paper; the readings matrix uses the analytic one."});
  out.interpretations.push_back(
      {"laplace", "Laplacian smoothing \"with a tight tolerance to ensure a converged solution\".",
       "The registry's '" + laplace_name + "' optimizer with its default tolerance, no culling, no stop at target: every "
       "interior node moves until Laplace's own convergence test holds. The text's " +
       fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>()) + " for the condition-number "
       "optimization differs from Table III's last row (" + fmt(paper["rows"].back()[4].get<double>()) + "); we compare "
       "Laplace with our paper-cg run's final worst corner."});
  out.markdown = md.str();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hexshape::reproductions
