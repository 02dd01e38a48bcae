// The mesh-study experiment type: its spec is validated before anything runs (one-line errors
// naming the JSON path), a study runs every combination not skipped, reports a fixed-boundary run
// on a tangled input it cannot untangle for what it is, sets the published mesh beside the input,
// and writes the per-cell CSV and summary it promises.
#include "experiments/experiment_file.hpp"
#include "experiments/mesh_study.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace hexshape::testing {
namespace {

using experiments::Json;

Json small_study() {
  return Json::parse(R"({
    "name": "toy-study", "type": "mesh-study", "description": "test",
    "meshes": [{"label": "tangled", "file": "$shared/meshes/mesquite/hex_5_tangled.vtk",
                "published": {"file": "$shared/meshes/mesquite/hex_5_tangled.vtk", "by": "itself"}},
               {"label": "box", "file": "$shared/meshes/mesquite/large_box_hex_1000.vtk", "run": {"stop": {"time_limit": 5}}}],
    "optimizers": ["worst-cg", "smart-laplace"],
    "boundary": ["fixed", "slide"],
    "metrics": ["condition"],
    "skip": [{"optimizer": "smart-laplace", "boundary": "slide", "reason": "shorter test"}],
    "run": {"preset": "fast", "stop": {"at_target": false, "time_limit": 20, "max_iterations": 20}},
    "outputs": {"meshes": true, "cells": true}
  })");
}

