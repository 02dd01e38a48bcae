// Table IV: CPU time against mesh size on a perturbed brick, the timing fit CPU = c N^a and its
// extrapolation to a million nodes; continued past the paper with the fast configuration.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"
#include "reproductions/table4_fit.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace hexshape::reproductions {
namespace {

using experiments::RunRecord;
using nlohmann::json;

struct PaperRow {
  double size;
  int hexes, kept, nodes;
  double cpu;
};

std::vector<PaperRow> paper_rows(const json& paper) {
  std::vector<PaperRow> rows;
  for (const auto& r : paper["rows"])
    rows.push_back({r[0].get<double>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>(), r[4].get<double>()});
  return rows;
}

const PaperRow* paper_row_for(const std::vector<PaperRow>& rows, int hexes) {
  for (const auto& r : rows)
    if (r.hexes == hexes) return &r;
  return nullptr;
}

std::string hours(double seconds) { return fmt(seconds / 3600.0, 3) + " h"; }

bool reached(const RunRecord& r, double target) {
  return r.result.summary.status == optimizers::Status::kTargetReached && worst_after(r) < target && r.result.after.tangled == 0;
}

void set_amplitude(json& spec, double amplitude) { spec["mesh"]["perturb"]["amplitude"] = amplitude; }

// The fast configuration: the one patch of table4-fast.json's first sweep axis.
const json& fast_configuration(const json& spec) { return spec["sweep"]["product"][0]["patches"][0]; }

// Keeps the size values of table4-fast.json's second axis whose cell count is in `cells`.
void keep_fast_sizes(json& spec, const std::set<int>& cells) {
  json& values = spec["sweep"]["product"][1]["values"];
  json kept = json::array();
  for (const auto& v : values)
    if (cells.count(v[1].get<int>())) kept.push_back(v);
  values = kept;
}

std::string configuration_text(const json& patch) {
  const json& p = patch["problem"];
  std::string floor = p.contains("floor") && !p["floor"].is_null() ? fmt(p["floor"].get<double>()) : "p²";
  const json& o = patch["optimizer"];
  const std::string name = o.is_string() ? o.get<std::string>() : o.is_object() ? o.value("name", std::string("?")) : o.dump();
  return "`" + name + "`, floor " + floor + ", " +
         (p.value("cull", true) ? "culling" : "no culling") + ", " + p.value("gradient", std::string("analytic")) +
         " gradient, " + (p.value("threads", 0) == 0 ? std::string("all threads") : std::to_string(p["threads"].get<int>()) + " thread(s)");
}

}  // namespace

