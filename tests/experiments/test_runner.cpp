// The runner and `hexshape run`: the files it writes, determinism for the same seeds, atomic
// outputs after a failure, interruption, and the one-line errors of the command.
#include "experiments/experiment_file.hpp"
#include "experiments/experiment_types.hpp"
#include "experiments/runner.hpp"
#include "experiments/spec.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>
#include <algorithm>

#include <sys/wait.h>
#include <unistd.h>

namespace hexshape::testing {
namespace {

using experiments::Json;

Json small_spec() {
  return Json::parse(R"({
    "name": "small",
    "mesh": {"generator": "box", "cells": [4, 4, 4], "perturb": {"amplitude": 0.3, "seed": 1}},
    "problem": {"p": 1.3, "floor": 0, "cull": false},
    "stop": {"at_target": false, "max_iterations": 15},
    "sweep": {"path": "problem.measure", "values": ["worst", "rms"]},
    "repetitions": 2,
    "outputs": {"trace": true, "meshes": "initial-and-final", "format": "vtu"}
  })");
}

std::vector<std::string> files_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Removes every timing (keys ending in "seconds", start and finish times) so two runs compare equal.
void strip_timings(Json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const std::string& key = it.key();
      const bool timing = (key.size() >= 7 && key.compare(key.size() - 7, 7, "seconds") == 0) || key == "started" ||
                          key == "finished";
      if (timing) it = j.erase(it);
      else {
        strip_timings(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) strip_timings(e);
  }
}

// The CSV without the columns whose header ends in "seconds".
std::string csv_without_timings(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  std::vector<bool> keep;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    if (header) {
      for (const auto& c : cells) keep.push_back(!(c.size() >= 7 && c.compare(c.size() - 7, 7, "seconds") == 0));
      header = false;
    }
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

std::filesystem::path write_spec(const ScratchDir& dir, const Json& spec, const std::string& name = "spec.json") {
  write_text(dir / name, spec.dump(2));
  return dir / name;
}

TEST(Runner, WritesEveryOutput) {
  ScratchDir dir;
  experiments::RunContext options;
  options.out_dir = dir / "out";
  options.quiet = true;
  const auto outcome = experiments::run_experiment_file(write_spec(dir, small_spec()), options);
  EXPECT_EQ(outcome.status, "complete");
  const std::vector<std::string> expected = {
      "mesh-000-initial.vtu", "mesh-000.vtu", "mesh-001-initial.vtu", "mesh-001.vtu", "mesh-002-initial.vtu",
      "mesh-002.vtu",         "mesh-003-initial.vtu", "mesh-003.vtu", "results.json", "summary.csv",
      "trace-000.csv",        "trace-001.csv", "trace-002.csv", "trace-003.csv"};
  EXPECT_EQ(files_in(options.out_dir), expected);

  const Json results = Json::parse(read_text(options.out_dir / "results.json"));
  EXPECT_EQ(results["status"], "complete");
  EXPECT_EQ(results["spec"], small_spec());
  EXPECT_EQ(results["hexshape"]["version"].get<std::string>().empty(), false);
  EXPECT_TRUE(results["hexshape"].contains("git_commit"));
  EXPECT_GE(results["machine"]["cores"].get<int>(), 1);
  EXPECT_TRUE(results["machine"].contains("cpu_model"));
  ASSERT_EQ(results["runs"].size(), 4u);
  const Json& run = results["runs"][3];
  EXPECT_EQ(run["point"], 1);
  EXPECT_EQ(run["repetition"], 1);
  EXPECT_EQ(run["seed"], 2);
  EXPECT_EQ(run["parameters"]["problem.measure"], "rms");
  EXPECT_EQ(run["iterations"], 15);
  EXPECT_EQ(run["status"], "iteration-limit");
  EXPECT_EQ(run["before"]["cells"], 64);
  EXPECT_LT(run["after"]["condition"]["max"].get<double>(), run["before"]["condition"]["max"].get<double>());
  EXPECT_GT(run["max_displacement"].get<double>(), 0.0);
  EXPECT_TRUE(run["grid_distance"]["max_over_h"].is_number());

  const std::string summary = read_text(options.out_dir / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 5);
  EXPECT_EQ(summary.rfind("run,point,repetition,seed,label,", 0), 0u);
  const std::string trace = read_text(options.out_dir / "trace-002.csv");
  EXPECT_EQ(std::count(trace.begin(), trace.end(), '\n'), 17);  // header + iterations 0..15
}

// With slide the boundary nodes move too: F without the floor at the end is taken with every node
// at its final point (with the boundary nodes left at the input's, screw2's cells tangled: none).
TEST(Runner, TheUnflooredObjectiveOfASlideRunIsAtTheFinalBoundary) {
  ScratchDir dir;
  Json spec = Json::parse(R"({"name": "slide", "preset": "fast", "problem": {"boundary": "slide"}, "stop": {"max_iterations": 3}})");
  spec["mesh"] = {{"file", shared_mesh("real/hexsmoothing_screw2_2699.mesh").string()}};
  experiments::RunContext options;
  options.out_dir = dir / "out";
  options.quiet = true;
  options.threads = 1;
  ASSERT_EQ(experiments::run_experiment_file(write_spec(dir, spec), options).status, "complete");
  const Json run = Json::parse(read_text(options.out_dir / "results.json"))["runs"][0];
  ASSERT_GT(run["boundary"]["deviation"]["max"].get<double>(), 0.0);
  ASSERT_TRUE(run["objective_unfloored"]["final"].is_number());
  // The fast preset's floor is 0: the unfloored F at the end is the mesh's F, from its qualities.
  EXPECT_NEAR(run["objective_unfloored"]["final"].get<double>(), run["after"]["objective"].get<double>(), 1e-12);
  EXPECT_LT(run["objective_unfloored"]["final"].get<double>(), run["objective_unfloored"]["initial"].get<double>());
}

TEST(Runner, SameSeedsGiveTheSameResultsExceptTimings) {
  ScratchDir dir;
  const auto spec = write_spec(dir, small_spec());
  experiments::RunContext a, b;
  a.out_dir = dir / "a";
  b.out_dir = dir / "b";
  a.quiet = b.quiet = true;
  b.threads = 1;  // a different thread count must not change anything either
  experiments::run_experiment_file(spec, a);
  experiments::run_experiment_file(spec, b);
  Json ra = Json::parse(read_text(a.out_dir / "results.json")), rb = Json::parse(read_text(b.out_dir / "results.json"));
  strip_timings(ra);
  strip_timings(rb);
  ra.erase("threads_option");
  rb.erase("threads_option");
  EXPECT_EQ(ra, rb);
  for (const std::string f : {"summary.csv", "trace-000.csv", "trace-003.csv"})
    EXPECT_EQ(csv_without_timings(read_text(a.out_dir / f)), csv_without_timings(read_text(b.out_dir / f))) << f;
  EXPECT_EQ(read_text(a.out_dir / "mesh-001.vtu"), read_text(b.out_dir / "mesh-001.vtu"));
}

TEST(Runner, DifferentSeedsGiveDifferentMeshes) {
  const auto spec = experiments::parse_experiment(small_spec(), {});
  experiments::RunContext options;
  options.quiet = true;
  const auto result = experiments::run_experiment(spec, options);
  ASSERT_EQ(result.runs.size(), 4u);
  EXPECT_NE(result.runs[0].result.before.condition.max, result.runs[1].result.before.condition.max);
}

TEST(Runner, AFailedRunLeavesOnlyCompleteFiles) {
  ScratchDir dir;
  Json spec = Json::parse(R"({"name": "fails", "problem": {"p": 1.2}, "stop": {"max_iterations": 3},
                              "outputs": {"meshes": "final"}})");
  spec["mesh"] = {{"file", shared_mesh("mesquite/1000hex-block-internal-bias.vtk").string()}};
  // The second point is tangled where the optimizer would move nodes: it fails at run time.
  spec["sweep"] = {{"path", "mesh.file"},
                   {"values", {shared_mesh("mesquite/1000hex-block-internal-bias.vtk").string(),
                               shared_mesh("mesquite/hex_5_tangled.vtk").string()}}};
  experiments::RunContext options;
  options.out_dir = dir / "out";
  options.quiet = true;
  try {
    experiments::run_experiment_file(write_spec(dir, spec), options);
    FAIL() << "expected the tangled mesh to fail";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("run 001 (hex_5_tangled.vtk", 0), 0u) << m;
    EXPECT_NE(m.find("tangled"), std::string::npos) << m;
  }
  const std::vector<std::string> expected = {"mesh-000.vtu", "results.json", "summary.csv", "trace-000.csv"};
  EXPECT_EQ(files_in(options.out_dir), expected);  // no temporary file, nothing of the failed run
  const Json results = Json::parse(read_text(options.out_dir / "results.json"));
  EXPECT_EQ(results["status"], "failed");
  EXPECT_EQ(results["runs"].size(), 1u);
  EXPECT_EQ(results["error"].get<std::string>().rfind("run 001", 0), 0u);
  const std::string summary = read_text(options.out_dir / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 2);
}