void expect_error(const Json& spec, const std::string& fragment) {
  try {
    experiments::parse_experiment(spec, {}, "t");
    ADD_FAILURE() << "no error for " << spec.dump();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(MeshStudy, ParsesEveryCombinationBeforeRunning) {
  const experiments::ExperimentSpec spec = experiments::parse_experiment(small_study(), {}, "t");
  const auto& s = std::any_cast<const experiments::MeshStudySpec&>(spec.study);
  // 2 meshes x (worst-cg x 2 boundaries + smart-laplace x fixed).
  EXPECT_EQ(s.runs.size(), 6u);
  ASSERT_EQ(s.skipped.size(), 2u);
  EXPECT_EQ(s.skipped[0]["reason"], "shorter test");
  for (const auto& r : s.runs) {
    EXPECT_EQ(r.run.request.boundary == optimizers::BoundaryMode::kSlide, r.boundary == "slide");
    EXPECT_EQ(r.run.request.optimizer, r.optimizer);
    EXPECT_TRUE(r.run.request.do_no_harm);  // the fast preset's
    EXPECT_FALSE(r.run.request.options.stop_at_target);
    // The box's own "run" is merged over the study's.
    EXPECT_EQ(r.run.request.options.time_limit, r.mesh == 1 ? 5.0 : 20.0);
    EXPECT_EQ(r.run.request.options.max_iterations, 20);
  }
}

TEST(MeshStudy, RefusesBadSpecsWithOneLine) {
  Json s = small_study();
  s["boundary"] = {"fixed", "slid"};
  expect_error(s, "boundary[1]: expected one of fixed, slide");
  s = small_study();
  s["meshes"][1]["label"] = "tangled";
  expect_error(s, "meshes[1].label: \"tangled\" is used twice");
  s = small_study();
  s["meshes"][0]["published"].erase("by");
  expect_error(s, "meshes[0].published.by");
  s = small_study();
  s["meshes"][0]["file"] = "$shared/meshes/none.vtk";
  expect_error(s, "meshes[0].file: no such file");
  s = small_study();
  s["run"]["problem"] = {{"boundary", "slide"}};
  expect_error(s, "run.problem.boundary");
  s = small_study();
  s["optimizers"].push_back("paper-gc");
  expect_error(s, "unknown optimizer 'paper-gc'");
  s = small_study();
  s["run"]["stop"]["time_limt"] = 3;
  expect_error(s, "time_limt");
  s = small_study();
  s["meshes"][1]["run"] = {{"optimizer", "lbfgs"}};
  expect_error(s, "meshes[1].run.optimizer: unknown key");
  s = small_study();
  s["meshes"][1]["run"]["problem"] = {{"boundary", "fixed"}};
  expect_error(s, "meshes[1].run.problem.boundary");
  s = small_study();
  s["skip"] = {{{"reason", "everything"}, {"metric", "condition"}}};
  expect_error(s, "nothing would run");
  s = small_study();
  s["metrics"] = {"condition", "no-such-metric"};
  expect_error(s, "unknown metric 'no-such-metric'");
}

TEST(MeshStudy, RunsReportsAndWritesItsFiles) {
  ScratchDir dir;
  const experiments::ExperimentSpec spec = experiments::parse_experiment(small_study(), {}, "t");
  experiments::RunContext context;
  context.out_dir = dir.path();
  context.quiet = true;
  context.threads = 2;
  const experiments::RunOutcome outcome = experiments::record_experiment(spec, context);
  EXPECT_EQ(outcome.status, "complete");
  const Json& result = outcome.results["result"];
  ASSERT_EQ(result["meshes"].size(), 2u);
  ASSERT_EQ(result["runs"].size(), 6u);
  const Json& tangled = result["meshes"][0];
  EXPECT_GT(tangled["input"]["tangled"].get<int>(), 0);
  // The published mesh is the input itself here: the same figures, no deviation.
  EXPECT_EQ(tangled["published"]["figures"], tangled["input"]);
  EXPECT_EQ(tangled["published"]["deviation"]["max"], 0.0);
  EXPECT_TRUE(tangled["published"]["same_cells"].get<bool>());
  for (const Json& r : result["runs"]) {
    const std::string outcome_text = r["outcome"];
    ASSERT_TRUE(outcome_text == "optimized" || outcome_text == "cannot untangle") << r.dump();
    // Nothing is returned tangled as a success, and what cannot be untangled says so.
    if (outcome_text == "optimized") {
      EXPECT_EQ(r["after"]["tangled"], 0) << r["label"];
    } else {
      EXPECT_GT(r["after"]["tangled"].get<int>(), 0) << r["label"];
    }
    // A fixed boundary does not move: no deviation. Slide stays near the surface.
    if (r["boundary"] == "fixed") {
      EXPECT_EQ(r["deviation"]["max"], 0.0) << r["label"];
    }
    EXPECT_LT(r["deviation"]["max"].get<double>(), 0.2) << r["label"];
    EXPECT_GE(r["wall_seconds"].get<double>(), 0.0);
    ASSERT_EQ(r["files"].size(), 1u);
    EXPECT_TRUE(std::filesystem::exists(dir / r["files"][0].get<std::string>()));
  }
  // The untangled box: do no harm holds for every run.
  for (const Json& r : result["runs"]) {
    if (r["mesh"] != "box") continue;
    EXPECT_GE(r["after"]["min_scaled_jacobian"].get<double>(), result["meshes"][1]["input"]["min_scaled_jacobian"].get<double>());
    EXPECT_LE(r["after"]["worst_condition"].get<double>(), result["meshes"][1]["input"]["worst_condition"].get<double>());
  }
  // Per-cell CSV: cell, input, published, one column per run of the mesh.
  const std::string cells = read_text(dir / "cells-tangled.csv");
  EXPECT_EQ(cells.substr(0, cells.find('\n')),
            "cell,input,published,worst-cg/fixed/condition,worst-cg/slide/condition,smart-laplace/fixed/condition");
  EXPECT_EQ(std::count(cells.begin(), cells.end(), '\n'), 1 + tangled["cells"].get<int>());
  // summary.csv: a header, input + published for the first mesh, input for the second, 6 runs.
  const std::string summary = read_text(dir / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 1 + 3 + 6);
  EXPECT_NE(summary.find("tangled,published: itself,"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "results.json"));
}

}  // namespace
}  // namespace hexshape::testing
