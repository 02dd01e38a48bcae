// Table IV: CPU time against mesh size on a perturbed brick, the timing fit CPU = c N^a and its
// extrapolation to a million nodes; continued past the paper with the fast configuration.
#include "reproductions/embedded.hpp"
#include "reproductions/reproduction.hpp"

#include <chrono>
#include <cmath>
#include <map>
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

struct Fit {
  double c = std::nan(""), a = std::nan("");
  int points = 0;
  double at(double n) const { return c * std::pow(n, a); }
};

// Least squares on log T = log c + a log N.
Fit fit_power_law(const std::vector<std::pair<double, double>>& nt) {
  Fit f;
  std::vector<std::pair<double, double>> logs;
  for (const auto& [n, t] : nt)
    if (n > 0 && t > 0) logs.emplace_back(std::log(n), std::log(t));
  f.points = static_cast<int>(logs.size());
  if (logs.size() < 2) return f;
  double mx = 0, my = 0;
  for (const auto& [x, y] : logs) {
    mx += x;
    my += y;
  }
  mx /= logs.size();
  my /= logs.size();
  double sxx = 0, sxy = 0;
  for (const auto& [x, y] : logs) {
    sxx += (x - mx) * (x - mx);
    sxy += (x - mx) * (y - my);
  }
  if (sxx <= 0) return f;
  f.a = sxy / sxx;
  f.c = std::exp(my - f.a * mx);
  return f;
}

std::string hours(double seconds) { return fmt(seconds / 3600.0, 3) + " h"; }

bool reached(const RunRecord& r, double target) {
  return r.result.summary.status == optimizers::Status::kTargetReached && worst_after(r) < target && r.result.after.tangled == 0;
}

