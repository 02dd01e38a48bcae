// Table III: the paper's optimizer on unstructured meshes with a few bad elements (public
// stand-ins for the paper's unpublished mesh), the trace beside the paper's, the behaviour the
// paper reports, every reading of the ambiguities, hexshape's worst-element method on the
// cutoff claim, the Laplacian comparison, and the findings where the paper's method falls short.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"
#include "reproductions/table3_checks.hpp"

#include "mesh/error.hpp"
#include "mesh/topology.hpp"
#include "metrics/quality.hpp"
#include "optimizers/problem.hpp"
#include "optimizers/registry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <sstream>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

// Rows of the numerical-gradient trace compared with the analytic one.
constexpr int kAgreementRows = 20;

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
  // Non-boundary nodes of the culled list: what "every node of a kept element moves" would free.
  int nodes_of_kept = 0;
  // Every interior node in exactly 8 hexes and 6 edge neighbours: a structured grid, on which
  // Laplacian smoothing with the boundary fixed is itself a good smoother.
  bool structured = false;
  double mean_worst = 0, mean_rms = 0, max_worst = 0, max_rms = 0;
};

MeshFacts facts_of(const RunRecord& r, double cutoff) {
  MeshFacts f;
  if (!r.initial_mesh) return f;
  const auto& m = std::get<mesh::HexMesh>(r.initial_mesh->mesh);
  f.hexes = m.num_cells();
  const mesh::HexTopology topology = mesh::build_topology(m);
  const mesh::FreeNodes all = mesh::free_nodes(m, topology);
  f.free_nodes = all.size();
  f.structured = true;
  for (int v = 0; v < m.num_points(); ++v)
    if (!topology.boundary_node[v] && topology.node_offsets[v + 1] > topology.node_offsets[v])
      f.structured = f.structured && topology.node_offsets[v + 1] - topology.node_offsets[v] == 8 &&
                     topology.edge_offsets[v + 1] - topology.edge_offsets[v] == 6;
  for (const auto& q : metrics::cell_qualities(m)) {
    f.above_worst += q.worst_condition >= cutoff;
    f.above_rms += q.rms_condition >= cutoff;
  }
  if (r.run.request.problem.cull) {
    optimizers::ProblemOptions options = r.run.request.problem;
    options.gradient = optimizers::GradientMode::kAnalytic;
    const auto problem = optimizers::make_problem(m, r.run.request.metric, options);
    std::set<int> nodes;
    for (int c : problem->active_cells())
      for (int v : m.cells[c])
        if (all.index[v] >= 0) nodes.insert(v);
    f.nodes_of_kept = static_cast<int>(nodes.size());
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

const RunRecord* by_label(const experiments::ExperimentResult& r, const std::string& label) {
  for (const RunRecord& run : r.runs)
    if (run.run.label == label) return &run;
  return nullptr;
}

double final_floored_objective(const RunRecord& r, double p) {
  if (!r.final_mesh) return std::nan("");
  return floored_objective(std::get<mesh::HexMesh>(r.final_mesh->mesh), p);
}

bool is_worst_floor_p2(const RunRecord& r) {
  const auto& p = r.run.request.problem;
  return p.measure == optimizers::ElementMeasure::kWorstCorner && !p.floor && p.cull;
}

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

  // 1. The paper's method as written on each mesh. The quick run takes the analytic gradient (the
  // same iterates up to rounding) and checks the numerical one on a short run instead.
  json primary_spec = experiment_file("table3-meshes");
  if (primary_spec["problem"]["p"].get<double>() != cutoff)
    throw std::logic_error("experiments/table3-meshes.json: p differs from the paper's cutoff");
  const std::string primary_gradient = options.quick ? "analytic" : primary_spec["problem"]["gradient"].get<std::string>();
  json numerical_spec;
  if (options.quick) {
    truncate_sweep(primary_spec, 1);
    numerical_spec = primary_spec;
    numerical_spec["name"] = "table3-numerical";
    numerical_spec["stop"]["max_iterations"] = kAgreementRows;
    numerical_spec["outputs"]["meshes"] = "none";
    primary_spec["problem"]["gradient"] = "analytic";
  }
  const experiments::ExperimentResult primary = run_spec(primary_spec, options, true);

  // 2. hexshape's worst-element method on the same meshes.
  json worst_spec = experiment_file("table3-worst");
  if (worst_spec["problem"]["p"].get<double>() != cutoff)
    throw std::logic_error("experiments/table3-worst.json: p differs from the paper's cutoff");
  if (options.quick) truncate_sweep(worst_spec, 1);
  const experiments::ExperimentResult worst = run_spec(worst_spec, options, true);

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
           [&](const RunRecord& r, const MeshFacts&) { return fmt_vs(worst_after(r), cutoff); });
  fact_row("CPU s", fmt(paper["cpu_seconds"].get<double>()) + " (" + paper["machine"].get<std::string>() + ")",
           [](const RunRecord& r, const MeshFacts&) { return fmt(r.result.summary.cpu_seconds, 3); });
  fact_row("worst-element method (" + worst_spec["optimizer"].get<std::string>() + "): worst corner κ/3 after", "–",
           [&](const RunRecord& r, const MeshFacts&) {
             const RunRecord* w = by_label(worst, r.run.label);
             return w ? fmt_vs(worst_after(*w), cutoff) + " (" + optimizers::to_string(w->result.summary.status) + ", " +
                            std::to_string(w->result.summary.iterations) + " iterations, " +
                            fmt(w->result.summary.wall_seconds, 3) + " s)"
                      : std::string("–");
           });
  md << "**The meshes** under the paper's method as written (`experiments/table3-meshes.json`: paper-cg; the worst corner "
        "drives p, floor and culling; floor p² per corner; culling; "
     << primary_gradient << " gradient on cube_subdiv, analytic on the larger meshes"
     << (options.quick ? "; quick: cube_subdiv only, with the analytic gradient (the numerical one is checked on a " +
                             std::to_string(kAgreementRows) + "-iteration run)"
                       : "")
     << ") and, in the last row, under hexshape's worst-element method (`experiments/table3-worst.json`: "
     << worst_spec["optimizer"].get<std::string>() << ", floor 0, no culling, analytic gradient, all threads):\n\n"
     << mt.str() << "\n";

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
    md << "**Trace on " << r.run.label << "** (paper's method as written, " << primary_gradient
       << " gradient) in the paper's columns (our iteration 0 is the mesh before any step; " << trace.size() << " rows"
       << (shown.size() < trace.size() ? ", a sample shown" : "") << (link.empty() ? "" : ", all in [" + link + "](" + link + ")")
       << "):\n\n" << tt.str() << "\n";
    out.data["trace"] = json::array();
    for (const auto& t : trace) out.data["trace"].push_back(optimizers::to_json(t));
  }

  // Checks (a)-(d), per mesh: (a) on the worst-element method, (b)-(d) on the paper's method.
  for (const RunRecord& r : primary.runs) {
    const std::string id = "table3." + mesh_id(r.run.label);
    const auto& s = r.result.summary;
    if (const RunRecord* w = by_label(worst, r.run.label)) {
      out.checks.push_back(table3_cutoff_check(id + ".cutoff", claim_text(paper, "cutoff"), cutoff, *w, &r));
    } else {
      Check c = make_check(id + ".cutoff", claim_text(paper, "cutoff"), "worst-cg reaches the cutoff", "");
      decide(c, false, "–", "no worst-cg run on " + r.run.label + " (experiments/table3-worst.json must list the meshes of table3-meshes.json)");
      out.checks.push_back(c);
    }

    Check t = make_check(id + ".untangled", claim_text(paper, "untangled"),
                         "the paper's method: no tangled element and min scaled Jacobian > 0 at the end",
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
    Check f = make_check(id + ".objective", claim_text(paper, "objective"),
                         "the paper's method: F (as optimized) changes by at most 10% and stays above 0",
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
    Check m = make_check(id + ".mean", claim_text(paper, "mean"),
                         "the paper's method: mean kappa/3 changes by at most 10% and does not rise",
                         "the paper's mean falls by about 4%; the same margin as for F, since both average mostly "
                         "elements the method leaves alone");
    const std::string m_measured = "mean " + fmt(m0) + " → " + fmt(m1) + " (" + fmt(100 * relative_change(m0, m1), 2) + "%)";
    if (few_bad) decide(m, relative_change(m0, m1) <= 0.10 && m1 <= m0, m_measured);
    else {
      m.measured = m_measured;
      skip(m, scope_note);
    }
    out.checks.push_back(m);

    Check j = make_check(id + ".scaled-jacobian", claim_text(paper, "scaled-jacobian"),
                         "the paper's method: min scaled Jacobian at the end > at the start",
                         "the paper's claim is a rise; any rise counts, the size depends on the mesh");
    decide(j, r.result.after.scaled_jacobian.min > r.result.before.scaled_jacobian.min,
           "min SJ " + fmt(r.result.before.scaled_jacobian.min) + " → " + fmt(r.result.after.scaled_jacobian.min));
    out.checks.push_back(j);
  }

  // 3. Every reading of the ambiguities on cube_subdiv.
  json readings_spec = experiment_file("table3-readings");
  if (options.quick) {
    json points = json::array();
    points.push_back({{"problem", {{"measure", "worst"}, {"floor", 0}}}});
    points.push_back({{"problem", {{"measure", "rms"}, {"floor", nullptr}}}});
    readings_spec["sweep"] = points;
  }
  const experiments::ExperimentResult readings = run_spec(readings_spec, options);
  MarkdownTable rt({"measure", "floor", "status", "iterations", "kept hexes / free nodes", "worst corner κ/3 after",
                    "RMS κ/3 after", "below p by its measure", "F initial → final", "F without floor initial → final",
                    "mean κ/3 (its measure)", "min SJ after", "tangled"});
  std::string reached_any;
  double best_reading_worst = std::numeric_limits<double>::infinity();
  std::string best_reading;
  for (const RunRecord& r : readings.runs) {
    const auto& p = r.run.request.problem;
    const std::string measure = optimizers::to_string(p.measure);
    const json floor_json = r.run.resolved["problem"].contains("floor") ? r.run.resolved["problem"]["floor"] : json(nullptr);
    const double rms_after = r.result.after.rms_condition.max;
    const double own_after = measure == "rms" ? rms_after : worst_after(r);
    const auto& s = r.result.summary;
    const std::string name = measure + " / " + floor_name(floor_json, p.p, measure);
    if (worst_after(r) < cutoff) reached_any += (reached_any.empty() ? "" : "; ") + name;
    if (worst_after(r) < best_reading_worst) {
      best_reading_worst = worst_after(r);
      best_reading = name;
    }
    rt.row({measure, floor_name(floor_json, p.p, measure), optimizers::to_string(s.status), std::to_string(s.iterations),
            std::to_string(r.result.active_cells) + " / " + std::to_string(r.result.free_nodes), fmt_vs(worst_after(r), cutoff),
            fmt(rms_after), own_after < cutoff ? "yes" : "no", fmt(s.initial_objective) + " → " + fmt(s.final_objective),
            (r.unfloored_initial ? fmt(*r.unfloored_initial) : "–") + " → " + (r.unfloored_final ? fmt(*r.unfloored_final) : "–"),
            fmt(driving_mean(r, true)) + " → " + fmt(driving_mean(r, false)), fmt(r.result.after.scaled_jacobian.min),
            std::to_string(r.result.after.tangled)});
    out.data["readings"].push_back({{"measure", measure}, {"floor", floor_json}, {"status", optimizers::to_string(s.status)},
                                    {"iterations", s.iterations}, {"worst_after", worst_after(r)}, {"rms_after", rms_after},
                                    {"objective", {s.initial_objective, s.final_objective}},
                                    {"min_scaled_jacobian_after", r.result.after.scaled_jacobian.min}});
  }
  md << "**Every reading** of the ambiguities with the paper's method on cube_subdiv (`experiments/table3-readings.json`, "
        "analytic gradient, culling"
     << (options.quick ? "; quick: two of the six readings, the primary one is the run above" : "") << "):\n\n"
     << rt.str() << "\n";

  // The numerical gradient against the analytic one on the same problem.
  {
    const RunRecord* numerical = nullptr;
    const RunRecord* analytic = nullptr;
    experiments::ExperimentResult numerical_runs;
    if (options.quick) {
      numerical_runs = run_spec(numerical_spec, options);
      if (!numerical_runs.runs.empty()) numerical = &numerical_runs.runs.front();
      if (!primary.runs.empty()) analytic = &primary.runs.front();
    } else {
      if (!primary.runs.empty()) numerical = &primary.runs.front();
      for (const RunRecord& r : readings.runs)
        if (is_worst_floor_p2(r)) analytic = &r;
    }
    Check g = make_check("table3.cube_subdiv.numerical-gradient",
                         "The paper's gradient is numerical (Section 4); ours is analytic where speed matters.",
                         "on cube_subdiv under the primary reading, the numerical-gradient run (central differences) and the "
                         "analytic-gradient run agree in F and in the worst corner kappa/3 to 1e-6 (relative) over their "
                         "first " + std::to_string(kAgreementRows) + " iterations",
                         "central differences with a step of 1e-6 of the node's shortest edge are accurate to about 1e-10 "
                         "relative, and the line search's accept/reject decisions amplify such differences only slowly, so "
                         "the first iterations agree far below 1e-6; a wrong gradient (sign, scale or a missing term) "
                         "differs by more than 1e-3 from the first step");
    if (!numerical || !analytic) {
      skip(g, "no run to compare");
    } else {
      const TraceAgreement a = trace_agreement(numerical->result.summary.trace, analytic->result.summary.trace, kAgreementRows + 1);
      g.data = {{"rows", a.rows}, {"objective", a.objective}, {"max_condition", a.max_condition}};
      decide(g, a.rows > 1 && a.objective <= 1e-6 && a.max_condition <= 1e-6,
             std::to_string(a.rows) + " rows: max relative difference " + fmt(a.objective, 2) + " in F, " +
                 fmt(a.max_condition, 2) + " in the worst corner");
    }
    out.checks.push_back(g);
    for (const auto& run : numerical_runs.runs) out.interrupted = out.interrupted || run.interrupted;
  }

  // 4. Other optimizers under the primary reading, those this build has.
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
                fmt_vs(worst_after(run), cutoff), fmt(run.result.after.condition.mean), fmt(run.result.after.scaled_jacobian.min),
                std::to_string(run.result.after.tangled), fmt(s.wall_seconds, 3)});
        out.data["optimizers"].push_back({{"optimizer", name}, {"status", optimizers::to_string(s.status)},
                                          {"worst_after", worst_after(run)}, {"tangled", run.result.after.tangled}});
        out.interrupted = out.interrupted || run.interrupted;
      }
    } catch (const InputError& e) {
      ot.row({name, std::string("error: ") + e.what(), "", "", "", "", "", "", ""});
    }
  }
  md << "**Other optimizers** on cube_subdiv with the paper's problem (`experiments/table3-optimizers.json`: floor p², "
        "culling, stop at the target, analytic gradient; add an optimizer there to see it here):\n\n"
     << (options.quick ? std::string("Full run only.\n") : ot.str()) << "\n";

  // 5. Every method run to its own convergence on cube_subdiv (full run only).
  experiments::ExperimentResult converged;
  if (!options.quick) converged = run_spec(experiment_file("table3-converged"), options, true);

  // 6. Laplacian smoothing, converged, against both condition-number runs.
  json laplace_spec = experiment_file("table3-laplace");
  if (options.quick) truncate_sweep(laplace_spec, 1);
  const std::string laplace_name = laplace_spec["optimizer"].get<std::string>();
  const bool available = optimizers::has_optimizer(laplace_name);
  experiments::ExperimentResult laplace;
  if (available) laplace = run_spec(laplace_spec, options);
  const std::string paper_pair = fmt(laplace_paper["laplace_worst_condition"].get<double>()) + " vs " +
                                 fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>());
  const double paper_factor = laplace_paper["laplace_worst_condition"].get<double>() /
                              laplace_paper["condition_number_optimization_worst_condition"].get<double>();
  const json mesquite_laplace = peer_run("mesquite-laplace-cube_subdiv");
  MarkdownTable lt({"mesh", "Laplace: status", "iterations", "worst corner κ/3 after", "tangled",
                    "paper-cg as written", "worst-cg", "Mesquite's Laplace (" + mesquite_laplace["source"].get<std::string>() + ")",
                    "paper: Laplace vs condition-number optimization"});
  for (const RunRecord& cg : primary.runs) {
    const std::string id = "table3." + mesh_id(cg.run.label) + ".laplace";
    const RunRecord* l = by_label(laplace, cg.run.label);
    const RunRecord* w = by_label(worst, cg.run.label);
    if (!available) {
      Check c = make_check(id, laplace_paper["text"].get<std::string>(), "converged Laplace is clearly worse", "");
      decide(c, false, "–", "optimizer not available: '" + laplace_name + "' is not in this build's optimizer registry");
      out.checks.push_back(c);
      continue;
    }
    if (!l || !w) {
      Check c = make_check(id, laplace_paper["text"].get<std::string>(), "converged Laplace is clearly worse", "");
      decide(c, false, "–", std::string("no ") + (l ? "worst-cg" : "Laplace") + " run on " + cg.run.label +
                                " (experiments/table3-laplace.json and table3-worst.json must list the meshes of table3-meshes.json)");
      out.checks.push_back(c);
      continue;
    }
    Check c = table3_laplace_check(id, laplace_paper["text"].get<std::string>(), paper_pair, paper_factor, 1.1, *l, cg, *w);
    if (facts[&cg - primary.runs.data()].structured)
      skip(c, "not applicable: " + cg.run.label + " is a structured grid (every interior node in 8 hexes), on which "
              "Laplacian smoothing with the boundary fixed returns the nodes to the grid's own even spacing; the paper's "
              "comparison is on an unstructured mesh");
    out.checks.push_back(c);
    lt.row({cg.run.label, optimizers::to_string(l->result.summary.status), std::to_string(l->result.summary.iterations),
            fmt_vs(worst_after(*l), cutoff), std::to_string(l->result.after.tangled), fmt_vs(worst_after(cg), cutoff), fmt_vs(worst_after(*w), cutoff),
            mesquite_laplace["mesh"] == cg.run.label ? fmt(mesquite_laplace["worst_condition"].get<double>()) : "–", paper_pair});
  }
  md << "**Laplacian smoothing, converged** (`experiments/table3-laplace.json`"
     << (options.quick ? "; quick: cube_subdiv only" : "") << "):\n\n" << (available ? lt.str() : "Not in this build.\n") << "\n";

  for (const experiments::ExperimentResult* r :
       std::initializer_list<const experiments::ExperimentResult*>{&primary, &worst, &readings, &converged, &laplace})
    for (const auto& run : r->runs) out.interrupted = out.interrupted || run.interrupted;

  // Findings. 1: the paper's method as written and the cutoff.
  {
    const double floor_bound = cutoff * cutoff - 1;
    MarkdownTable ft({"mesh", "paper-cg as written: worst κ/3 after", "status", "iterations",
                      "floored F (all elements) at its end", "worst-cg: worst κ/3 after", "status",
                      "floored F at worst-cg's end"});
    int reached = 0, local_minima = 0;
    Finding f;
    f.id = "table3.paper-method-cutoff";
    for (const RunRecord& r : primary.runs) {
      const RunRecord* w = by_label(worst, r.run.label);
      const double f_paper = final_floored_objective(r, cutoff);
      const double f_worst = w ? final_floored_objective(*w, cutoff) : std::nan("");
      reached += worst_after(r) < cutoff;
      local_minima += r.result.summary.status == optimizers::Status::kLocalMinimum;
      ft.row({r.run.label, fmt_vs(worst_after(r), cutoff), optimizers::to_string(r.result.summary.status),
              std::to_string(r.result.summary.iterations), fmt(f_paper, 6), w ? fmt_vs(worst_after(*w), cutoff) : "–",
              w ? optimizers::to_string(w->result.summary.status) : "–", fmt(f_worst, 6)});
      f.data["meshes"].push_back({{"mesh", r.run.label}, {"paper_cg_worst", worst_after(r)},
                                  {"paper_cg_status", optimizers::to_string(r.result.summary.status)},
                                  {"paper_cg_floored_objective", std::isfinite(f_paper) ? json(f_paper) : json(nullptr)},
                                  {"worst_cg_worst", w ? json(worst_after(*w)) : json(nullptr)},
                                  {"worst_cg_floored_objective", std::isfinite(f_worst) ? json(f_worst) : json(nullptr)}});
    }
    const int n = static_cast<int>(primary.runs.size());
    f.title = reached == n ? "The paper's method as written reaches the cutoff on every mesh"
                           : "The paper's method as written stops above the cutoff (" + std::to_string(n - reached) +
                                 " of " + std::to_string(n) + " meshes)";
    std::ostringstream t;
    t << "Table III's claim (a) is that the worst element falls below the cutoff p = " << fmt(cutoff) << ". The paper's "
      << "method as written (paper-cg, floor p² = " << fmt(cutoff * cutoff) << " per corner, culling) reaches it on "
      << reached << " of " << n << " meshes; " << local_minima << " of the runs stop because no step along the CG "
      << "direction or steepest descent lowers F (local-minimum). Under the other readings of the ambiguities ("
      << readings.runs.size() << " run on cube_subdiv" << (options.quick ? " in this quick run; six in the full run" : "")
      << ") the worst corner reaches the cutoff "
      << (reached_any.empty() ? std::string("under none: the lowest is ") + fmt(best_reading_worst) + " (" + best_reading + ")"
                              : "under: " + reached_any)
      << ". hexshape's worst-element method (worst-cg, floor 0, no culling) reaches it on "
      << std::count_if(worst.runs.begin(), worst.runs.end(), [&](const RunRecord& w) { return worst_after(w) < cutoff; })
      << " of " << worst.runs.size() << ", and that run decides the cutoff check.";
    // The same method with the other gradient: where it ends shows how flat the valley it stops in is.
    if (!primary.runs.empty() && primary.runs[0].run.request.problem.gradient == optimizers::GradientMode::kNumerical)
      for (const RunRecord& r : readings.runs)
        if (is_worst_floor_p2(r)) {
          const RunRecord& n = primary.runs[0];
          t << " On " << n.run.label << " the numerical-gradient run ends at " << fmt(worst_after(n)) << " after "
            << n.result.summary.iterations << " iterations, the analytic-gradient one (readings matrix) at "
            << fmt(worst_after(r)) << " after " << r.result.summary.iterations
            << ": they agree over the first iterations (check numerical-gradient) and then part, each stopping where no "
               "step lowers F, so which local minimum is reached depends on the rounding of the gradient.";
          f.data["gradient_spread"] = {{"numerical", worst_after(n)}, {"analytic", worst_after(r)}};
        }
    t << "\n\n"
      << ft.str() << "\n"
      << "Why: the floored objective is an average, F = (1/N) Σ_n (1/8) Σ_k max((κ_k/3)², p²) − 1 >= p² − 1 = "
      << fmt(floor_bound) << " (Ambiguity 2), with equality exactly when every corner is below p. Its global minimum is "
         "therefore a mesh that meets the cutoff, and worst-cg's end is one (floored F = " << fmt(floor_bound)
      << " wherever its worst corner is below p). paper-cg's end has a larger floored F: it is a local minimum of the "
         "floored objective, where lowering the worst corner would cost its neighbours more, in the average, than it "
         "gains. The objective weighs one bad corner 1/(8N) like any other, so nothing in it pulls the worst element down "
         "once the average stops falling; worst-cg raises the corner distortions to powers q = 1, 2, 4, ... (an L^q norm "
         "that tends to the maximum), which does.";
    f.text = t.str();
    out.findings.push_back(f);
  }

  // 2: the average, the worst element, Mesquite and Laplace on cube_subdiv.
  if (!primary.runs.empty()) {
    const RunRecord& cg = primary.runs.front();
    const RunRecord* w = by_label(worst, cg.run.label);
    const RunRecord* l = by_label(laplace, cg.run.label);
    const RunRecord* average = converged.runs.size() > 0 ? &converged.runs[0] : nullptr;
    const RunRecord* completion = converged.runs.size() > 1 ? &converged.runs[1] : nullptr;
    MarkdownTable at({"method", "objective", "stops", "worst κ/3 after", "min SJ after", "status", "iterations", "wall s"});
    auto row = [&](const std::string& method, const std::string& objective, const std::string& stops, const RunRecord* r) {
      if (!r) {
        at.row({method, objective, stops, options.quick ? "full run only" : "–", "", "", "", ""});
        return;
      }
      const auto& s = r->result.summary;
      at.row({method, objective, stops, fmt_vs(worst_after(*r), cutoff), fmt(r->result.after.scaled_jacobian.min),
              optimizers::to_string(s.status), std::to_string(s.iterations), fmt(s.wall_seconds, 3)});
    };
    row("paper-cg as written", "average of floored (κ/3)², floor p², culled list", "at p = " + fmt(cutoff) + " or a local minimum", &cg);
    row("paper-cg, plain average", "average of (κ/3)², floor 0, all elements", "convergence", average);
    // Mesquite's figures on this mesh (reproductions/paper/peers.json), each beside our run of the same kind.
    auto peer_row = [&](const json& p, const std::string& objective) {
      at.row({p["method"].get<std::string>() + " (reference, " + p["source"].get<std::string>() + ")", objective,
              "convergence", fmt(p["worst_condition"].get<double>()),
              p.contains("min_scaled_jacobian") ? fmt(p["min_scaled_jacobian"].get<double>()) : "", "", "",
              p.contains("seconds") ? fmt(p["seconds"].get<double>(), 3) : ""});
    };
    const json mesquite_cg = peer_run("mesquite-condition-cg-cube_subdiv");
    const bool peers_here = mesquite_cg["mesh"] == cg.run.label;
    const double mesquite = peers_here ? mesquite_cg["worst_condition"].get<double>() : std::nan("");
    if (peers_here) peer_row(mesquite_cg, "average of the corner condition numbers");
    row("worst-cg", "L^q continuation of the corner distortions, floor 0, all elements", "at p = " + fmt(cutoff), w);
    row("worst-cg to completion", "the same", "all stages done", completion);
    row("Laplace, converged", "none (node averaging)", "convergence", l);
    if (mesquite_laplace["mesh"] == cg.run.label) peer_row(mesquite_laplace, "none (node averaging)");
    at.row({"paper (Table III, last row / text)", "", "", fmt(paper["rows"].back()[4].get<double>()) + " / " +
                fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>()) + " (Laplace " +
                fmt(laplace_paper["laplace_worst_condition"].get<double>()) + ")", fmt(paper["rows"].back()[5].get<double>()), "", "", ""});
    Finding f;
    f.id = "table3.average-and-worst";
    f.title = "The average, the worst element and the peers on " + cg.run.label;
    std::ostringstream t;
    t << "The paper's objective is an average of corner distortions; what Table III reports is the worst element. "
         "The methods below differ only in what they minimize and when they stop (same mesh, same metric"
      << (options.quick ? "; the converged runs are in the full run only" : "") << "):\n\n" << at.str() << "\n";
    if (average && std::isfinite(mesquite))
      t << "Cross-check: our plain average run to convergence ends at " << fmt_vs(worst_after(*average), cutoff) << ", Mesquite's "
        << "condition-number CG (an independent implementation of the same average) at " << fmt(mesquite) << ": "
        << fmt(100 * std::abs(worst_after(*average) - mesquite) / mesquite, 2) << "% apart. ";
    if (average)
      t << "The plain average ends at " << fmt_vs(worst_after(*average), cutoff) << ", the paper's method as written (floor and "
        << "culling) at " << fmt_vs(worst_after(cg), cutoff) << (worst_after(cg) < cutoff ? ", below" : ", above") << " the cutoff "
        << fmt(cutoff) << ". ";
    if (w)
      t << "Minimizing the worst element itself (worst-cg) ends at " << fmt_vs(worst_after(*w), cutoff)
        << (completion ? " when stopped at the target and at " + fmt_vs(worst_after(*completion), cutoff) + " run to completion (the paper's text: " +
                             fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>()) + ")"
                       : "")
        << ". ";
    if (l) {
      double best = worst_after(cg);
      for (const RunRecord* r : {w, average, completion})
        if (r) best = std::min(best, worst_after(*r));
      t << (peers_here ? "Our converged Laplace (" : "Converged Laplace (") << l->result.after.tangled << " tangled) ends at "
        << fmt(worst_after(*l)) << (peers_here ? ", Mesquite's at " + fmt(mesquite_laplace["worst_condition"].get<double>()) : "")
        << ", " << fmt(worst_after(*l) / best, 3) << " times the best condition-number run's worst element (the paper: "
        << fmt(laplace_paper["laplace_worst_condition"].get<double>()) << " against "
        << fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>()) << ").";
    }
    f.text = t.str();
    f.data = {{"paper_cg", worst_after(cg)}, {"worst_cg", w ? json(worst_after(*w)) : json(nullptr)},
              {"average_converged", average ? json(worst_after(*average)) : json(nullptr)},
              {"worst_cg_completion", completion ? json(worst_after(*completion)) : json(nullptr)},
              {"laplace", l ? json(worst_after(*l)) : json(nullptr)},
              {"mesquite", std::isfinite(mesquite) ? json(mesquite) : json(nullptr)},
              {"mesquite_laplace", peers_here ? mesquite_laplace["worst_condition"] : json(nullptr)}};
    out.findings.push_back(f);
  }

  // The interpretations, with the figures they rest on.
  double min_f = std::numeric_limits<double>::infinity(), max_f = 0;
  for (const auto& row : paper["rows"]) {
    min_f = std::min(min_f, row[1].get<double>());
    max_f = std::max(max_f, row[1].get<double>());
  }
  const json& first_row = paper["rows"].front();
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
    a1 << " A caveat: on cube_subdiv the worst corner " << (t[1].max_condition > t[0].max_condition ? "rises" : "changes")
       << " in the first step (" << fmt(t[0].max_condition) << " → " << fmt(t[1].max_condition)
       << "), so the max alone could also be one measure before and after iteration 1; the mean cannot (it falls slowly "
          "and monotonically in the paper and here: "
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
        "scale; readings (i) and (ii) are run beside it, and the matrix shows F with and without the floor. The same bound "
        "explains the first finding: a mesh meets the cutoff exactly when the floored F equals p^2 - 1. Table III's F "
        "changes by " << fmt(100 * (max_f - min_f) / max_f, 2) << "% over its ten iterations";
  if (!primary.runs.empty()) {
    const auto& s = primary.runs.front().result.summary;
    a2 << "; on cube_subdiv F changes by " << fmt(100 * relative_change(s.initial_objective, s.final_objective), 2)
       << "% with the binding floor p^2";
  }
  for (const RunRecord& r : readings.runs) {
    const auto& p = r.run.request.problem;
    if (p.measure == optimizers::ElementMeasure::kWorstCorner && p.floor && *p.floor == 0.0)
      a2 << " and by " << fmt(100 * relative_change(r.result.summary.initial_objective, r.result.summary.final_objective), 2)
         << "% with the floor that never binds (F " << fmt(r.result.summary.initial_objective) << " → "
         << fmt(r.result.summary.final_objective) << ", against the paper's " << fmt(max_f) << " → " << fmt(min_f) << ")";
  }
  a2 << ".";
  const json table4 = paper_data("table4");
  const json& t4 = table4["rows"].front();
  const int t4_n = static_cast<int>(std::lround(std::cbrt(t4[1].get<double>())));
  a3 << "(not in the notes) The optimizers' Problem (optimizers/problem.hpp) frees the non-boundary nodes of the elements "
        "whose condition is >= p, and E, the element list of F, is every element touching a free node: the bad elements "
        "and all their neighbours, which are exactly the elements that can move. The paper's counts fit this reading and "
        "not the others: Table III keeps " << paper["culling"]["hexes"].get<int>() << " of " << pm["hexes"].get<int>()
     << " hexes around " << pm["elements_above_cutoff"].get<int>() << " bad ones but frees only "
     << paper["culling"]["free_nodes"].get<int>() << " nodes, at most 8 per bad hex, far fewer than the kept hexes' own "
        "nodes; Table IV's smallest brick keeps " << t4[2].get<int>() << " of " << t4[1].get<int>() << " hexes but frees "
     << t4[3].get<int>() << " of its " << (t4_n - 1) * (t4_n - 1) * (t4_n - 1) << " interior nodes, so some interior nodes "
        "of kept hexes stay fixed, which only the bad-element rule allows when almost nothing is culled.";
  if (!primary.runs.empty() && !facts.empty())
    a3 << " On cube_subdiv: " << facts[0].above_worst << " bad hexes, " << primary.runs[0].result.active_cells << " in E, "
       << primary.runs[0].result.free_nodes << " free nodes, against " << facts[0].nodes_of_kept
       << " non-boundary nodes of the hexes in E (the paper: " << paper["culling"]["free_nodes"].get<int>() << " against "
       << paper["culling"]["hexes"].get<int>() << " kept hexes).";
  a3 << " Nothing outside E can move, so no element outside the objective can degrade. Table IV's amplitude study shows "
        "both of its columns beside ours.";
  out.interpretations.push_back({"ambiguity-1", "Ambiguity 1: which \"element condition number\" (worst corner or RMS over corners).", a1.str()});
  out.interpretations.push_back({"ambiguity-2", "Ambiguity 2: the floor and Table III's F.", a2.str()});
  out.interpretations.push_back({"free-nodes", "Which nodes are free after culling.", a3.str()});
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
       "differences, step 1e-6 of the node's shortest edge) as in the paper in the full run; the quick run and the "
       "readings matrix use the analytic one, checked against the numerical one over the first " +
           std::to_string(kAgreementRows) + " iterations."});
  out.interpretations.push_back(
      {"table3-cutoff", "Table III's claim (a): whose method reaches the cutoff.",
       "The claim is that condition-number optimization brings the worst element below p. The paper's method as written "
       "stops at a local minimum above p on our meshes (first finding), so the check is made with hexshape's "
       "worst-element method (worst-cg: the paper's CG and line search on an L^q continuation of the same corner "
       "distortions; same metric, floor 0, no culling), with the paper's method's figures beside it. Checks (b)-(d) "
       "are made on the paper's method."});
  out.interpretations.push_back(
      {"laplace", "Laplacian smoothing \"with a tight tolerance to ensure a converged solution\".",
       "The registry's '" + laplace_name + "' optimizer with its default tolerance, no culling, no stop at target: every "
       "interior node moves until Laplace's own convergence test holds. The text's " +
       fmt(laplace_paper["condition_number_optimization_worst_condition"].get<double>()) + " for the condition-number "
       "optimization differs from Table III's last row (" + fmt(paper["rows"].back()[4].get<double>()) + "); we compare "
       "Laplace with both of our condition-number runs (the paper's method as written and worst-cg)."});
  out.markdown = md.str();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hexshape::reproductions
