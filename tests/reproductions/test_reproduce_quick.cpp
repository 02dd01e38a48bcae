// The quick reproduction in CI (ctest -L reproduction): every reproduction at reduced size; each
// check must pass unless reproductions/known_failures.json lists it with a reason. A change that
// breaks a reproduction fails here.
#include "optimizers/registry.hpp"
#include "reproductions/embedded.hpp"
#include "reproductions/report.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>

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
  // The Laplace comparison is a known failure only while the laplace optimizer is missing (it
  // comes with branch opt); once it is registered, the comparison must pass.
  const bool laplace_built = optimizers::has_optimizer("laplace");
  for (const auto& c : report.results[0].checks) {
    const bool laplace_check = c.id.size() > 8 && c.id.compare(c.id.size() - 8, 8, ".laplace") == 0;
    if (laplace_check && laplace_built && c.outcome == reproductions::Outcome::kFail) {
      ADD_FAILURE() << c.id << " FAILS with the laplace optimizer built in: " << c.measured << " (" << c.note << ")";
      continue;
    }
    if (c.outcome == reproductions::Outcome::kFail && !known.count(c.id))
      ADD_FAILURE() << c.id << " FAILS: " << c.measured << (c.note.empty() ? "" : " (" + c.note + ")")
                    << "\n  criterion: " << c.criterion;
    if (c.outcome == reproductions::Outcome::kPass && known.count(c.id))
      std::printf("note: %s passes although reproductions/known_failures.json lists it; remove it there\n", c.id.c_str());
  }
  reproductions::write_report(report, options);
  const std::string md = read_text(dir / "report.md");
  EXPECT_NE(md.find("## Checks"), std::string::npos);
  EXPECT_NE(md.find("## Interpretations"), std::string::npos);
  EXPECT_NE(md.find("## Findings"), std::string::npos);
  for (const auto& f : report.results[0].findings) EXPECT_NE(md.find("`" + f.id + "`"), std::string::npos) << f.id;
  EXPECT_NE(md.find("## Shared meshes"), std::string::npos);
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

TEST(ReproductionQuick, Table4) {
  const auto report = run_quick("table4");
  ASSERT_EQ(report.results.size(), 1u);
  const auto& r = report.results[0];
  ASSERT_TRUE(r.data.contains("amplitude"));
  // The fast runs of the paper's sizes and 40^3 are split: fits over both kinds of sizes.
  EXPECT_EQ(r.data["fit"]["fast_wall"]["points"], 3);
  EXPECT_EQ(r.data["fit"]["fast_wall_extended"]["points"], 4);
  ASSERT_TRUE(r.data.contains("large"));
  EXPECT_EQ(r.data["large"].size(), 1u);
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
  EXPECT_EQ(find_check(r, "table3.readings.cutoff"), nullptr);
  ASSERT_NE(find_check(r, "table3.cube_subdiv.numerical-gradient"), nullptr);
  bool finding = false;
  for (const auto& f : r.findings)
    if (f.id == "table3.paper-method-cutoff") {
      finding = true;
      ASSERT_EQ(f.data["meshes"].size(), 1u);
      EXPECT_DOUBLE_EQ(f.data["meshes"][0]["paper_cg_worst"].get<double>(), cutoff->data["paper_cg"]["worst_after"].get<double>());
    }
  EXPECT_TRUE(finding);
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
  // Every id in known_failures.json must be one a reproduction can produce (a typo would
  // silently allow nothing).
  const std::set<std::string> suffixes = {"cutoff", "laplace", "untangled", "objective", "mean", "scaled-jacobian",
                                          "numerical-gradient"};
  for (const auto& [id, reason] : reproductions::known_failures()) {
    EXPECT_EQ(id.rfind("table3.", 0), 0u) << id;
    EXPECT_TRUE(suffixes.count(id.substr(id.rfind('.') + 1))) << id;
    EXPECT_FALSE(reason.empty()) << id;
  }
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
  EXPECT_NE(bad.err.find("unknown reproduction 'table5' (known: section5, table4, table3)"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace hexshape::testing