// results.json says which cells were optimized: a quad file read with kind auto is "quad" (the
// plots group the comparison charts by it), a generated box and a hex file are "hex".
TEST(Runner, ReportsTheKindOfCellsOfTheMeshBuilt) {
  Json spec = Json::parse(R"({"name": "kinds", "problem": {"p": 1.2, "floor": 0, "cull": false},
                              "stop": {"at_target": false, "max_iterations": 2}, "outputs": {"meshes": "none"}})");
  spec["mesh"] = {{"file", shared_mesh("mesquite/quads/square_quad_10_rand.vtk").string()}};
  spec["sweep"] = {{"patches", Json::array({Json::object(),
                                            {{"mesh", {{"file", nullptr}, {"generator", "box"}, {"cells", 3}}}},
                                            {{"mesh", {{"file", shared_mesh("gmsh/cube_subdiv.vtk").string()}}}}})}};
  experiments::RunContext options;
  options.quiet = true;
  const auto result = experiments::run_experiment(experiments::parse_experiment(spec, {}), options);
  ASSERT_EQ(result.runs.size(), 3u);
  EXPECT_EQ(experiments::run_to_json(result.runs[0])["mesh"]["kind"], "quad");
  EXPECT_EQ(experiments::run_to_json(result.runs[1])["mesh"]["kind"], "hex");
  EXPECT_EQ(experiments::run_to_json(result.runs[2])["mesh"]["kind"], "hex");
}

