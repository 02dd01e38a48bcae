// Spec validation: every bad spec is refused before anything runs with one line naming the JSON
// path; good specs read the values they give and the defaults they leave out.
#include "experiments/spec.hpp"
#include "optimizers/presets.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using experiments::Json;

Json base_spec() {
  return Json::parse(R"({
    "name": "t",
    "mesh": {"generator": "box", "cells": [3, 3, 3], "perturb": {"amplitude": 0.2, "seed": 4}},
    "metric": "condition",
    "optimizer": {"name": "paper-cg", "settings": {"armijo": 0.001}},
    "problem": {"p": 1.5, "floor": 0, "cull": false, "measure": "rms", "gradient": "numerical", "threads": 1},
    "stop": {"time_limit": 10, "max_iterations": 50, "at_target": false, "gradient_tolerance": 1e-9},
    "outputs": {"trace": false, "meshes": "final", "format": "vtk"}
  })");
}

// The error message of parsing `spec`, or "" when it parses.
std::string error_of(const Json& spec) {
  try {
    experiments::parse_experiment(spec, {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Parses base_spec() with `patch` merged in and expects an error starting with `expected`.
void expect_error(const Json& patch, const std::string& expected) {
  Json spec = base_spec();
  experiments::merge_patch(spec, patch);
  const std::string message = error_of(spec);
  EXPECT_EQ(message.substr(0, expected.size()), expected) << "patch " << patch.dump() << "\nmessage: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
}

TEST(Spec, ReadsEveryField) {
  const experiments::ExperimentSpec spec = experiments::parse_experiment(base_spec(), {});
  ASSERT_EQ(spec.runs.size(), 1u);
  const experiments::RunSpec& run = spec.runs[0];
  EXPECT_EQ(spec.name, "t");
  EXPECT_EQ(spec.type, "optimize");
  EXPECT_EQ(run.mesh.cells, (std::vector<int>{3, 3, 3}));
  EXPECT_DOUBLE_EQ(run.mesh.amplitude, 0.2);
  EXPECT_EQ(run.mesh.seed, 4u);
  EXPECT_EQ(run.request.optimizer, "paper-cg");
  EXPECT_DOUBLE_EQ(run.request.options.settings["armijo"].get<double>(), 0.001);
  EXPECT_DOUBLE_EQ(run.request.problem.p, 1.5);
  ASSERT_TRUE(run.request.problem.floor.has_value());
  EXPECT_DOUBLE_EQ(*run.request.problem.floor, 0.0);
  EXPECT_FALSE(run.request.problem.cull);
  EXPECT_EQ(run.request.problem.measure, optimizers::ElementMeasure::kRmsCorner);
  EXPECT_EQ(run.request.problem.gradient, optimizers::GradientMode::kNumerical);
  EXPECT_EQ(run.request.problem.threads, 1);
  EXPECT_DOUBLE_EQ(run.request.options.time_limit, 10.0);
  EXPECT_EQ(run.request.options.max_iterations, 50);
  EXPECT_FALSE(run.request.options.stop_at_target);
  EXPECT_DOUBLE_EQ(run.request.options.gradient_tolerance, 1e-9);
  EXPECT_FALSE(spec.outputs.trace);
  EXPECT_EQ(spec.outputs.meshes, "final");
  EXPECT_EQ(spec.outputs.format, "vtk");
}

TEST(Spec, DefaultsForWhatIsLeftOut) {
  const experiments::ExperimentSpec spec = experiments::parse_experiment(Json::parse(R"({"mesh": {"generator": "box"}})"), {}, "fallback");
  ASSERT_EQ(spec.runs.size(), 1u);
  const auto& run = spec.runs[0];
  EXPECT_EQ(spec.name, "fallback");
  EXPECT_EQ(run.mesh.cells, (std::vector<int>{10, 10, 10}));
  EXPECT_EQ(run.request.metric, "condition");
  EXPECT_EQ(run.request.optimizer, "paper-cg");
  EXPECT_DOUBLE_EQ(run.request.problem.p, 2.0);
  EXPECT_FALSE(run.request.problem.floor.has_value());
  EXPECT_TRUE(run.request.problem.cull);
  EXPECT_EQ(run.request.problem.measure, optimizers::ElementMeasure::kWorstCorner);
  EXPECT_TRUE(run.request.options.stop_at_target);
  EXPECT_TRUE(spec.outputs.summary);
  EXPECT_TRUE(spec.outputs.trace);
  EXPECT_EQ(spec.outputs.meshes, "none");
}

TEST(Spec, OneIntegerStandsForEveryDirection) {
  const auto spec = experiments::parse_experiment(Json::parse(R"({"mesh": {"generator": "box", "cells": 4}})"), {});
  EXPECT_EQ(spec.runs[0].mesh.cells, (std::vector<int>{4, 4, 4}));
}

TEST(Spec, UnknownKeysAreErrorsWithAHint) {
  expect_error({{"problme", {{"p", 2}}}}, "problme: unknown key (did you mean 'problem'?)");
  expect_error({{"problem", {{"flor", 2}}}}, "problem.flor: unknown key (did you mean 'floor'?)");
  expect_error({{"mesh", {{"perturb", {{"seeed", 2}}}}}}, "mesh.perturb.seeed: unknown key (did you mean 'seed'?)");
  expect_error({{"stop", {{"max_iteration", 2}}}}, "stop.max_iteration: unknown key (did you mean 'max_iterations'?)");
  expect_error({{"outputs", {{"mesh", "final"}}}}, "outputs.mesh: unknown key (did you mean 'meshes'?)");
  expect_error({{"optimizer", {{"setings", Json::object()}}}}, "optimizer.setings: unknown key (did you mean 'settings'?)");
}

// The free-node rule is the Problem's alone now; an old file that still picks one is told so
// rather than run with a rule it did not ask for.
TEST(Spec, TheRemovedFreeNodeRuleIsNamed) {
  expect_error({{"problem", {{"free_nodes", "interior"}}}}, "problem.free_nodes: no longer an option: after culling, the free nodes are");
  expect_error({{"problem", {{"free_nodes", "culled"}}}}, "problem.free_nodes: no longer an option");
}

TEST(Spec, WrongTypes) {
  expect_error({{"problem", {{"p", "2"}}}}, "problem.p: expected a number, got a string");
  expect_error({{"problem", {{"cull", 1}}}}, "problem.cull: expected true or false, got 1");
  expect_error({{"stop", {{"max_iterations", 2.5}}}}, "stop.max_iterations: expected an integer, got a number");
  expect_error({{"metric", 3}}, "metric: expected a string, got an integer");
  expect_error({{"problem", 3}}, "problem: expected a JSON object, got an integer");
  expect_error({{"mesh", {{"lo", {0, 0}}}}}, "mesh.lo: expected 3 numbers, got [0,0]");
  expect_error({{"optimizer", {{"settings", 3}}}}, "optimizer.settings: expected a JSON object");
  expect_error({{"optimizer", 7}}, "optimizer: expected an optimizer name or");
}

TEST(Spec, OutOfRangeValues) {
  expect_error({{"mesh", {{"cells", {10, 10}}}}}, "mesh.cells: expected 3 positive integers");
  expect_error({{"mesh", {{"cells", {10, 0, 10}}}}}, "mesh.cells: expected 3 positive integers");
  expect_error({{"problem", {{"p", 0.5}}}}, "problem.p: expected a number in [1, 1000000], got 0.5");
  expect_error({{"problem", {{"floor", -1}}}}, "problem.floor: expected a number >= 0, got -1");
  expect_error({{"mesh", {{"perturb", {{"amplitude", 0.7}}}}}}, "mesh.perturb.amplitude: expected a number in [0, 0.5], got 0.7");
  expect_error({{"stop", {{"max_iterations", -1}}}}, "stop.max_iterations: expected an integer in [0, 1000000000], got -1");
  expect_error({{"problem", {{"measure", "worse"}}}}, "problem.measure: expected one of worst, rms, got \"worse\"");
  expect_error({{"outputs", {{"meshes", "all"}}}}, "outputs.meshes: expected one of none, final, initial-and-final, got \"all\"");
  expect_error({{"mesh", {{"hi", {1, 0, 1}}}}}, "mesh.hi: must exceed 'lo' in every coordinate");
}

TEST(Spec, UnknownNamesAndMissingFiles) {
  expect_error({{"metric", "conditon"}}, "metric: unknown metric 'conditon' (known: ");
  expect_error({{"optimizer", "paper-gc"}}, "optimizer: unknown optimizer 'paper-gc' (known: ");
  expect_error({{"optimizer", {{"name", "paper-gc"}}}}, "optimizer.name: unknown optimizer 'paper-gc' (known: ");
  expect_error({{"type", "level-sets"}}, "type: unknown experiment type 'level-sets'");
  Json missing = {{"mesh", {{"file", "/nonexistent/mesh.vtk"}, {"generator", nullptr}, {"cells", nullptr}, {"perturb", nullptr}}}};
  expect_error(missing, "mesh.file: no such file: /nonexistent/mesh.vtk");
  expect_error({{"mesh", {{"file", "x.vtk"}}}}, "mesh: give either 'file' or 'generator', not both");
  Json neither = base_spec();
  neither["mesh"] = Json::object();
  EXPECT_EQ(error_of(neither).substr(0, 40), "mesh: expected 'generator' (box or recta");
  Json no_mesh = base_spec();
  no_mesh.erase("mesh");
  EXPECT_EQ(error_of(no_mesh).substr(0, 14), "mesh: missing ");
}

TEST(Spec, OptimizerSettingsAreCheckedBeforeAnyRun) {
  expect_error({{"optimizer", {{"settings", {{"armjo", 0.1}}}}}}, "optimizer.settings.armjo: unknown setting for paper-cg");
  expect_error({{"optimizer", {{"settings", {{"armijo", 2.0}}}}}}, "optimizer.settings.armijo: expected a number in");
}

// A spec without "preset" gets "paper", whose settings are what such a spec got before presets
// existed (the values DefaultsForWhatIsLeftOut checks), so existing files give the same numbers.
TEST(Spec, ASpecWithoutPresetGetsThePaperPreset) {
  EXPECT_STREQ(experiments::kDefaultPreset, "paper");
  const Json bare = Json::parse(R"({"mesh": {"generator": "box", "cells": 2}})");
  Json paper = bare;
  paper["preset"] = "paper";
  const auto& a = experiments::parse_experiment(bare, {}).runs[0].request;
  const auto& b = experiments::parse_experiment(paper, {}).runs[0].request;
  EXPECT_EQ(a.optimizer, b.optimizer);
  EXPECT_EQ(a.problem.floor, b.problem.floor);
  EXPECT_EQ(a.problem.cull, b.problem.cull);
  EXPECT_EQ(a.problem.gradient, b.problem.gradient);
  EXPECT_EQ(b.optimizer, "paper-cg");
  EXPECT_FALSE(b.problem.floor.has_value());
  EXPECT_TRUE(b.problem.cull);
  EXPECT_EQ(b.problem.gradient, optimizers::GradientMode::kAnalytic);
}

TEST(Spec, ThePresetSetsOptimizerFloorCullingAndGradient) {
  const auto spec = experiments::parse_experiment(
      Json::parse(R"({"mesh": {"generator": "box", "cells": 2}, "preset": "fast"})"), {});
  const auto& r = spec.runs[0].request;
  const optimizers::Preset fast = optimizers::preset("fast");
  EXPECT_EQ(r.optimizer, fast.optimizer);
  EXPECT_EQ(r.problem.floor, fast.floor);
  EXPECT_EQ(r.problem.cull, fast.cull);
  EXPECT_EQ(r.problem.gradient, fast.gradient);
  EXPECT_EQ(r.optimizer, "worst-cg");
  EXPECT_EQ(r.problem.floor, std::optional<double>(0.0));
  EXPECT_FALSE(r.problem.cull);
}

TEST(Spec, KeysGivenOverrideThePreset) {
  Json spec = Json::parse(R"({"mesh": {"generator": "box", "cells": 2}, "preset": "fast", "optimizer": "lbfgs",
                              "problem": {"floor": 4, "cull": true, "gradient": "numerical"}})");
  const auto& r = experiments::parse_experiment(spec, {}).runs[0].request;
  EXPECT_EQ(r.optimizer, "lbfgs");
  EXPECT_EQ(r.problem.floor, std::optional<double>(4.0));
  EXPECT_TRUE(r.problem.cull);
  EXPECT_EQ(r.problem.gradient, optimizers::GradientMode::kNumerical);
  // null, like a missing key, leaves the preset's value.
  spec["problem"] = Json::parse(R"({"floor": null, "cull": null, "gradient": null})");
  spec.erase("optimizer");
  const auto& n = experiments::parse_experiment(spec, {}).runs[0].request;
  EXPECT_EQ(n.optimizer, "worst-cg");
  EXPECT_EQ(n.problem.floor, std::optional<double>(0.0));
  EXPECT_FALSE(n.problem.cull);
  EXPECT_EQ(n.problem.gradient, optimizers::GradientMode::kAnalytic);
}

TEST(Spec, APresetCanBeSwept) {
  const auto spec = experiments::parse_experiment(
      Json::parse(R"({"mesh": {"generator": "box", "cells": 2}, "sweep": {"path": "preset", "values": ["fast", "paper"]}})"), {});
  ASSERT_EQ(spec.runs.size(), 2u);
  EXPECT_EQ(spec.runs[0].request.optimizer, "worst-cg");
  EXPECT_EQ(spec.runs[1].request.optimizer, "paper-cg");
  EXPECT_EQ(spec.runs[0].label, "preset=fast");
}

TEST(Spec, PresetErrorsNameTheJsonPath) {
  expect_error({{"preset", "fats"}}, "preset: unknown preset 'fats' (did you mean 'fast'?) (known: fast, paper)");
  expect_error({{"preset", 3}}, "preset: expected a string, got an integer");
  expect_error({{"sweep", {{{"label", "a"}}, {{"preset", "slow"}}}}}, "sweep[1].preset: unknown preset 'slow'");
  // The preset's optimizer's settings are checked like any other.
  expect_error({{"preset", "fast"}, {"optimizer", {{"name", "worst-cg"}, {"settings", {{"armijo", nullptr}, {"stage_iteratons", 5}}}}}},
               "optimizer.settings.stage_iteratons: unknown setting for worst-cg");
  expect_error({{"sweep", {{{"label", "a"}}, {{"optimizer", {{"name", "paper-cg"}, {"settings", {{"armijo", 7}}}}}}}}},
               "sweep[1].optimizer.settings.armijo: expected a number in");
}

TEST(Spec, FileMeshResolvesSharedAndRelativePaths) {
  const auto spec = experiments::parse_experiment(
      Json::parse(R"({"mesh": {"file": "$shared/meshes/gmsh/cube_subdiv.vtk", "kind": "hex"}})"), {});
  EXPECT_EQ(spec.runs[0].mesh.resolved, (shared_dir() / "meshes/gmsh/cube_subdiv.vtk").lexically_normal());
  const auto relative = experiments::parse_experiment(Json::parse(R"({"mesh": {"file": "gmsh/cube_subdiv.vtk"}})"),
                                                      shared_dir() / "meshes");
  EXPECT_TRUE(std::filesystem::exists(relative.runs[0].mesh.resolved));
}

TEST(Spec, SweepErrorsNameThePoint) {
  Json spec = base_spec();
  spec["sweep"] = Json::parse(R"([{"label": "a"}, {"label": "b"}, {"mesh": {"cells": [4, 4]}}])");
  EXPECT_EQ(error_of(spec), "sweep[2].mesh.cells: expected 3 positive integers, got [4,4]");

  spec["sweep"] = Json::parse(R"({"path": "problem.flor", "values": [1, 2]})");
  EXPECT_EQ(error_of(spec).substr(0, 43), "sweep[0].problem.flor: unknown key (did you");

  spec["sweep"] = Json::parse(R"({"path": "problem.p", "values": [2, 3, 0]})");
  EXPECT_EQ(error_of(spec), "sweep[2].problem.p: expected a number in [1, 1000000], got 0");

  spec["sweep"] = Json::parse(R"({"path": "problem.p", "values": 2})");
  EXPECT_EQ(error_of(spec), "sweep.values: expected a non-empty array");

  spec["sweep"] = Json::parse(R"({"path": "problem.p", "valuez": [2]})");
  EXPECT_EQ(error_of(spec).substr(0, 45), "sweep.valuez: unknown key (did you mean 'valu");

  spec["sweep"] = Json::parse(R"({"product": [{"path": "problem.p", "values": [2]}, {"paths": ["a", "b"], "values": [[1]]}]})");
  EXPECT_EQ(error_of(spec), "sweep.product[1].values[0]: expected an array of 2 values, one per path");

  spec["sweep"] = Json::parse(R"([{"problem": {"a.b[": 1}}])");
  EXPECT_EQ(error_of(spec).substr(0, 35), "sweep[0].problem.a.b[: unknown key ");

  spec["sweep"] = Json::parse(R"({"path": "problem..p", "values": [2]})");
  EXPECT_EQ(error_of(spec).substr(0, 46), "sweep.path: malformed path 'problem..p' (empty");
}

TEST(Spec, AnErrorInTheBaseIsNamedOnceByItsOwnPath) {
  Json spec = base_spec();
  spec["mesh"]["cells"] = Json::array({1, 2});
  spec["sweep"] = Json::parse(R"({"path": "problem.p", "values": [2, 3]})");
  EXPECT_EQ(error_of(spec), "mesh.cells: expected 3 positive integers, got [1,2]");
}

TEST(Spec, EverySweepPointIsValidatedBeforeTheFirstRun) {
  Json spec = base_spec();
  // The last of 50 points is bad: nothing may run, so the whole spec must be refused.
  Json values = Json::array();
  for (int i = 0; i < 49; ++i) values.push_back(2.0 + i);
  values.push_back("x");
  spec["sweep"] = {{"path", "problem.p"}, {"values", values}};
  EXPECT_EQ(error_of(spec), "sweep[49].problem.p: expected a number, got a string");
}

TEST(Spec, RepetitionErrors) {
  Json spec = base_spec();
  spec["repetitions"] = 0;
  EXPECT_EQ(error_of(spec), "repetitions: expected an integer in [1, 100000] or an object");
  spec["repetitions"] = {{"seeds", {1, -2}}};
  EXPECT_EQ(error_of(spec), "repetitions.seeds[1]: expected an integer >= 0");
  spec["repetitions"] = {{"count", 2}, {"sed_path", "x"}};
  EXPECT_EQ(error_of(spec).substr(0, 48), "repetitions.sed_path: unknown key (did you mean ");
  spec["repetitions"] = {{"count", 2}, {"seed_path", "problem.threads"}};
  EXPECT_EQ(error_of(spec), "");
  Json file = Json::parse(R"({"mesh": {"file": "$shared/meshes/gmsh/cube_subdiv.vtk"}, "repetitions": 2})");
  EXPECT_EQ(error_of(file).substr(0, 57), "repetitions: the default seed_path mesh.perturb.seed need");
}

TEST(Spec, JsonSyntaxErrorNamesFileLineAndColumn) {
  ScratchDir dir;
  write_text(dir / "bad.json", "{\n  \"mesh\": {\"generator\": \"box\",}\n}\n");
  try {
    experiments::load_experiment(dir / "bad.json");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.json:2:"), std::string::npos) << m;
    EXPECT_NE(m.find("not valid JSON"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(Spec, OtherTypesNeedNoOptimizeKeys) {
  // Only "optimize" is built in here; other types are dispatched through the table.
  EXPECT_EQ(error_of(Json::parse(R"({"type": "optimize", "mesh": {"generator": "box"}})")), "");
  EXPECT_NE(error_of(Json::parse(R"({"type": 3})")).find("type: expected a string"), std::string::npos);
}

}  // namespace
}  // namespace hexshape::testing
