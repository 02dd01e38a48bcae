// Sweep expansion and repetitions: which points, in which order, with which values and labels.
#include "experiments/spec.hpp"
#include "experiments/sweep.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using experiments::Json;

Json base() { return Json::parse(R"({"mesh": {"generator": "box", "cells": [2, 2, 2]}, "problem": {"p": 2}})"); }

experiments::ExperimentSpec parse_with(const Json& sweep, const Json& repetitions = nullptr) {
  Json spec = base();
  if (!sweep.is_null()) spec["sweep"] = sweep;
  if (!repetitions.is_null()) spec["repetitions"] = repetitions;
  return experiments::parse_experiment(spec, {});
}

TEST(Sweep, NoSweepIsOnePoint) {
  const auto spec = parse_with(nullptr);
  EXPECT_EQ(spec.points, 1);
  ASSERT_EQ(spec.runs.size(), 1u);
  EXPECT_EQ(spec.runs[0].label, "");
  EXPECT_EQ(spec.runs[0].parameters, Json::object());
}

TEST(Sweep, OnePathSetsEachValue) {
  const auto spec = parse_with(Json::parse(R"({"path": "problem.floor", "values": [0, 4, 9]})"));
  ASSERT_EQ(spec.runs.size(), 3u);
  const double expected[] = {0, 4, 9};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(spec.runs[i].point, i);
    EXPECT_DOUBLE_EQ(*spec.runs[i].request.problem.floor, expected[i]);
    EXPECT_EQ(spec.runs[i].parameters["problem.floor"], expected[i]);
    EXPECT_DOUBLE_EQ(spec.runs[i].request.problem.p, 2.0);  // untouched
  }
  EXPECT_EQ(spec.runs[1].label, "problem.floor=4");
}

TEST(Sweep, ArrayIndicesAndNewKeysInPaths) {
  const auto spec = parse_with(Json::parse(R"({"path": "mesh.cells[1]", "values": [3, 5]})"));
  ASSERT_EQ(spec.runs.size(), 2u);
  EXPECT_EQ(spec.runs[1].mesh.cells, (std::vector<int>{2, 5, 2}));
  const auto added = parse_with(Json::parse(R"({"path": "stop.max_iterations", "values": [7]})"));
  EXPECT_EQ(added.runs[0].request.options.max_iterations, 7);
}

TEST(Sweep, PathsVaryTogether) {
  const auto spec = parse_with(Json::parse(R"({"paths": ["label", "mesh.cells"], "values": [["small", 2], ["big", 4]]})"));
  ASSERT_EQ(spec.runs.size(), 2u);
  EXPECT_EQ(spec.runs[0].label, "small");
  EXPECT_EQ(spec.runs[1].label, "big");
  EXPECT_EQ(spec.runs[1].mesh.cells, (std::vector<int>{4, 4, 4}));
}

TEST(Sweep, ProductIsCartesianFirstAxisSlowest) {
  const auto spec = parse_with(Json::parse(R"({"product": [
      {"path": "problem.measure", "values": ["worst", "rms"]},
      {"path": "problem.p", "values": [2, 3, 4]}]})"));
  ASSERT_EQ(spec.runs.size(), 6u);
  EXPECT_EQ(spec.points, 6);
  const char* measures[] = {"worst", "worst", "worst", "rms", "rms", "rms"};
  const double ps[] = {2, 3, 4, 2, 3, 4};
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(optimizers::to_string(spec.runs[i].request.problem.measure), measures[i]) << i;
    EXPECT_DOUBLE_EQ(spec.runs[i].request.problem.p, ps[i]) << i;
  }
  EXPECT_EQ(spec.runs[4].label, "problem.measure=rms, problem.p=3");
}

TEST(Sweep, PatchesMergeAndNullRestoresTheDefault) {
  Json spec = base();
  spec["problem"]["floor"] = 7;
  spec["sweep"] = Json::parse(R"([{"label": "as is"}, {"label": "default floor", "problem": {"floor": null}},
                                  {"problem": {"cull": false}, "stop": {"at_target": false}}])");
  const auto parsed = experiments::parse_experiment(spec, {});
  ASSERT_EQ(parsed.runs.size(), 3u);
  EXPECT_EQ(parsed.runs[0].label, "as is");
  EXPECT_DOUBLE_EQ(*parsed.runs[0].request.problem.floor, 7.0);
  EXPECT_FALSE(parsed.runs[1].request.problem.floor.has_value());
  EXPECT_DOUBLE_EQ(parsed.runs[1].request.problem.p, 2.0);  // merged, not replaced
  EXPECT_FALSE(parsed.runs[2].request.problem.cull);
  EXPECT_FALSE(parsed.runs[2].request.options.stop_at_target);
  EXPECT_DOUBLE_EQ(*parsed.runs[2].request.problem.floor, 7.0);
  EXPECT_EQ(parsed.runs[2].label, R"({"problem":{"cull":false},"stop":{"at_target":false}})");
}

TEST(Sweep, ProductWithAPatchAxis) {
  const auto spec = parse_with(Json::parse(R"({"product": [
      {"patches": [{"label": "a"}, {"label": "b", "optimizer": "paper-cg"}]},
      {"path": "problem.p", "values": [2, 3]}]})"));
  ASSERT_EQ(spec.runs.size(), 4u);
  EXPECT_EQ(spec.runs[2].label, "b, problem.p=2");
}

TEST(Sweep, RepetitionsSetTheSeed) {
  Json spec = base();
  spec["mesh"]["perturb"] = {{"amplitude", 0.2}};
  spec["sweep"] = Json::parse(R"({"path": "problem.p", "values": [2, 3]})");
  spec["repetitions"] = 3;
  const auto parsed = experiments::parse_experiment(spec, {});
  ASSERT_EQ(parsed.runs.size(), 6u);
  EXPECT_EQ(parsed.repetitions, 3);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(parsed.runs[i].point, i / 3);
    EXPECT_EQ(parsed.runs[i].repetition, i % 3);
    EXPECT_EQ(parsed.runs[i].mesh.seed, static_cast<std::uint64_t>(1 + i % 3));
    EXPECT_EQ(*parsed.runs[i].seed, static_cast<std::uint64_t>(1 + i % 3));
  }
  spec["repetitions"] = {{"seeds", {11, 5}}};
  const auto listed = experiments::parse_experiment(spec, {});
  ASSERT_EQ(listed.runs.size(), 4u);
  EXPECT_EQ(listed.runs[1].mesh.seed, 5u);
  spec["repetitions"] = {{"count", 2}, {"first_seed", 100}};
  EXPECT_EQ(experiments::parse_experiment(spec, {}).runs[1].mesh.seed, 101u);
}

TEST(Sweep, ExpandSweepDirectly) {
  const Json b = base();
  const auto points = experiments::expand_sweep(b, nullptr);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].spec, b);
  const Json sweep = Json::parse(R"({"path": "problem.p", "values": [5]})");
  const auto one = experiments::expand_sweep(b, &sweep);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].spec["problem"]["p"], 5);
  EXPECT_EQ(one[0].spec["mesh"], b["mesh"]);
}

}  // namespace
}  // namespace hexshape::testing