TEST(Runner, ABadSpecWritesNothing) {
  ScratchDir dir;
  Json spec = small_spec();
  spec["sweep"]["values"].push_back("worse");
  experiments::RunContext options;
  options.out_dir = dir / "out";
  options.quiet = true;
  EXPECT_THROW(experiments::run_experiment_file(write_spec(dir, spec), options), InputError);
  EXPECT_FALSE(std::filesystem::exists(options.out_dir));
}

TEST(Runner, InterruptionStopsAndKeepsWhatFinished) {
  ScratchDir dir;
  const auto spec = experiments::parse_experiment(small_spec(), {});
  std::atomic<bool> flag{false};
  experiments::RunContext options;
  options.out_dir = dir / "out";
  options.quiet = true;
  options.interrupt = &flag;
  int checkpoints = 0;
  options.checkpoint = [&](const Json&) {
    if (++checkpoints == 2) flag = true;  // after the first run: as if Ctrl-C came during the second
  };
  const auto result = experiments::run_experiment(spec, options);
  EXPECT_EQ(result.status, "interrupted");
  ASSERT_EQ(result.runs.size(), 1u);
  EXPECT_FALSE(result.runs[0].interrupted);

  // A flag already set starts nothing (the SIGINT test below interrupts inside a run).
  std::atomic<bool> early{true};
  experiments::RunContext none;
  none.quiet = true;
  none.interrupt = &early;
  const auto nothing = experiments::run_experiment(spec, none);
  EXPECT_EQ(nothing.status, "interrupted");
  EXPECT_TRUE(nothing.runs.empty());
}

TEST(Runner, AnExperimentIsParsedOnceAndRunFromItsTypedSpec) {
  // A type registered for this test counts how often its spec is parsed and run.
  static int parses = 0, runs = 0;
  experiments::experiment_types().add(
      "test-counting", "counts parses and runs (test_runner.cpp)",
      {[](experiments::ExperimentSpec& spec) {
         ++parses;
         spec.study = spec.raw.at("value").get<int>() * 2;
       },
       [](const experiments::ExperimentSpec& spec, const experiments::RunContext& context) {
         ++runs;
         EXPECT_EQ(context.threads, 3);
         return Json{{"doubled", std::any_cast<int>(spec.study)}};
       }});
  ScratchDir dir;
  experiments::RunContext context;
  context.out_dir = dir / "out";
  context.threads = 3;
  const auto outcome = experiments::run_experiment_file(
      write_spec(dir, Json{{"name", "counting"}, {"type", "test-counting"}, {"value", 21}}), context);
  EXPECT_EQ(parses, 1);
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(outcome.status, "complete");
  const Json results = Json::parse(read_text(dir / "out" / "results.json"));
  EXPECT_EQ(results["result"]["doubled"], 42);
  EXPECT_EQ(results["threads_option"], 3);
}

