// Level sets of the quad objective (paper Figs. 2-3): the regular configuration has its minimum
// F = 0 at the centre, infeasible positions are marked (null / nan), the figure configurations
// are valid and distinct, the spec is validated with errors naming the JSON path, and the CLI
// writes the files.
#include "experiments/level_sets.hpp"
#include "mesh/error.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::experiments {
namespace {

using nlohmann::json;

std::string error_of(const json& spec) {
  try {
    parse_level_set_spec(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(LevelSets, RegularConfigurationHasMinimumZeroAtTheCentre) {
  const json r = run_level_set(json{{"configuration", "regular"}, {"grid", 21}, {"range", {-1, 1, -1, 1}}});
  ASSERT_FALSE(r["minimum"].is_null());
  EXPECT_NEAR(r["minimum"]["F"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(r["minimum"]["x"].get<double>(), 0.0, 1e-7);
  EXPECT_NEAR(r["minimum"]["y"].get<double>(), 0.0, 1e-7);
  EXPECT_NEAR(r["F"][10][10].get<double>(), 0.0, 1e-14);
  for (const auto& row : r["F"])
    for (const auto& f : row)
      if (!f.is_null()) {
        EXPECT_GT(f.get<double>(), -1e-14);
      }
}

TEST(LevelSets, InfeasiblePointsAreMarked) {
  const json r = run_level_set(json{{"configuration", "regular"}, {"grid", 21}, {"range", {-1, 1, -1, 1}}});
  int infeasible = 0;
  for (int j = 0; j < 21; ++j)
    for (int i = 0; i < 21; ++i) {
      const double x = r["x"][i].get<double>(), y = r["y"][j].get<double>();
      const double d = std::abs(x) + std::abs(y) - 1.0;  // feasible iff |x| + |y| < 1
      if (std::abs(d) < 1e-9) continue;
      EXPECT_EQ(r["F"][j][i].is_null(), d > 0) << x << " " << y;
      infeasible += r["F"][j][i].is_null();
    }
  EXPECT_GT(infeasible, 100);
  const double fraction = r["feasible_fraction"].get<double>();
  EXPECT_GT(fraction, 0.4);
  EXPECT_LT(fraction, 0.6);
}

TEST(LevelSets, FigureConfigurationsAreValidAndDistinct) {
  const json a = run_level_set(json{{"configuration", "fig2"}, {"grid", 41}});
  const json b = run_level_set(json{{"configuration", "fig3"}, {"grid", 41}, {"metric", "mean-ratio"}});
  for (const json* r : {&a, &b}) {
    ASSERT_FALSE((*r)["minimum"].is_null());
    EXPECT_GT((*r)["minimum"]["F"].get<double>(), 0.01);  // irregular: not the ideal patch
    EXPECT_LT((*r)["minimum"]["gradient_norm"].get<double>(), 1e-6);
    EXPECT_NE((*r)["note"].get<std::string>().find("approximate"), std::string::npos);
    EXPECT_EQ((*r)["boundary_nodes"].size(), 8u);
  }
  EXPECT_NE(a["boundary_nodes"], b["boundary_nodes"]);
  EXPECT_EQ(b["metric"], "mean-ratio");
  // No grid value is below the minimum found.
  for (const auto& row : a["F"])
    for (const auto& f : row)
      if (!f.is_null()) {
        EXPECT_GE(f.get<double>(), a["minimum"]["F"].get<double>() - 1e-12);
      }
}

TEST(LevelSets, CustomNodes) {
  json nodes = json::array();
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) nodes.push_back({2.0 * i, 1.0 * j});  // 2 x 1 rectangles
  const json r = run_level_set(json{{"configuration", {{"nodes", nodes}}}, {"grid", 11}});
  EXPECT_EQ(r["configuration"], "custom");
  EXPECT_NEAR(r["minimum"]["x"].get<double>(), 0.0, 1e-7);
  EXPECT_NEAR(r["minimum"]["y"].get<double>(), 0.0, 1e-7);
  EXPECT_GT(r["minimum"]["F"].get<double>(), 0.0);  // rectangles are not squares
}

TEST(LevelSets, SpecErrorsNameTheJsonPath) {
  EXPECT_EQ(error_of({{"grid", -3}}), "grid: expected a positive integer");
  EXPECT_EQ(error_of({{"grid", "many"}}), "grid: expected a positive integer");
  EXPECT_EQ(error_of({{"grid", 2.5}}), "grid: expected a positive integer");
  EXPECT_EQ(error_of({{"grid", 1}}), "grid: expected an integer from 2 to 2001");
  EXPECT_EQ(error_of({{"gird", 10}}).rfind("gird: unknown key (known: ", 0), 0u);
  EXPECT_EQ(error_of({{"type", "convexity"}}), "type: expected \"level-set\"");
  EXPECT_EQ(error_of({{"metric", 7}}), "metric: expected a string");
  EXPECT_EQ(error_of({{"metric", "nope"}}).rfind("metric: unknown metric 'nope'", 0), 0u);
  EXPECT_EQ(error_of({{"range", {0, 1, 2}}}), "range: expected [xmin, xmax, ymin, ymax]");
  EXPECT_EQ(error_of({{"range", {0, 1, 2, "x"}}}), "range[3]: expected a number");
  EXPECT_EQ(error_of({{"range", {1, 0, 0, 1}}}), "range: expected xmin < xmax and ymin < ymax");
  EXPECT_EQ(error_of({{"configuration", "fig9"}}).rfind("configuration: unknown configuration 'fig9'", 0), 0u);
  EXPECT_EQ(error_of({{"configuration", 3}}).rfind("configuration: expected ", 0), 0u);
  EXPECT_EQ(error_of({{"configuration", {{"nodes", {1, 2}}}}}), "configuration.nodes: expected 9 nodes [[x, y], ...] (id i + 3 j)");
  json nodes = json::array();
  for (int v = 0; v < 9; ++v) nodes.push_back({0.0, 0.0});
  nodes[3] = {1.0};
  EXPECT_EQ(error_of({{"configuration", {{"nodes", nodes}}}}), "configuration.nodes[3]: expected [x, y]");
  nodes[3] = {1.0, 0.0};
  EXPECT_EQ(error_of({{"configuration", {{"nodes", nodes}, {"nodez", 1}}}}).rfind("configuration.nodez: unknown key", 0), 0u);
  EXPECT_EQ(error_of(json::array()), "spec: expected a JSON object");
}

TEST(LevelSets, CommandWritesJsonAndCsv) {
  testing::ScratchDir dir;
  testing::write_text(dir / "spec.json", R"({"type": "level-set", "configuration": "fig3", "grid": 15})");
  const auto run = testing::run_hexshape({"levelset", (dir / "spec.json").string(), "--out", (dir / "out").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = json::parse(testing::read_text(dir / "out" / "levelset-fig3-condition.json"));
  EXPECT_EQ(r["grid"], 15);
  const std::string csv = testing::read_text(dir / "out" / "levelset-fig3-condition.csv");
  EXPECT_EQ(csv.rfind("x,y,F,feasible\n", 0), 0u);
  EXPECT_NE(csv.find(",nan,0\n"), std::string::npos);  // infeasible corners of the box

  testing::write_text(dir / "bad.json", R"({"type": "level-set", "grid": -3})");
  const auto bad = testing::run_hexshape({"levelset", (dir / "bad.json").string(), "--out", (dir / "out2").string()});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("grid: expected a positive integer"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out2"));  // validated before anything is written
}

}  // namespace
}  // namespace hexshape::experiments