ReproductionResult reproduce_table4(const ReproduceOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  ReproductionResult out;
  out.id = "table4";
  out.title = "Table IV: CPU time against mesh size";
  const json paper = paper_data("table4");
  const std::vector<PaperRow> rows = paper_rows(paper);
  const double target = paper["target"].get<double>();
  const std::size_t quick_sizes = 3;
  std::set<int> paper_hexes;
  for (const auto& r : rows) paper_hexes.insert(r.hexes);
  std::ostringstream md;
  md << "Source: " << paper["source"]["document"].get<std::string>() << ", Table " << paper["source"]["table"].get<std::string>()
     << " (lines " << paper["source"]["lines"][0] << "–" << paper["source"]["lines"][1] << ") and the text after it (line "
     << paper["fit"]["line"] << ").\n\n";

  // 1. Which perturbation amplitude makes culling keep and free as many as the paper's brick did.
  json study = experiment_file("table4-amplitudes");
  if (options.quick) {
    json& sizes = study["sweep"]["product"][1]["values"];
    sizes.erase(sizes.begin() + quick_sizes, sizes.end());
  }
  const experiments::ExperimentResult amplitudes = run_spec(study, options);
  std::map<double, std::map<int, CullCounts>> cells;  // amplitude -> hexes -> counts
  for (const RunRecord& r : amplitudes.runs)
    cells[r.run.mesh.amplitude][r.result.before.cells] = {r.result.active_cells, r.result.free_nodes};
  std::map<int, CullCounts> paper_counts;
  for (const auto& r : rows) paper_counts[r.hexes] = {r.kept, r.nodes};
  const std::vector<AmplitudeScore> scores = score_amplitudes(cells, paper_counts);
  const int best = best_amplitude(scores);
  if (best < 0) throw std::logic_error("experiments/table4-amplitudes.json: sweep: no amplitude was run");
  const AmplitudeScore& chosen_score = scores[best];
  const double chosen = chosen_score.amplitude;
  const AmplitudeScore* best_kept = &scores[0];
  const AmplitudeScore* best_free = &scores[0];
  const AmplitudeScore* best_sum = &scores[0];
  for (const auto& sc : scores) {
    if (sc.kept_error < best_kept->kept_error) best_kept = &sc;
    if (sc.free_error < best_free->free_error) best_free = &sc;
    if (sc.total() < best_sum->total()) best_sum = &sc;
  }
  std::vector<int> study_hexes;
  for (const auto& [h, _] : cells.begin()->second) study_hexes.push_back(h);
  std::vector<std::string> header = {"amplitude"};
  for (int h : study_hexes) {
    const PaperRow* pr = paper_row_for(rows, h);
    header.push_back(std::to_string(h) + " hexes: kept / free (paper " + (pr ? std::to_string(pr->kept) + " / " + std::to_string(pr->nodes) : "–") + ")");
  }
  header.push_back("Σ|kept − paper|");
  header.push_back("Σ|free − paper|");
  header.push_back("sum");
  header.push_back("worst relative deviation");
  MarkdownTable st(header);
  for (const auto& sc : scores) {
    std::vector<std::string> row = {sc.amplitude == chosen ? "**" + fmt(sc.amplitude) + "**" : fmt(sc.amplitude)};
    for (const auto& [h, c] : cells.at(sc.amplitude)) row.push_back(std::to_string(c.kept) + " / " + std::to_string(c.free));
    row.push_back(std::to_string(sc.kept_error));
    row.push_back(std::to_string(sc.free_error));
    row.push_back(std::to_string(sc.total()));
    row.push_back(fmt(100 * sc.worst_relative, 3) + "%");
    st.row(row);
    out.data["amplitude_study"].push_back({{"amplitude", sc.amplitude}, {"kept_error", sc.kept_error},
                                           {"free_error", sc.free_error}, {"worst_relative", sc.worst_relative}});
  }
  out.data["amplitude"] = chosen;
  md << "**Perturbation amplitude** (`experiments/table4-amplitudes.json`: hexes kept by culling at p = " << fmt(target)
     << " and free nodes, seed 1" << (options.quick ? "; quick: the three smallest sizes" : "")
     << "). The amplitude whose worst relative deviation |ours − paper| / paper, over every size and both columns, is "
        "smallest is used below: **" << fmt(chosen) << "** (" << fmt(100 * chosen_score.worst_relative, 3) << "%)"
     << (best_sum != &chosen_score ? "; the smallest sum of counts would pick " + fmt(best_sum->amplitude) + " (worst " +
                                         fmt(100 * best_sum->worst_relative, 3) + "%), decided by the largest bricks"
                                   : "")
     << ".\n\n"
     << st.str() << "\n";

  // 2. The paper-faithful and the fast configuration on the same meshes.
  json faithful = experiment_file("table4-paper");
  json fast = experiment_file("table4-fast");
  const json configuration = fast_configuration(fast);
  for (json* s : {&faithful, &fast}) set_amplitude(*s, chosen);
  if (options.quick) {
    truncate_sweep(faithful, quick_sizes);
    std::set<int> keep;
    for (std::size_t i = 0; i < quick_sizes && i < rows.size(); ++i)
      keep.insert(static_cast<int>(std::lround(std::cbrt(rows[i].hexes))));
    keep.insert(40);  // 100^3 belongs to the full run
    keep_fast_sizes(fast, keep);
  }
  const experiments::ExperimentResult paper_runs = run_spec(faithful, options);
  const experiments::ExperimentResult fast_all = run_spec(fast, options);
  std::vector<const RunRecord*> fast_paper, fast_large;
  for (const RunRecord& r : fast_all.runs) (paper_hexes.count(r.result.before.cells) ? fast_paper : fast_large).push_back(&r);

  Check setup = make_check("table4.setup", "A brick of side 10 meshed at sizes 1.0 to 0.5: 1000 to 8000 hexes (Table IV).",
                           "every run's hex count equals the paper's for that size",
                           "a setup fact (cells per direction), not a measurement");
  Check culled = make_check("table4.culled", "Hexes not culled (Table IV, third column).",
                            "|hexes kept - paper| <= 1% of the hexes at every size",
                            "the paper's perturbation is unknown; ours is random, and changing only the seed moves the "
                            "kept count by several hexes at these sizes, so an exact match would be luck; 1% of the hexes "
                            "is a few times that spread and still far below what a wrong amplitude gives (see the study)");
  Check free = make_check("table4.free-nodes", "Number of nodes after culling (Table IV, fourth column).",
                          "|free nodes - paper| <= 3% of the paper's count at every size",
                          "the free nodes are the non-boundary nodes of the elements above p, so their count follows the "
                          "number of bad elements, which the random perturbation sets only up to a few percent (the "
                          "study's rows move by about that between neighbouring amplitudes); 3% still separates the "
                          "reading of culling that fits the paper from one that frees every interior node of a kept hex");
  Check target_paper = make_check("table4.target.paper", "Every mesh improved until the worst condition number is below 2.",
                                  "paper-faithful configuration: stops at the target, worst corner kappa/3 < 2, untangled, at every size",
                                  "the stopping rule itself: no tolerance");
  Check target_fast = make_check("table4.target.fast", "Every mesh improved until the worst condition number is below 2.",
                                 "fast configuration: stops at the target, worst corner kappa/3 < 2, untangled, at every size of the paper",
                                 "the stopping rule itself: no tolerance");

  MarkdownTable tt({"size", "hexes (paper / ours)", "not culled (paper / ours)", "nodes (paper / ours)", "CPU s (paper)",
                    "CPU s", "wall s", "iterations", "evaluations", "fast: free nodes", "fast: CPU s", "fast: wall s",
                    "fast: iterations", "fast: evaluations"});
  bool setup_ok = !paper_runs.runs.empty(), culled_ok = !paper_runs.runs.empty(), free_ok = !paper_runs.runs.empty();
  std::string setup_measured, culled_measured, free_measured;
  std::vector<std::pair<double, double>> faithful_points, fast_cpu_points, fast_wall_points, paper_points;
  for (const auto& r : rows) paper_points.emplace_back(r.nodes, r.cpu);
  for (std::size_t i = 0; i < paper_runs.runs.size(); ++i) {
    const RunRecord& r = paper_runs.runs[i];
    const RunRecord* f = i < fast_paper.size() ? fast_paper[i] : nullptr;
    const PaperRow* pr = paper_row_for(rows, r.result.before.cells);
    setup_ok = setup_ok && pr != nullptr;
    setup_measured += (setup_measured.empty() ? "" : ", ") + std::to_string(r.result.before.cells);
    if (pr) {
      culled_ok = culled_ok && std::abs(r.result.active_cells - pr->kept) <= 0.01 * pr->hexes;
      culled_measured += (culled_measured.empty() ? "" : ", ") + std::to_string(r.result.active_cells) + " (paper " +
                         std::to_string(pr->kept) + ")";
      free_ok = free_ok && std::abs(r.result.free_nodes - pr->nodes) <= 0.03 * pr->nodes;
      free_measured += (free_measured.empty() ? "" : ", ") + std::to_string(r.result.free_nodes) + " (paper " +
                       std::to_string(pr->nodes) + ")";
    }
    const auto& s = r.result.summary;
    faithful_points.emplace_back(r.result.free_nodes, s.cpu_seconds);
    if (f) {
      fast_cpu_points.emplace_back(f->result.free_nodes, f->result.summary.cpu_seconds);
      fast_wall_points.emplace_back(f->result.free_nodes, f->result.summary.wall_seconds);
    }
    tt.row({pr ? fmt(pr->size, 2) : r.run.label, (pr ? std::to_string(pr->hexes) : "–") + " / " + std::to_string(r.result.before.cells),
            (pr ? std::to_string(pr->kept) : "–") + " / " + std::to_string(r.result.active_cells),
            (pr ? std::to_string(pr->nodes) : "–") + " / " + std::to_string(r.result.free_nodes), pr ? fmt(pr->cpu, 3) : "–",
            fmt(s.cpu_seconds, 3), fmt(s.wall_seconds, 3), std::to_string(s.iterations), std::to_string(s.evaluations),
            f ? std::to_string(f->result.free_nodes) : "–", f ? fmt(f->result.summary.cpu_seconds, 3) : "–",
            f ? fmt(f->result.summary.wall_seconds, 3) : "–", f ? std::to_string(f->result.summary.iterations) : "–",
            f ? std::to_string(f->result.summary.evaluations) : "–"});
    out.data["rows"].push_back({{"hexes", r.result.before.cells},
                                {"kept", r.result.active_cells},
                                {"free_nodes", r.result.free_nodes},
                                {"paper", {{"cpu_seconds", s.cpu_seconds}, {"wall_seconds", s.wall_seconds},
                                           {"iterations", s.iterations}, {"evaluations", s.evaluations},
                                           {"status", optimizers::to_string(s.status)}, {"worst_after", worst_after(r)}}},
                                {"fast", f ? json{{"free_nodes", f->result.free_nodes},
                                                  {"cpu_seconds", f->result.summary.cpu_seconds},
                                                  {"wall_seconds", f->result.summary.wall_seconds},
                                                  {"iterations", f->result.summary.iterations},
                                                  {"evaluations", f->result.summary.evaluations},
                                                  {"status", optimizers::to_string(f->result.summary.status)},
                                                  {"worst_after", worst_after(*f)}}
                                           : json(nullptr)}});
  }
  decide(setup, setup_ok, "hexes " + setup_measured);
  decide(culled, culled_ok, "kept " + culled_measured + " at amplitude " + fmt(chosen));
  decide(free, free_ok, "free nodes " + free_measured + " at amplitude " + fmt(chosen));
  auto target_check = [&](Check& c, const std::vector<const RunRecord*>& runs) {
    bool ok = !runs.empty();
    std::string m;
    for (const RunRecord* r : runs) {
      ok = ok && reached(*r, target);
      m += (m.empty() ? "" : "; ") + std::to_string(r->result.before.cells) + " hexes: " +
           optimizers::to_string(r->result.summary.status) + ", worst " + fmt(worst_before(*r)) + " → " + fmt_vs(worst_after(*r), target) +
           ", tangled " + std::to_string(r->result.after.tangled);
    }
    decide(c, ok, m);
  };
  std::vector<const RunRecord*> faithful_list;
  for (const RunRecord& r : paper_runs.runs) faithful_list.push_back(&r);
  target_check(target_paper, faithful_list);
  target_check(target_fast, fast_paper);
  for (Check* c : {&setup, &culled, &free, &target_paper, &target_fast}) out.checks.push_back(*c);

  md << "**Our Table IV** beside the paper's. Paper-faithful (`experiments/table4-paper.json`): `"
     << faithful["optimizer"].get<std::string>() << "`, " << faithful["problem"]["gradient"].get<std::string>()
     << " gradient, floor p² = " << fmt(target * target) << ", culling, one thread. Fast (`experiments/table4-fast.json`, "
        "the configuration is one field there): " << configuration_text(configuration)
     << (options.quick ? "; quick: the three smallest sizes" : "")
     << ". Nodes = free nodes (after culling for the paper-faithful runs; every interior node for the fast ones, which do "
        "not cull). CPU s = process CPU time of the optimization, wall s = its elapsed time.\n\n"
     << tt.str() << "\n";

  // 3. The timing fits and their extrapolation.
  std::vector<std::pair<double, double>> fast_wall_all = fast_wall_points, fast_cpu_all = fast_cpu_points, large_wall;
  for (const RunRecord* r : fast_large) {
    fast_wall_all.emplace_back(r->result.free_nodes, r->result.summary.wall_seconds);
    fast_cpu_all.emplace_back(r->result.free_nodes, r->result.summary.cpu_seconds);
    large_wall.emplace_back(r->result.free_nodes, r->result.summary.wall_seconds);
  }
  const Fit ours = fit_power_law(faithful_points), theirs = fit_power_law(paper_points);
  const Fit fast_cpu = fit_power_law(fast_cpu_points), fast_wall = fit_power_law(fast_wall_points);
  const Fit fast_cpu_ext = fit_power_law(fast_cpu_all), fast_wall_ext = fit_power_law(fast_wall_all);
  const Fit fast_wall_large = fit_power_law(large_wall);
  Fit stated;
  stated.c = paper["fit"]["c"].get<double>();
  stated.a = paper["fit"]["a"].get<double>();
  stated.valid = true;
  const double n_big = paper["extrapolation"]["nodes"].get<double>();
  MarkdownTable ft({"fit of", "sizes", "c", "a", "time for " + fmt(n_big) + " nodes", "points"});
  auto fit_row = [&](const std::string& what, const std::string& sizes, const Fit& f) {
    if (!f.valid) ft.row({what, sizes, "–", "–", "–", std::to_string(f.points)});
    else ft.row({what, sizes, fmt(f.c, 3), fmt(f.a, 3), hours(f.at(n_big)), std::to_string(f.points)});
  };
  ft.row({"paper, as stated", "the paper's", fmt(stated.c), fmt(stated.a),
          hours(stated.at(n_big)) + " (paper: " + fmt(paper["extrapolation"]["hours"].get<double>()) + " h)", "–"});
  fit_row("paper's rows, least squares", "the paper's", theirs);
  fit_row("ours, paper-faithful (CPU s)", "the paper's", ours);
  fit_row("ours, fast (CPU s)", "the paper's", fast_cpu);
  fit_row("ours, fast (wall s)", "the paper's", fast_wall);
  fit_row("ours, fast (CPU s)", "the paper's and 40³" + std::string(options.quick ? "" : ", 100³"), fast_cpu_ext);
  fit_row("ours, fast (wall s)", "the paper's and 40³" + std::string(options.quick ? "" : ", 100³"), fast_wall_ext);
  if (fast_wall_large.points >= 2) fit_row("ours, fast (wall s)", "40³ and 100³ only", fast_wall_large);

  // What a node-iteration costs at each size shows the fixed costs of the small runs.
  MarkdownTable ct({"hexes", "fast: free nodes", "iterations", "wall s", "µs per node and iteration"});
  std::vector<double> per_node_iteration;
  for (const RunRecord& r : fast_all.runs) {
    const auto& s = r.result.summary;
    const double us = s.iterations > 0 && r.result.free_nodes > 0 ? 1e6 * s.wall_seconds / (static_cast<double>(s.iterations) * r.result.free_nodes)
                                                                  : std::nan("");
    per_node_iteration.push_back(us);
    ct.row({std::to_string(r.result.before.cells), std::to_string(r.result.free_nodes), std::to_string(s.iterations),
            fmt(s.wall_seconds, 3), fmt(us, 3)});
  }
  double small_cost = std::nan(""), large_cost = std::nan("");
  if (!per_node_iteration.empty()) {
    small_cost = per_node_iteration.front();
    large_cost = per_node_iteration.back();
  }
  md << "**Timing fits** time = c·N^a, least squares on log–log, N = free nodes. The fast runs on the paper's sizes last "
        "fractions of a second and take a handful of iterations whose number varies from size to size, and part of each "
        "iteration is a fixed cost that does not grow with N (starting the threads of each parallel loop, measuring the "
        "whole mesh's quality for the trace, the continuation stages' set-up): per node and iteration the smallest fast "
        "run costs "
     << fmt(small_cost, 3) << " µs, the largest " << fmt(large_cost, 3)
     << " µs. A power law fitted on those sizes alone measures that noise, not the growth with N; the rows with the larger "
        "bricks include measured times "
     << (options.quick ? "up to 40³ (100³ in the full run)" : "up to 100³") << ":\n\n"
     << ft.str() << "\n" << ct.str() << "\n";

  auto fit_json = [&](const Fit& f) {
    if (!f.valid) return json{{"c", nullptr}, {"a", nullptr}, {"seconds_at", nullptr}, {"points", f.points}};
    return json{{"c", f.c}, {"a", f.a}, {"seconds_at", f.at(n_big)}, {"points", f.points}};
  };
  out.data["fit"] = {{"paper_stated", fit_json(stated)}, {"paper_rows", fit_json(theirs)}, {"faithful", fit_json(ours)},
                     {"fast_cpu", fit_json(fast_cpu)}, {"fast_wall", fit_json(fast_wall)},
                     {"fast_cpu_extended", fit_json(fast_cpu_ext)}, {"fast_wall_extended", fit_json(fast_wall_ext)},
                     {"fast_wall_large_only", fit_json(fast_wall_large)}, {"nodes", n_big}};

  Check exponent = make_check("table4.exponent", "CPU = 0.01 N^1.2 gives a very good fit to the data (Table IV).",
                              "our paper-faithful fit's exponent a within 0.3 of the paper's",
                              "the exponent is set by how the iteration count grows with N, which does not depend on the "
                              "machine (the constant c does, and is only reported); our runs take seconds on a shared "
                              "machine, whose timing noise moves a fitted exponent over this range of N by about 0.1, and "
                              "our line search need not take the paper's number of evaluations per iteration, so we allow 0.3");
  if (options.quick) skip(exponent, "quick run: three sizes on a shared CI machine are too few and too short to fit an exponent");
  else decide(exponent, std::abs(ours.a - stated.a) <= 0.3, "a = " + fmt(ours.a, 3) + ", c = " + fmt(ours.c, 3) + " (paper a = " + fmt(stated.a) + ")");
  out.checks.push_back(exponent);

  // 4. Past the paper: the fast configuration on larger bricks.
  Check large_check = make_check("table4.large", "(beyond the paper) The fast configuration reaches the target on 40^3 and 100^3 hexes.",
                                 std::string("stops at the target, worst corner kappa/3 < 2, untangled") +
                                     (options.quick ? " (quick run: 40^3 only)" : ""),
                                 "the stopping rule itself: no tolerance");
  target_check(large_check, fast_large);
  {
    std::set<int> missing = {40 * 40 * 40};
    if (!options.quick) missing.insert(100 * 100 * 100);
    for (const RunRecord* r : fast_large) missing.erase(r->result.before.cells);
    if (!missing.empty())
      decide(large_check, false, large_check.measured,
             "experiments/table4-fast.json: sweep: no run with " + std::to_string(*missing.begin()) + " hexes");
  }
  MarkdownTable lt({"hexes", "free nodes", "status", "iterations", "evaluations", "wall s", "CPU s",
                    "worst κ/3 before → after"});
  for (const RunRecord* r : fast_large) {
    const auto& s = r->result.summary;
    lt.row({std::to_string(r->result.before.cells), std::to_string(r->result.free_nodes), optimizers::to_string(s.status),
            std::to_string(s.iterations), std::to_string(s.evaluations), fmt(s.wall_seconds, 3), fmt(s.cpu_seconds, 3),
            fmt(worst_before(*r)) + " → " + fmt_vs(worst_after(*r), target)});
    out.data["large"].push_back({{"hexes", r->result.before.cells}, {"free_nodes", r->result.free_nodes},
                                 {"wall_seconds", s.wall_seconds}, {"cpu_seconds", s.cpu_seconds},
                                 {"iterations", s.iterations}, {"status", optimizers::to_string(s.status)},
                                 {"worst_after", worst_after(*r)}});
  }
  md << "**Past the paper** (the fast configuration of `experiments/table4-fast.json` on its larger bricks"
     << (options.quick ? "; quick: 40³ only" : "") << "):\n\n" << lt.str() << "\n";
  out.checks.push_back(large_check);

  // Beside Mesquite's timings (reproductions/paper/peers.json). Mesquite runs to convergence on
  // 0.35-perturbed unit-cube grids; ours stop at the target on the bricks above, so the columns
  // compare the time to a usable mesh, not the same stopping point.
  {
    const json cg = peer_run("mesquite-condition-cg-grids"), shape = peer_run("mesquite-shape-improver-grids"),
               lap = peer_run("mesquite-laplace-wrapper-grids");
    const std::string cg_id = cg["id"].get<std::string>();
    std::map<int, std::map<std::string, double>> by_n;  // cells per direction -> column -> seconds
    for (const json* p : {&cg, &shape, &lap})
      for (const auto& v : (*p)["seconds_by_cells"]) by_n[v[0].get<int>()][(*p)["id"].get<std::string>()] = v[1].get<double>();
    MarkdownTable pt({"hexes", "ours, fast: wall s (to worst κ/3 < 2)", "CPU s", "Mesquite condition-number CG (s)",
                      "Mesquite ShapeImprover (s)", "Mesquite Laplace wrapper (s)"});
    for (const auto& [n, cols] : by_n) {
      const RunRecord* ours_n = nullptr;
      for (const RunRecord& r : fast_all.runs)
        if (r.result.before.cells == n * n * n) ours_n = &r;
      auto col = [&](const json& p) {
        const auto it = cols.find(p["id"].get<std::string>());
        return it == cols.end() ? std::string("–") : fmt(it->second, 3);
      };
      pt.row({std::to_string(n) + "³", ours_n ? fmt(ours_n->result.summary.wall_seconds, 3) : (options.quick ? "full run only" : "not run"),
              ours_n ? fmt(ours_n->result.summary.cpu_seconds, 3) : "", col(cg), col(shape), col(lap)});
      out.data["peers"].push_back({{"cells_per_direction", n},
                                   {"ours_wall_seconds", ours_n ? json(ours_n->result.summary.wall_seconds) : json(nullptr)},
                                   {"mesquite_condition_cg", cols.count(cg_id) ? json(cols.at(cg_id)) : json(nullptr)}});
    }
    md << "**Beside Mesquite** (reference figures, " << cg["source"].get<std::string>() << "; " << cg["method"].get<std::string>()
       << ", on " << cg["mesh"].get<std::string>() << "). Mesquite's runs go to convergence on their grids, ours stop at the "
          "target on the bricks above (the same grids up to scale, with our amplitude), so this compares the time to a mesh "
          "with every element below 2, not the same end point:\n\n"
       << pt.str() << "\n";
  }

  // Finding: a million nodes.
  {
    const RunRecord* biggest = fast_large.empty() ? nullptr : fast_large.back();
    Finding f;
    f.id = "table4.million-nodes";
    f.title = "A million nodes: the paper's 44 h and hexshape's fast configuration";
    std::ostringstream t;
    t << "The paper extrapolates its fit " << fmt(stated.c) << "·N^" << fmt(stated.a) << " to " << hours(stated.at(n_big))
      << " for " << fmt(n_big) << " nodes (its text: " << fmt(paper["extrapolation"]["hours"].get<double>())
      << " h on a Sun Ultra 2). Our paper-faithful configuration's fit (CPU, one thread, numerical gradient) extrapolates to "
      << hours(ours.at(n_big)) << " on this machine. ";
    if (biggest)
      t << "The fast configuration (" << configuration_text(configuration) << ") was measured on " << biggest->result.before.cells
        << " hexes (" << biggest->result.free_nodes << " free nodes): " << fmt(biggest->result.summary.wall_seconds, 3)
        << " s wall, " << fmt(biggest->result.summary.cpu_seconds, 3) << " s CPU, "
        << optimizers::to_string(biggest->result.summary.status) << " after " << biggest->result.summary.iterations
        << " iterations; its fit over all sizes gives " << fmt(fast_wall_ext.at(n_big), 3) << " s for " << fmt(n_big) << " nodes.";
    f.text = t.str();
    f.data = {{"paper_hours", stated.at(n_big) / 3600}, {"faithful_hours", ours.at(n_big) / 3600},
              {"fast_wall_seconds_fit", fast_wall_ext.at(n_big)}};
    if (biggest)
      f.data["fast_measured"] = {{"hexes", biggest->result.before.cells}, {"free_nodes", biggest->result.free_nodes},
                                 {"wall_seconds", biggest->result.summary.wall_seconds},
                                 {"cpu_seconds", biggest->result.summary.cpu_seconds}};
    out.findings.push_back(f);
  }

  for (const experiments::ExperimentResult* r :
       std::initializer_list<const experiments::ExperimentResult*>{&amplitudes, &paper_runs, &fast_all})
    for (const auto& run : r->runs) out.interrupted = out.interrupted || run.interrupted;

  std::string cube_roots;
  for (const auto& r : rows) cube_roots += (cube_roots.empty() ? "" : ", ") + std::to_string(std::lround(std::cbrt(r.hexes)));
  out.interpretations.push_back(
      {"table4-floor", "Table IV: \"floor = 2\" and \"run until the worst condition number is below 2\".",
       "p = " + fmt(target) + " and floor = p^2 = " + fmt(target * target) + " on each corner's (kappa/3)^2 (the paper: "
       "\"set the floor parameter equal to p^2\"); the worst corner kappa/3 drives p, floor and culling (Ambiguity 1), "
       "and the run stops when it is below p everywhere."});
  out.interpretations.push_back(
      {"table4-mesh", "Table IV: which brick, and how perturbed.",
       "[0, " + fmt(paper["brick_side"].get<double>()) + "]^3 with n^3 hexes, n = the cube root of the paper's hex count (" + cube_roots + "); almost nothing "
       "is culled in the paper, so the interior nodes must have been perturbed: we perturb them by a uniform offset in "
       "[-a h, a h] per coordinate (seed 1) with a = " + fmt(chosen) + ", the amplitude among those studied whose kept "
       "and free counts are closest to the paper's at every size (worst relative deviation " +
       fmt(100 * chosen_score.worst_relative, 3) + "%; Σ|kept − paper| = " + std::to_string(chosen_score.kept_error) +
       ", Σ|free − paper| = " + std::to_string(chosen_score.free_error) + (options.quick ? "; quick: over the three smallest sizes" : "") +
       "). Taken alone, the kept column is matched best by a = " + fmt(best_kept->amplitude) + " (Σ = " +
       std::to_string(best_kept->kept_error) + ") and the free column by a = " + fmt(best_free->amplitude) + " (Σ = " +
       std::to_string(best_free->free_error) + "). The study is rerun by every reproduction, so the amplitude follows the "
       "library's culling rather than being fixed here. The free nodes are those of the elements "
       "above p (the Problem's culling, see \"Which nodes are free after culling\"), so both columns now follow from the "
       "same count of bad elements."});
  out.interpretations.push_back(
      {"table4-columns", "Table IV: \"number of nodes\" and \"CPU (s)\".",
       "Nodes = free nodes after culling (the nodes that can move; the fit's N). CPU = the process CPU time of the "
       "optimization (mesh generation and file output excluded), on one thread for the paper-faithful configuration; "
       "wall time is reported beside it. The fit is least squares on log time against log N."});
  out.markdown = md.str();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hexshape::reproductions