void set_amplitude(json& spec, double amplitude) { spec["mesh"]["perturb"]["amplitude"] = amplitude; }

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
  std::ostringstream md;
  md << "Source: " << paper["source"]["document"].get<std::string>() << ", Table " << paper["source"]["table"].get<std::string>()
     << " (lines " << paper["source"]["lines"][0] << "–" << paper["source"]["lines"][1] << ") and the text after it (line "
     << paper["fit"]["line"] << ").\n\n";

  // 1. Which perturbation amplitude makes culling keep as many hexes as the paper's brick did.
  json study = experiment_file("table4-amplitudes");
  if (options.quick) {
    json& sizes = study["sweep"]["product"][1]["values"];
    sizes.erase(sizes.begin() + quick_sizes, sizes.end());
  }
  const experiments::ExperimentResult amplitudes = run_spec(study, options);
  struct StudyCell {
    int kept = 0, free_interior = 0, free_culled = 0;
  };
  std::map<double, std::map<int, StudyCell>> cells;  // amplitude -> hexes -> counts
  for (const RunRecord& r : amplitudes.runs) {
    const double a = r.run.mesh.amplitude;
    StudyCell& c = cells[a][r.result.before.cells];
    c.kept = r.result.active_cells;
    if (r.run.free_nodes == experiments::FreeNodeRule::kInterior) c.free_interior = r.result.free_nodes;
    else c.free_culled = r.result.free_nodes;
  }
  double chosen = std::nan(""), best_nodes_amplitude = std::nan("");
  long best_error = -1, best_node_error = -1;
  std::vector<int> study_hexes;
  if (!cells.empty())
    for (const auto& [h, _] : cells.begin()->second) study_hexes.push_back(h);
  std::vector<std::string> header = {"amplitude"};
  for (int h : study_hexes) {
    const PaperRow* pr = paper_row_for(rows, h);
    header.push_back(std::to_string(h) + " hexes: kept / free (paper " + (pr ? std::to_string(pr->kept) + " / " + std::to_string(pr->nodes) : "–") + ")");
  }
  header.push_back("Σ|kept − paper|");
  header.push_back("Σ|free − paper| (interior rule)");
  header.push_back("Σ|free − paper| (culled rule)");
  MarkdownTable st(header);
  for (const auto& [a, by_hexes] : cells) {
    long error = 0, node_error = 0, node_error_culled = 0;
    std::vector<std::string> row = {fmt(a)};
    for (const auto& [h, c] : by_hexes) {
      const PaperRow* pr = paper_row_for(rows, h);
      if (pr) {
        error += std::abs(c.kept - pr->kept);
        node_error += std::abs(c.free_interior - pr->nodes);
        node_error_culled += std::abs(c.free_culled - pr->nodes);
      }
      row.push_back(std::to_string(c.kept) + " / " + std::to_string(c.free_interior));
    }
    row.push_back(std::to_string(error));
    row.push_back(std::to_string(node_error));
    row.push_back(std::to_string(node_error_culled));
    st.row(row);
    if (best_error < 0 || error < best_error) {
      best_error = error;
      chosen = a;
    }
    if (best_node_error < 0 || node_error < best_node_error) {
      best_node_error = node_error;
      best_nodes_amplitude = a;
    }
    out.data["amplitude_study"].push_back({{"amplitude", a}, {"kept_error", error}, {"node_error_interior", node_error},
                                           {"node_error_culled", node_error_culled}});
  }
  out.data["amplitude"] = chosen;
  md << "**Perturbation amplitude** (`experiments/table4-amplitudes.json`: hexes kept by culling at p = " << fmt(target)
     << " and free nodes after culling, seed 1" << (options.quick ? "; quick: the three smallest sizes" : "")
     << "). The amplitude with the smallest Σ|kept − paper| is used below: **" << fmt(chosen) << "**.\n\n"
     << st.str() << "\n";

  // 2. The paper-faithful and the fast configuration on the same meshes.
  json faithful = experiment_file("table4-paper");
  json fast = experiment_file("table4-fast");
  json large = experiment_file("table4-large");
  for (json* s : {&faithful, &fast, &large}) set_amplitude(*s, chosen);
  large["optimizer"] = fast["optimizer"];  // the fast configuration's optimizer is one field
  if (options.quick) {
    truncate_sweep(faithful, quick_sizes);
    truncate_sweep(fast, quick_sizes);
  }
  const experiments::ExperimentResult paper_runs = run_spec(faithful, options);
  const experiments::ExperimentResult fast_runs = run_spec(fast, options);
  if (options.quick) truncate_sweep(large, 1);  // 40^3 only; 100^3 belongs to the full run
  const experiments::ExperimentResult large_runs = run_spec(large, options);

  Check setup = make_check("table4.setup", "A brick of side 10 meshed at sizes 1.0 to 0.5: 1000 to 8000 hexes (Table IV).",
                           "every run's hex count equals the paper's for that size",
                           "a setup fact (cells per direction), not a measurement");
  Check culled = make_check("table4.culled", "Hexes not culled (Table IV, third column).",
                            "|hexes kept - paper| <= 1% of the hexes at every size",
                            "the paper's perturbation is unknown; ours is random, and changing only the seed moves the "
                            "kept count by several hexes at these sizes, so an exact match would be luck; 1% of the hexes "
                            "is a few times that spread and still far below what a wrong amplitude gives (see the study)");
  Check target_paper = make_check("table4.target.paper", "Every mesh improved until the worst condition number is below 2.",
                                  "paper-faithful configuration: stops at the target, worst corner kappa/3 < 2, untangled, at every size",
                                  "the stopping rule itself: no tolerance");
  Check target_fast = make_check("table4.target.fast", "Every mesh improved until the worst condition number is below 2.",
                                 "fast configuration: stops at the target, worst corner kappa/3 < 2, untangled, at every size",
                                 "the stopping rule itself: no tolerance");

  MarkdownTable tt({"size", "hexes (paper / ours)", "not culled (paper / ours)", "nodes (paper / ours)", "CPU s (paper)",
                    "CPU s", "wall s", "iterations", "evaluations", "fast: wall s", "fast: CPU s", "fast: iterations",
                    "fast: evaluations"});
  bool setup_ok = !paper_runs.runs.empty(), culled_ok = !paper_runs.runs.empty();
  std::string setup_measured, culled_measured;
  std::vector<std::pair<double, double>> faithful_points, fast_points, paper_points;
  for (const auto& r : rows) paper_points.emplace_back(r.nodes, r.cpu);
  for (std::size_t i = 0; i < paper_runs.runs.size(); ++i) {
    const RunRecord& r = paper_runs.runs[i];
    const RunRecord* f = i < fast_runs.runs.size() ? &fast_runs.runs[i] : nullptr;
    const PaperRow* pr = paper_row_for(rows, r.result.before.cells);
    setup_ok = setup_ok && pr != nullptr;
    setup_measured += (setup_measured.empty() ? "" : ", ") + std::to_string(r.result.before.cells);
    if (pr) {
      culled_ok = culled_ok && std::abs(r.result.active_cells - pr->kept) <= 0.01 * pr->hexes;
      culled_measured += (culled_measured.empty() ? "" : ", ") + std::to_string(r.result.active_cells) + " (paper " +
                         std::to_string(pr->kept) + ")";
    }
    const auto& s = r.result.summary;
    faithful_points.emplace_back(r.result.free_nodes, s.cpu_seconds);
    if (f) fast_points.emplace_back(f->result.free_nodes, f->result.summary.wall_seconds);
    tt.row({pr ? fmt(pr->size, 2) : r.run.label, (pr ? std::to_string(pr->hexes) : "–") + " / " + std::to_string(r.result.before.cells),
            (pr ? std::to_string(pr->kept) : "–") + " / " + std::to_string(r.result.active_cells),
            (pr ? std::to_string(pr->nodes) : "–") + " / " + std::to_string(r.result.free_nodes), pr ? fmt(pr->cpu, 3) : "–",
            fmt(s.cpu_seconds, 3), fmt(s.wall_seconds, 3), std::to_string(s.iterations), std::to_string(s.evaluations),
            f ? fmt(f->result.summary.wall_seconds, 3) : "–", f ? fmt(f->result.summary.cpu_seconds, 3) : "–",
            f ? std::to_string(f->result.summary.iterations) : "–", f ? std::to_string(f->result.summary.evaluations) : "–"});
    out.data["rows"].push_back({{"hexes", r.result.before.cells},
                                {"kept", r.result.active_cells},
                                {"free_nodes", r.result.free_nodes},
                                {"paper", {{"cpu_seconds", s.cpu_seconds}, {"wall_seconds", s.wall_seconds},
                                           {"iterations", s.iterations}, {"evaluations", s.evaluations},
                                           {"status", optimizers::to_string(s.status)}, {"worst_after", worst_after(r)}}},
                                {"fast", f ? json{{"cpu_seconds", f->result.summary.cpu_seconds},
                                                  {"wall_seconds", f->result.summary.wall_seconds},
                                                  {"iterations", f->result.summary.iterations},
                                                  {"evaluations", f->result.summary.evaluations},
                                                  {"status", optimizers::to_string(f->result.summary.status)},
                                                  {"worst_after", worst_after(*f)}}
                                           : json(nullptr)}});
  }
  decide(setup, setup_ok, "hexes " + setup_measured);
  decide(culled, culled_ok, "kept " + culled_measured + " at amplitude " + fmt(chosen));
  auto target_check = [&](Check& c, const experiments::ExperimentResult& runs) {
    bool ok = !runs.runs.empty();
    std::string m;
    for (const RunRecord& r : runs.runs) {
      ok = ok && reached(r, target);
      m += (m.empty() ? "" : "; ") + std::to_string(r.result.before.cells) + " hexes: " +
           optimizers::to_string(r.result.summary.status) + ", worst " + fmt(worst_before(r)) + " → " + fmt(worst_after(r)) +
           ", tangled " + std::to_string(r.result.after.tangled);
    }
    decide(c, ok, m);
  };
  target_check(target_paper, paper_runs);
  target_check(target_fast, fast_runs);
  for (Check* c : {&setup, &culled, &target_paper, &target_fast}) out.checks.push_back(*c);

  md << "**Our Table IV** beside the paper's (`experiments/table4-paper.json`: numerical gradient, `"
     << faithful["optimizer"].get<std::string>() << "`, one thread; fast: `experiments/table4-fast.json`: analytic gradient, `"
     << fast["optimizer"].get<std::string>() << "`, all threads" << (options.quick ? "; quick: the three smallest sizes" : "")
     << "). Nodes = free nodes after culling. CPU s = process CPU time of the optimization.\n\n"
     << tt.str() << "\n";

  // 3. The timing fit and its extrapolation.
  const Fit ours = fit_power_law(faithful_points), ours_fast = fit_power_law(fast_points), theirs = fit_power_law(paper_points);
  Fit stated;
  stated.c = paper["fit"]["c"].get<double>();
  stated.a = paper["fit"]["a"].get<double>();
  const double n_big = paper["extrapolation"]["nodes"].get<double>();
  MarkdownTable ft({"fit of", "c", "a", "time for " + fmt(n_big) + " nodes", "points"});
  ft.row({"paper, as stated", fmt(stated.c), fmt(stated.a), hours(stated.at(n_big)) + " (paper: " +
                                                                 fmt(paper["extrapolation"]["hours"].get<double>()) + " h)", "–"});
  ft.row({"paper's rows, least squares", fmt(theirs.c, 3), fmt(theirs.a, 3), hours(theirs.at(n_big)), std::to_string(theirs.points)});
  ft.row({"ours, paper-faithful (CPU s)", fmt(ours.c, 3), fmt(ours.a, 3), hours(ours.at(n_big)), std::to_string(ours.points)});
  ft.row({"ours, fast (wall s)", fmt(ours_fast.c, 3), fmt(ours_fast.a, 3), hours(ours_fast.at(n_big)),
          std::to_string(ours_fast.points)});
  std::vector<std::pair<double, double>> fast_all = fast_points;
  for (const RunRecord& r : large_runs.runs) fast_all.emplace_back(r.result.free_nodes, r.result.summary.wall_seconds);
  const Fit ours_fast_all = fit_power_law(fast_all);
  ft.row({"ours, fast with the larger bricks (wall s)", fmt(ours_fast_all.c, 3), fmt(ours_fast_all.a, 3),
          hours(ours_fast_all.at(n_big)), std::to_string(ours_fast_all.points)});
  md << "**Timing fit** CPU = c·N^a, least squares on log–log, N = free nodes after culling. Runs of a fraction of a "
        "second carry fixed costs (thread start-up, quality measurement at every iteration) that a power law does not "
        "model, so the fits on the paper's sizes extrapolate poorly; the row with the larger bricks includes measured "
        "times near a million nodes:\n\n"
     << ft.str() << "\n";

  out.data["fit"] = {{"paper_stated", {{"c", stated.c}, {"a", stated.a}, {"seconds_at", stated.at(n_big)}}},
                     {"paper_rows", {{"c", theirs.c}, {"a", theirs.a}, {"seconds_at", theirs.at(n_big)}}},
                     {"faithful", {{"c", ours.c}, {"a", ours.a}, {"seconds_at", ours.at(n_big)}, {"points", ours.points}}},
                     {"fast", {{"c", ours_fast.c}, {"a", ours_fast.a}, {"seconds_at", ours_fast.at(n_big)}, {"points", ours_fast.points}}},
                     {"nodes", n_big}};
  out.data["fit"]["fast_with_large"] = {{"c", ours_fast_all.c}, {"a", ours_fast_all.a}, {"seconds_at", ours_fast_all.at(n_big)},
                                        {"points", ours_fast_all.points}};

  Check exponent = make_check("table4.exponent", "CPU = 0.01 N^1.2 gives a very good fit to the data (Table IV).",
                              "our paper-faithful fit's exponent a within 0.3 of the paper's",
                              "the exponent is set by how the iteration count grows with N, which does not depend on the "
                              "machine (the constant c does, and is only reported); our runs take fractions of a second on a "
                              "shared machine, whose timing noise moves a fitted exponent over this range of N by about 0.1, "
                              "and our line search need not take the paper's number of evaluations per iteration, so we allow 0.3");
  if (options.quick) skip(exponent, "quick run: three sizes on a shared CI machine are too few and too short to fit an exponent");
  else decide(exponent, std::abs(ours.a - stated.a) <= 0.3, "a = " + fmt(ours.a, 3) + ", c = " + fmt(ours.c, 3) + " (paper a = " + fmt(stated.a) + ")");
  out.checks.push_back(exponent);

  // 4. Past the paper: the fast configuration on larger bricks.
  Check large_check = make_check("table4.large", "(beyond the paper) The fast configuration reaches the target on 40^3 and 100^3 hexes.",
                                 std::string("stops at the target, worst corner kappa/3 < 2, untangled") +
                                     (options.quick ? " (quick run: 40^3 only)" : ""),
                                 "the stopping rule itself: no tolerance");
  {
    target_check(large_check, large_runs);
    MarkdownTable lt({"hexes", "not culled", "free nodes", "status", "iterations", "evaluations", "wall s", "CPU s",
                      "worst κ/3 before → after", "fit extrapolation (fast) for these nodes"});
    for (const RunRecord& r : large_runs.runs) {
      const auto& s = r.result.summary;
      lt.row({std::to_string(r.result.before.cells), std::to_string(r.result.active_cells), std::to_string(r.result.free_nodes),
              optimizers::to_string(s.status), std::to_string(s.iterations), std::to_string(s.evaluations), fmt(s.wall_seconds, 3),
              fmt(s.cpu_seconds, 3), fmt(worst_before(r)) + " → " + fmt(worst_after(r)), fmt(ours_fast.at(r.result.free_nodes), 3) + " s"});
      out.data["large"].push_back({{"hexes", r.result.before.cells}, {"free_nodes", r.result.free_nodes},
                                   {"wall_seconds", s.wall_seconds}, {"cpu_seconds", s.cpu_seconds},
                                   {"iterations", s.iterations}, {"status", optimizers::to_string(s.status)}});
    }
    md << "**Past the paper** (`experiments/table4-large.json`, fast configuration, optimizer `"
       << large["optimizer"].get<std::string>() << "`" << (options.quick ? "; quick: 40^3 only" : "") << "):\n\n"
       << lt.str() << "\n";
  }
  out.checks.push_back(large_check);

  for (const experiments::ExperimentResult* r :
       std::initializer_list<const experiments::ExperimentResult*>{&amplitudes, &paper_runs, &fast_runs, &large_runs})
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
       "counts are closest to the paper's (Σ|kept − paper| = " + std::to_string(best_error) + "). The node column is "
       "matched best by a = " + fmt(best_nodes_amplitude) + " (Σ|free − paper| = " + std::to_string(best_node_error) +
       " under the interior rule): no single amplitude matches both columns, so the paper's culling or node count "
       "differed a little from ours."});
  out.interpretations.push_back(
      {"table4-columns", "Table IV: \"number of nodes\" and \"CPU (s)\".",
       "Nodes = free nodes after culling (the nodes that can move; the fit's N). CPU = the process CPU time of the "
       "optimization (mesh generation and file output excluded), on one thread for the paper-faithful configuration; "
       "wall time is reported beside it. The fit is least squares on log CPU against log N."});
  out.markdown = md.str();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hexshape::reproductions