TEST(Runner, ACallersCheckpointIsStillCalledBesideResultsJson) {
  ScratchDir dir;
  Json spec = small_spec();
  spec.erase("repetitions");
  spec["outputs"]["meshes"] = "none";
  experiments::RunContext context;
  context.out_dir = dir / "out";
  context.quiet = true;
  std::vector<std::size_t> seen;
  context.checkpoint = [&](const Json& partial) { seen.push_back(partial["runs"].size()); };
  const auto result = experiments::run_and_record(experiments::parse_experiment(spec, {}), context);
  EXPECT_EQ(result.runs.size(), 2u);
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 2}));
  EXPECT_EQ(Json::parse(read_text(dir / "out" / "results.json"))["runs"].size(), 2u);
}

TEST(RunCommand, RunsAFileAndReportsErrorsInOneLine) {
  ScratchDir dir;
  Json spec = small_spec();
  spec.erase("repetitions");
  spec["outputs"]["meshes"] = "none";
  const RunResult ok = run_hexshape({"run", write_spec(dir, spec).string(), "--out", (dir / "out").string(), "--quiet"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "results.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "summary.csv"));

  spec["mesh"]["cells"] = Json::array({4, 4});
  const RunResult bad = run_hexshape({"run", write_spec(dir, spec, "bad.json").string(), "--out", (dir / "bad").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(bad.err, "hexshape: error: mesh.cells: expected 3 positive integers, got [4,4]\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));

  const RunResult missing = run_hexshape({"run", (dir / "none.json").string(), "--out", (dir / "x").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("cannot read the experiment file"), std::string::npos) << missing.err;
}

TEST(RunCommand, SigintStopsTheRunWritesWhatFinishedAndExits130) {
  ScratchDir dir;
  // Long enough that Ctrl-C arrives during the first run: a 24^3 brick, numerical gradient, one
  // thread, no stopping test that could end it early.
  Json spec = Json::parse(R"({"name": "long",
    "mesh": {"generator": "box", "cells": [24, 24, 24], "perturb": {"amplitude": 0.3, "seed": 3}},
    "problem": {"floor": 0, "cull": false, "gradient": "numerical", "threads": 1},
    "stop": {"at_target": false, "max_iterations": 100000, "time_limit": 120},
    "sweep": {"path": "problem.p", "values": [2, 3]}})");
  const auto spec_file = write_spec(dir, spec);
  const auto out = dir / "out", err = dir / "stderr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen(err.c_str(), "w", stderr) || !std::freopen("/dev/null", "w", stdout)) _exit(127);
    std::string binary = HEXSHAPE_BINARY, run = "run", file = spec_file.string(), o = "--out", od = out.string();
    char* argv[] = {binary.data(), run.data(), file.data(), o.data(), od.data(), nullptr};
    ::execv(binary.c_str(), argv);
    _exit(127);
  }
  // Wait for the optimizer's first progress line, i.e. for the signal handler to be in place.
  for (int i = 0; i < 600 && read_text(err).find("iteration") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << read_text(err);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_text(err);
  const Json results = Json::parse(read_text(out / "results.json"));
  EXPECT_EQ(results["status"], "interrupted");
  ASSERT_EQ(results["runs"].size(), 1u);
  EXPECT_EQ(results["runs"][0]["interrupted"], true);
  EXPECT_EQ(results["runs"][0]["status"], "interrupted");
  EXPECT_TRUE(std::filesystem::exists(out / "trace-000.csv"));
  EXPECT_FALSE(std::filesystem::exists(out / "trace-001.csv"));
  for (const auto& name : files_in(out)) EXPECT_EQ(name.find(".hexshape-tmp"), std::string::npos) << name;
}

}  // namespace
}  // namespace hexshape::testing
