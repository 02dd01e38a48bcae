// The quick reproduction in CI (ctest -L reproduction): every reproduction at reduced size; each
// check must pass unless reproductions/known_failures.json lists it with a reason. A change that
// breaks a reproduction fails here.
#include "reproductions/embedded.hpp"
#include "reproductions/report.hpp"
#include "reproductions/reproduction.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include "experiments/spec.hpp"

#include <algorithm>
#include <cstdio>
#include <set>

namespace hexshape::testing {
namespace {

reproductions::Report run_quick(const std::string& id) {
  ScratchDir dir;
  reproductions::ReproduceOptions options;
  options.out_dir = dir.path();
  options.quick = true;
  options.quiet = true;
  const reproductions::Report report = reproductions::run_reproductions(options, {id});
  EXPECT_EQ(report.results.size(), 1u);
  if (report.results.size() != 1u) return report;
  const auto known = reproductions::known_failures();
  EXPECT_FALSE(report.results[0].checks.empty());
  for (const auto& c : report.results[0].checks) {
    if (c.outcome == reproductions::Outcome::kFail && !known.count(c.id))
      ADD_FAILURE() << c.id << " FAILS: " << c.measured << (c.note.empty() ? "" : " (" + c.note + ")")
                    << "\n  criterion: " << c.criterion;
    if (c.outcome == reproductions::Outcome::kPass && known.count(c.id))
      std::printf("note: %s passes although reproductions/known_failures.json lists it; remove it there\n", c.id.c_str());
    // A check carries its criterion, the reason for its tolerance and what was measured.
    EXPECT_FALSE(c.criterion.empty()) << c.id;
    EXPECT_FALSE(c.why.empty()) << c.id;
    EXPECT_FALSE(c.measured.empty() && c.note.empty()) << c.id;
  }
  reproductions::write_report(report, options);
  const std::string md = read_text(dir / "report.md");
  EXPECT_NE(md.find("## Checks"), std::string::npos);
  EXPECT_NE(md.find("## Interpretations"), std::string::npos);
  EXPECT_NE(md.find("## Findings"), std::string::npos);
  for (const auto& f : report.results[0].findings) EXPECT_NE(md.find("`" + f.id + "`"), std::string::npos) << f.id;
  EXPECT_NE(md.find("## Shared meshes"), std::string::npos);
  EXPECT_NE(md.find("[figures.md](figures.md)"), std::string::npos);
  EXPECT_NE(md.find("## Peers"), std::string::npos);
  const nlohmann::json peers = reproductions::paper_data("peers");
  for (const auto& peer : peers["runs"])
    EXPECT_NE(md.find("`" + peer["id"].get<std::string>() + "`"), std::string::npos) << peer["id"];
  const auto json = nlohmann::json::parse(read_text(dir / "report.json"));
  EXPECT_EQ(json["mode"], "quick");
  EXPECT_EQ(json["reproductions"][id]["checks"].size(), report.results[0].checks.size());
  EXPECT_EQ(json["reproductions"][id]["findings"].size(), report.results[0].findings.size());
  return report;
}

const reproductions::Check* find_check(const reproductions::ReproductionResult& r, const std::string& id) {
  for (const auto& c : r.checks)
    if (c.id == id) return &c;
  return nullptr;
}

TEST(ReproductionQuick, Section5) { run_quick("section5"); }

// The real-mesh study's quick subset: dragon_in (tangled, with the published output) and screw2
// (untangled, with the peers' figures), one optimizer, both boundaries; every check family runs.
TEST(ReproductionQuick, RealMeshes) {
  const auto report = run_quick("real-meshes");
  ASSERT_EQ(report.results.size(), 1u);
  const auto& r = report.results[0];
  for (const char* id : {"real-meshes.dragon.nothing-tangles", "real-meshes.dragon.slide-untangles",
                         "real-meshes.dragon.beats-published", "real-meshes.screw2.nothing-tangles",
                         "real-meshes.screw2.do-no-harm", "real-meshes.screw2.fixed-beats-peers"})
    EXPECT_NE(find_check(r, id), nullptr) << id;
  // The fixed run on dragon_in is in the table with its outcome, not dropped.
  EXPECT_NE(r.markdown.find("worst-cg / fixed / condition"), std::string::npos);
  EXPECT_NE(r.markdown.find("published (Livesu et al. 2015)"), std::string::npos);
}

TEST(ReproductionQuick, Table4) {
  const auto report = run_quick("table4");
  ASSERT_EQ(report.results.size(), 1u);
  const auto& r = report.results[0];
  // The amplitude used is the study's best: the smallest worst relative deviation (then the
  // smallest sum of count errors, then the smallest amplitude).
  ASSERT_TRUE(r.data.contains("amplitude_study"));
  double best = -1, best_relative = 0;
  long best_error = -1;
  for (const auto& a : r.data["amplitude_study"]) {
    const long e = a["kept_error"].get<long>() + a["free_error"].get<long>();
    const double rel = a["worst_relative"].get<double>();
    if (best_error < 0 || rel < best_relative || (rel == best_relative && e < best_error)) {
      best_error = e;
      best_relative = rel;
      best = a["amplitude"].get<double>();
    }
  }
  EXPECT_DOUBLE_EQ(r.data["amplitude"].get<double>(), best);
  // Three paper sizes in both configurations, each run to the target; culling keeps at most the mesh.
  ASSERT_EQ(r.data["rows"].size(), 3u);
  for (const auto& row : r.data["rows"]) {
    EXPECT_LE(row["kept"].get<int>(), row["hexes"].get<int>());
    EXPECT_LT(row["paper"]["worst_after"].get<double>(), 2.0);
    EXPECT_LT(row["fast"]["worst_after"].get<double>(), 2.0);
    EXPECT_GT(row["paper"]["evaluations"].get<int>(), 0);
  }
  // The fits use the paper's sizes, then those and 40^3 (the quick run's only larger brick).
  EXPECT_EQ(r.data["fit"]["fast_wall"]["points"], 3);
  EXPECT_EQ(r.data["fit"]["fast_wall_extended"]["points"], 4);
  EXPECT_DOUBLE_EQ(r.data["fit"]["paper_stated"]["a"].get<double>(), 1.2);
  ASSERT_EQ(r.data["large"].size(), 1u);
  EXPECT_EQ(r.data["large"][0]["hexes"], 64000);
  EXPECT_LT(r.data["large"][0]["worst_after"].get<double>(), 2.0);
  // Mesquite's timings are shown beside ours at 40^3 (20^3 is not among the quick run's sizes, 60^3
  // is not run, 100^3 only in the full run).
  ASSERT_TRUE(r.data.contains("peers"));
  int beside = 0;
  for (const auto& p : r.data["peers"]) beside += !p["ours_wall_seconds"].is_null() && !p["mesquite_condition_cg"].is_null();
  EXPECT_EQ(beside, 1);
  const reproductions::Check* exponent = find_check(r, "table4.exponent");
  ASSERT_NE(exponent, nullptr);
  EXPECT_EQ(exponent->outcome, reproductions::Outcome::kSkip);
}

// The cutoff claim is checked on the worst-element method with the paper's method beside it; that
// the paper's method as written stops above the cutoff is a finding, not a failed check.
TEST(ReproductionQuick, Table3) {
  const auto report = run_quick("table3");
  ASSERT_EQ(report.results.size(), 1u);
  const auto& r = report.results[0];
  const reproductions::Check* cutoff = find_check(r, "table3.cube_subdiv.cutoff");
  ASSERT_NE(cutoff, nullptr);
  EXPECT_EQ(cutoff->data["worst_cg"]["optimizer"], "worst-cg");
  EXPECT_EQ(cutoff->data["paper_cg"]["optimizer"], "paper-cg");
  EXPECT_LT(cutoff->data["worst_cg"]["worst_after"].get<double>(), 2.4);
  // cube_subdiv is unstructured with few bad elements: every check applies to it, none is skipped.
  for (const auto& c : r.checks) EXPECT_NE(c.outcome, reproductions::Outcome::kSkip) << c.id;
  for (const std::string suffix : {"untangled", "objective", "mean", "scaled-jacobian", "numerical-gradient", "laplace"})
    EXPECT_NE(find_check(r, "table3.cube_subdiv." + suffix), nullptr) << suffix;
  EXPECT_EQ(find_check(r, "table3.readings.cutoff"), nullptr);
  // The paper's method as written is a finding with its figures, the same as the check's.
  bool paper_method = false, average = false;
  for (const auto& f : r.findings) {
    if (f.id == "table3.paper-method-cutoff") {
      paper_method = true;
      ASSERT_EQ(f.data["meshes"].size(), 1u);
      EXPECT_DOUBLE_EQ(f.data["meshes"][0]["paper_cg_worst"].get<double>(), cutoff->data["paper_cg"]["worst_after"].get<double>());
      // The floored objective is >= p^2 - 1 everywhere, = exactly when every corner is below p.
      EXPECT_GE(f.data["meshes"][0]["paper_cg_floored_objective"].get<double>(), 2.4 * 2.4 - 1 - 1e-12);
      EXPECT_NEAR(f.data["meshes"][0]["worst_cg_floored_objective"].get<double>(), 2.4 * 2.4 - 1, 1e-12);
    }
    if (f.id == "table3.average-and-worst") {
      average = true;
      EXPECT_DOUBLE_EQ(f.data["mesquite"].get<double>(), reproductions::peer_run("mesquite-condition-cg-cube_subdiv")["worst_condition"].get<double>());
      EXPECT_GT(f.data["laplace"].get<double>(), f.data["worst_cg"].get<double>());
    }
  }
  EXPECT_TRUE(paper_method);
  EXPECT_TRUE(average);
}

TEST(ReproductionData, PaperNumbersCarryTheirSource) {
  for (const std::string name : {"section5", "table3", "table4", "laplace", "peers"}) {
    const nlohmann::json j = reproductions::paper_data(name);
    ASSERT_TRUE(j.contains("source")) << name;
    EXPECT_TRUE(j["source"].contains("section")) << name;
    EXPECT_TRUE(j["source"].contains("line") || j["source"].contains("lines")) << name;
    EXPECT_TRUE(j["source"].contains("page")) << name;
  }
  // The paper's own fit reproduces its extrapolation: 0.01 (10^6)^1.2 s is about 44 h.
  const nlohmann::json t4 = reproductions::paper_data("table4");
  const double seconds = t4["fit"]["c"].get<double>() * std::pow(t4["extrapolation"]["nodes"].get<double>(), t4["fit"]["a"].get<double>());
  EXPECT_NEAR(seconds / 3600.0, t4["extrapolation"]["hours"].get<double>(), 0.5);
}

TEST(ReproductionData, KnownFailuresAreRealCheckIds) {
  // Every id in known_failures.json must name a reproduction and a kind of check it makes (a typo
  // would silently allow nothing), with a reason.
  // The kinds of check are the last parts of the ids in the reproductions' checks tables.
  std::set<std::string> reproduction_ids, suffixes;
  for (const auto& r : reproductions::reproductions().entries()) {
    reproduction_ids.insert(r.name);
    for (const auto& rule : r.value.checks()) suffixes.insert(rule.id.substr(rule.id.rfind('.') + 1));
  }
  EXPECT_TRUE(suffixes.count("cutoff") && suffixes.count("exponent") && suffixes.count("uniform-halts"));
  for (const auto& [id, reason] : reproductions::known_failures()) {
    EXPECT_TRUE(reproduction_ids.count(id.substr(0, id.find('.')))) << id;
    EXPECT_TRUE(suffixes.count(id.substr(id.rfind('.') + 1))) << id;
    EXPECT_FALSE(reason.empty()) << id;
  }
}

TEST(ReproductionData, PeersCarryTheirSourceAndFigures) {
  const nlohmann::json peers = reproductions::paper_data("peers");
  ASSERT_TRUE(peers["runs"].is_array());
  for (const auto& run : peers["runs"]) {
    EXPECT_TRUE(run.contains("id") && run.contains("source") && run.contains("method") && run.contains("mesh") &&
                run.contains("shown_in"))
        << run.dump();
    EXPECT_NE(run["source"].get<std::string>().find("issue"), std::string::npos) << run.dump();
  }
  // The figures quoted in the issues (6: cube_subdiv, 7: grids).
  EXPECT_DOUBLE_EQ(reproductions::peer_run("mesquite-condition-cg-cube_subdiv")["worst_condition"].get<double>(), 3.27);
  EXPECT_DOUBLE_EQ(reproductions::peer_run("mesquite-laplace-cube_subdiv")["worst_condition"].get<double>(), 5.71);
  EXPECT_EQ(reproductions::peer_run("mesquite-condition-cg-grids")["seconds_by_cells"].size(), 4u);
  EXPECT_THROW(reproductions::peer_run("no-such-run"), std::logic_error);
}

// Every experiment of every reproduction parses in both modes, and a quick patch only shortens the
// sweep: the values and patches it keeps are among the full run's (an edit to the experiment file
// that the patch does not follow fails here).
void expect_subset(const nlohmann::json& quick, const nlohmann::json& full, const std::string& where) {
  const auto axis = [](const nlohmann::json& a) { return a.is_object() && (a.contains("values") || a.contains("patches")); };
  if (quick.is_array() && full.is_array() && quick.size() == full.size() && std::all_of(full.begin(), full.end(), axis)) {
    for (std::size_t i = 0; i < quick.size(); ++i) expect_subset(quick[i], full[i], where + "." + std::to_string(i));  // product axes
  } else if (quick.is_array() && full.is_array()) {
    for (const auto& q : quick) EXPECT_TRUE(std::find(full.begin(), full.end(), q) != full.end()) << where << ": " << q.dump();
  } else if (quick.is_object() && full.is_object()) {
    for (const auto& [key, value] : quick.items())
      if (full.contains(key)) expect_subset(value, full[key], where + "." + key);
  }
}

TEST(ReproductionData, QuickPatchesOnlyShortenTheSweeps) {
  for (const auto& name : reproductions::reproductions().names()) {
    reproductions::ReproduceOptions full_options, quick_options;
    quick_options.quick = true;
    const reproductions::Experiments full(name, full_options), quick(name, quick_options);
    const nlohmann::json manifest = reproductions::embedded_json("reproductions/" + name + "/experiments.json");
    for (const auto& [key, entry] : manifest["experiments"].items()) {
      const std::string where = name + "/" + key;
      EXPECT_NO_THROW(experiments::parse_experiment(full.spec(key), {}, where)) << where;
      EXPECT_NO_THROW(experiments::parse_experiment(quick.spec(key), {}, where)) << where;
      if (quick.spec(key)["sweep"].is_array() == full.spec(key)["sweep"].is_array())
        expect_subset(quick.spec(key)["sweep"], full.spec(key)["sweep"], where + ": sweep");
    }
  }
  // The real-mesh study's quick subset keeps meshes, optimizers, boundaries and metrics of the full one.
  {
    reproductions::ReproduceOptions full_options, quick_options;
    quick_options.quick = true;
    const nlohmann::json full = reproductions::Experiments("real-meshes", full_options).spec("study");
    const nlohmann::json quick = reproductions::Experiments("real-meshes", quick_options).spec("study");
    for (const char* axis : {"meshes", "optimizers", "boundary", "metrics"}) {
      EXPECT_LE(quick[axis].size(), full[axis].size()) << axis;
      for (const auto& q : quick[axis])
        EXPECT_TRUE(std::find(full[axis].begin(), full[axis].end(), q) != full[axis].end()) << axis << ": " << q.dump();
    }
    EXPECT_LT(quick["meshes"].size(), full["meshes"].size());
  }
  // The quick run's numerical-gradient run is as long as the rows its check compares.
  reproductions::ReproduceOptions quick_options;
  quick_options.quick = true;
  const reproductions::Experiments table3("table3", quick_options);
  EXPECT_EQ(table3.spec("numerical")["stop"]["max_iterations"], table3.settings()["agreement_rows"]);
  EXPECT_TRUE(table3.runs("numerical"));
  EXPECT_FALSE(table3.runs("converged"));
}

TEST(ReproductionData, TheReadmeAndTheHelpListEveryRegisteredReproduction) {
  const std::string readme = read_text(std::filesystem::path(HEXSHAPE_SOURCE_DIR) / "reproductions" / "README.md");
  const RunResult help = run_hexshape({"reproduce", "--help"});
  std::string names;
  for (const auto& name : reproductions::reproductions().names()) {
    EXPECT_NE(readme.find("| `" + name + "` |"), std::string::npos) << name << " is not in reproductions/README.md";
    names += (names.empty() ? "" : ", ") + name;
  }
  EXPECT_NE((help.out + help.err).find("reproductions to run: " + names), std::string::npos) << help.out << help.err;
}

TEST(ReproduceCommand, WritesTheReportAndExitsByTheChecks) {
  ScratchDir dir;
  const RunResult r = run_hexshape({"reproduce", "--quick", "--only", "section5", "--out", dir.path().string(), "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "report.md"));
  EXPECT_TRUE(std::filesystem::exists(dir / "report.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "section5-uniform" / "results.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "section5-perturbed" / "summary.csv"));
  const RunResult bad = run_hexshape({"reproduce", "--only", "table5", "--out", dir.path().string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("unknown reproduction 'table5' (known: real-meshes, section5, table3, table4)"), std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace hexshape::testing
