// Names read from JSON become file and folder names, so only plain names pass: every field that
// makes a path (an experiment's name, its fallback from the file name, a sweep point's name, the
// studies' output stems and the names built from them) refuses absolute paths, "..", separators,
// an empty name, NUL and other control characters with one line naming the field.
#include "experiments/file_name.hpp"
#include "experiments/spec.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

namespace hexshape::testing {
namespace {

using experiments::Json;

// Plain names are accepted whatever else they contain; the rest must each be refused.
const std::vector<std::string> kPlain = {"table3-meshes", "a b", "x.y", "run_1", "\xc3\xbcnicode",
                                         "x..y", std::string(experiments::kMaxNameLength, 'n')};
const std::vector<std::string> kNotPlain = {"",
                                            ".",
                                            "..",
                                            "../../../tmp/x",
                                            "/tmp/x",
                                            "/",
                                            "a/b",
                                            "a/",
                                            "a\\b",
                                            "..\\x",
                                            ".hidden",
                                            std::string("a\0b", 3),
                                            std::string(1, '\0'),
                                            "a\nb",
                                            "tab\there",
                                            "del\x7f",
                                            "\x1b[31mred",
                                            std::string(experiments::kMaxNameLength + 1, 'n')};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_refused(const std::string& message, const std::string& field, const std::string& context) {
  EXPECT_EQ(message.rfind(field + ": expected", 0), 0u) << context << "\nmessage: " << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << context << " not one line: " << message;
  EXPECT_EQ(message.find('\0'), std::string::npos) << context;
}

TEST(PlainName, AcceptsPlainNamesAndRefusesPaths) {
  for (const auto& name : kPlain) EXPECT_EQ(experiments::why_not_plain_name(name), "") << name;
  for (const auto& name : kNotPlain) EXPECT_NE(experiments::why_not_plain_name(name), "") << Json(name).dump();
}

TEST(PlainName, TheErrorIsOneLineNamingTheFieldAndShowingTheNameEscaped) {
  EXPECT_EQ(error_of([] { experiments::check_plain_name("../../../tmp/x", "sweep[2].name"); }),
            "sweep[2].name: expected a plain name, not a path (no '/' or '\\') (got \"../../../tmp/x\")");
  EXPECT_EQ(error_of([] { experiments::check_plain_name(std::string("a\0b", 3), "name"); }),
            "name: expected a plain name without control characters (got \"a\\u0000b\")");
  EXPECT_EQ(error_of([] { experiments::check_plain_name("..", "name"); }),
            "name: expected a plain name, not starting with '.' (got \"..\")");
  EXPECT_EQ(error_of([] { experiments::check_plain_name("", "name"); }), "name: expected a non-empty name (got \"\")");
  // Bytes that are not UTF-8 are shown replaced, not thrown about by the JSON library.
  expect_refused(error_of([] { experiments::check_plain_name("\xff/x", "name"); }), "name", "invalid UTF-8");
  for (const auto& name : kNotPlain)
    expect_refused(error_of([&] { experiments::check_plain_name(name, "name"); }), "name", Json(name).dump());
}

TEST(PlainName, FileInJoinsOnlyPlainFileNames) {
  EXPECT_EQ(experiments::file_in("/out", "a.json", "name"), std::filesystem::path("/out/a.json"));
  // A file name may be longer than a name (suffixes), up to NAME_MAX.
  EXPECT_NO_THROW(experiments::file_in("/out", std::string(experiments::kMaxFileNameLength, 'f'), "name"));
  for (const auto& file : {std::string("/etc/passwd"), std::string("../x.json"), std::string("a/b.csv"),
                           std::string(experiments::kMaxFileNameLength + 1, 'f')})
    expect_refused(error_of([&] { experiments::file_in("/out", file, "name"); }), "name", file);
}

Json optimize_spec() { return Json::parse(R"({"mesh": {"generator": "box", "cells": 2}})"); }

TEST(PlainName, AnOptimizeExperimentsNameMustBePlain) {
  for (const auto& name : kNotPlain) {
    Json spec = optimize_spec();
    spec["name"] = name;
    expect_refused(error_of([&] { experiments::parse_experiment(spec, {}); }), "name", Json(name).dump());
  }
  Json spec = optimize_spec();
  spec["name"] = 3;
  EXPECT_EQ(error_of([&] { experiments::parse_experiment(spec, {}); }), "name: expected a string");
  for (const auto& name : kPlain) {
    spec["name"] = name;
    EXPECT_EQ(experiments::parse_experiment(spec, {}).name, name);
  }
}

TEST(PlainName, TheNameTakenFromTheFileNameMustBePlainToo) {
  for (const auto& fallback : {std::string("../x"), std::string("/abs"), std::string(".json")})
    expect_refused(error_of([&] { experiments::parse_experiment(optimize_spec(), {}, fallback); }),
                   "name (not set; taken from the file name)", fallback);
  ScratchDir dir;
  write_text(dir / ".json", optimize_spec().dump());
  expect_refused(error_of([&] { experiments::load_experiment(dir / ".json"); }),
                 "name (not set; taken from the file name)", ".json");
  write_text(dir / "fine.json", optimize_spec().dump());
  EXPECT_EQ(experiments::load_experiment(dir / "fine.json").name, "fine");
}

TEST(PlainName, ASweepCannotRenameTheExperiment) {
  Json spec = optimize_spec();
  spec["name"] = "base";
  spec["sweep"] = Json::parse(R"([{"label": "a"}, {"name": "../../../tmp/x"}])");
  EXPECT_EQ(error_of([&] { experiments::parse_experiment(spec, {}); }),
            "sweep[1].name: a sweep point cannot rename the experiment (its runs share one output folder)");
  spec["sweep"] = Json::parse(R"({"path": "name", "values": ["base", "/tmp/x"]})");
  EXPECT_EQ(error_of([&] { experiments::parse_experiment(spec, {}); }),
            "sweep[1].name: a sweep point cannot rename the experiment (its runs share one output folder)");
  spec["sweep"] = Json::parse(R"({"path": "name", "values": ["base"]})");
  EXPECT_EQ(experiments::parse_experiment(spec, {}).runs.size(), 1u);
}

TEST(PlainName, EveryStudysNameMustBePlain) {
  const std::vector<Json> studies = {
      Json::parse(R"({"type": "level-set", "configuration": "fig2", "grid": 3})"),
      Json::parse(R"({"type": "convexity", "trials": 1, "cases": ["quad-1"], "metrics": ["condition"]})"),
      Json::parse(R"({"type": "segment", "case": "quad-1", "a": [0.5, 0.5], "b": [0.6, 0.5],
                      "nodes": [[0,0],[1,0],[2,0],[0,1],[1,1],[2,1],[0,2],[1,2],[2,2]]})"),
  };
  for (const Json& study : studies) {
    EXPECT_NO_THROW(experiments::parse_experiment(study, {}, "fine")) << study.dump();
    for (const auto& name : kNotPlain) {
      Json spec = study;
      spec["name"] = name;
      expect_refused(error_of([&] { experiments::parse_experiment(spec, {}); }), "name",
                     study["type"].dump() + " " + Json(name).dump());
    }
  }
}

TEST(PlainName, AConvexityNameLeavesRoomForTheNamesBuiltFromIt) {
  // Its counterexamples become segment specs named <name>-recheck-counterexample-<case>-<metric>,
  // which must themselves be plain names when re-run.
  Json spec = Json::parse(R"({"type": "convexity", "trials": 1, "cases": ["quad-2"], "metrics": ["inverse-condition"]})");
  spec["name"] = std::string(experiments::kMaxNameLength - 10, 'c');
  expect_refused(error_of([&] { experiments::parse_experiment(spec, {}); }), "name", "long convexity name");
  spec["name"] = std::string(60, 'c');
  EXPECT_NO_THROW(experiments::parse_experiment(spec, {}));
}

}  // namespace
}  // namespace hexshape::testing
