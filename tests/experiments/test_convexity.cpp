// The sublevel-set convexity checker: it detects known non-convex sublevel sets (so it can
// fail), accepts convex and quasi-convex functions, reports segments that leave the domain, and
// the study on node patches is deterministic, validated, and re-runs its counterexamples.
#include "experiments/convexity.hpp"
#include "mesh/error.hpp"
#include "metrics/registry.hpp"
#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::experiments {
namespace {

using nlohmann::json;

ConvexityOptions small_options() {
  ConvexityOptions o;
  o.pool = 128;
  o.candidate_budget = 5000;
  o.pairs_per_level = 12;
  o.lines = 12;
  return o;
}

ConvexityReport check(const ScalarField& f, Eigen::VectorXd minimizer, double scale, std::uint64_t seed = 3) {
  mesh::SplitMix64 rng(seed);
  return check_sublevel_convexity(f, minimizer, scale, small_options(), rng);
}

Eigen::VectorXd point(double x, double y) {
  Eigen::VectorXd p(2);
  p << x, y;
  return p;
}

TEST(Convexity, DetectsTheBananaOfRosenbrock) {
  // Rosenbrock's function has banana-shaped (non-convex) sublevel sets around its minimum (1, 1).
  const auto f = [](const Eigen::VectorXd& x) { return std::pow(1 - x[0], 2) + 10 * std::pow(x[1] - x[0] * x[0], 2); };
  const ConvexityReport r = check(f, point(1, 1), 2.0);
  EXPECT_FALSE(r.sublevel_convex() && r.line_quasiconvex());
  EXPECT_GT(r.pair_violations + r.line_violations, 0);
  ASSERT_TRUE(r.worst_pair || r.worst_line);
  ASSERT_TRUE(r.lowest);
  EXPECT_GT(r.lowest->value, r.lowest->level);
}

TEST(Convexity, DetectsTwoWells) {
  // Two separate minima: low sublevel sets have two components.
  const auto f = [](const Eigen::VectorXd& x) {
    return std::min(std::pow(x[0] - 1, 2), std::pow(x[0] + 1, 2)) + x[1] * x[1];
  };
  const ConvexityReport r = check(f, point(1, 0), 2.0);
  EXPECT_GT(r.pair_violations, 0);
  EXPECT_GT(r.line_violations, 0);
  EXPECT_GT(std::max(r.worst_pair->relative, r.worst_line->relative), 0.5);
}

TEST(Convexity, AcceptsAConvexFunction) {
  const auto f = [](const Eigen::VectorXd& x) { return x[0] * x[0] + 3 * x[1] * x[1] + x[0] * x[1] + std::exp(x[0]); };
  // exp(x) + x^2 + ... has its minimum near x = -0.43, y = 0.07; the checker needs a point near it.
  const ConvexityReport r = check(f, point(-0.43, 0.07), 1.5);
  EXPECT_EQ(r.pair_violations, 0);
  EXPECT_EQ(r.line_violations, 0);
  EXPECT_GT(r.pairs, 50);
  EXPECT_EQ(r.lines, 12);
  EXPECT_LE(r.worst_pair->relative, 0.0);
}

TEST(Convexity, AcceptsAQuasiConvexFunctionThatIsNotConvex) {
  // |x|^(1/4): not convex, but every sublevel set is a disc.
  const auto f = [](const Eigen::VectorXd& x) { return std::pow(x[0] * x[0] + x[1] * x[1], 0.125); };
  const ConvexityReport r = check(f, point(0, 0), 1.0);
  EXPECT_EQ(r.pair_violations, 0);
  EXPECT_EQ(r.line_violations, 0);
}

TEST(Convexity, ReportsSegmentsThatLeaveTheDomain) {
  // A convex function on a domain with a slit cut out (the domain is not convex).
  const auto f = [](const Eigen::VectorXd& x) {
    if (x[0] > 0.1 && std::abs(x[1]) < 0.05) return std::numeric_limits<double>::infinity();
    return x[0] * x[0] + x[1] * x[1];
  };
  const ConvexityReport r = check(f, point(-0.05, 0), 1.0);
  EXPECT_GT(r.left_domain, 0);
  EXPECT_FALSE(r.sublevel_convex());
}

TEST(Convexity, OneFreeQuadNodeIsConvexForEveryMetric) {
  // Each quad corner's kappa/2 = |T|^2 / (2 det T) is quadratic over affine in the free node, hence
  // convex, so F is convex on quad-1 patches for every metric: the study must agree.
  const json r = run_convexity(json{{"type", "convexity"},
                                    {"trials", 3},
                                    {"seed", 11},
                                    {"cases", {"quad-1"}},
                                    {"options", {{"pool", 96}, {"pairs_per_level", 8}, {"lines", 8}}}});
  ASSERT_EQ(r["summary"].size(), metrics::metric_names().size());
  for (const auto& row : r["summary"]) {
    EXPECT_EQ(row["convex"], 3) << row.dump();
    EXPECT_EQ(row["fraction_convex"], 1.0);
    EXPECT_FALSE(row["worst"]["is_violation"].get<bool>());
    EXPECT_FALSE(row.contains("lowest"));
  }
}

TEST(Convexity, StudyIsDeterministic) {
  const json spec = {{"type", "convexity"},
                     {"trials", 2},
                     {"seed", 4},
                     {"metrics", {"condition"}},
                     {"cases", {"quad-2"}},
                     {"options", {{"pool", 48}, {"pairs_per_level", 4}, {"lines", 4}}}};
  EXPECT_EQ(run_convexity(spec), run_convexity(spec));
}

TEST(Convexity, TwoFreeQuadNodesCanBeNonConvex) {
  // A counterexample the study found (seed 1, trial 3, condition metric), rounded to 3 decimals:
  // F rises from 6.26 at a to about 19 between a and b (F(b) = 2.6).
  const json spec = {{"type", "segment"},
                     {"case", "quad-2"},
                     {"metric", "condition"},
                     {"nodes",
                      {{-1.361, -1.201}, {-0.507, -0.734}, {0.309, -0.761}, {1.501, -1.162}, {-1.742, -0.207},
                       {-0.5, 0.0}, {0.5, 0.0}, {1.712, 0.179}, {-1.477, 1.269}, {-0.655, 1.266}, {0.429, 0.878},
                       {1.469, 1.051}}},
                     {"a", {-0.507, 0.089, -0.377, 0.13}},
                     {"b", {-0.376, -0.378, 0.085, 0.216}},
                     {"samples", 51},
                     {"found", {{"note", "free-form"}}}};
  const json r = run_segment(spec);
  EXPECT_NEAR(r["level"].get<double>(), r["F_a"].get<double>(), 0.0);
  EXPECT_GT(r["violation"].get<double>(), 10.0);
  EXPECT_GT(r["relative"].get<double>(), 1.0);
  EXPECT_FALSE(r["left_feasible_set"].get<bool>());
  EXPECT_EQ(r["t"].size(), 51u);
}

TEST(Convexity, StudyWritesReRunnableCounterexamples) {
  // Seed 1, trial 3 of quad-2 is non-convex for the condition metric (with these options).
  const json result = run_convexity(json{{"type", "convexity"},
                                         {"trials", 4},
                                         {"seed", 1},
                                         {"cases", {"quad-2"}},
                                         {"metrics", {"condition"}},
                                         {"multistart", 2},
                                         {"options", {{"pool", 256}, {"levels", 8}, {"pairs_per_level", 16},
                                                      {"lines", 16}, {"line_samples", 96}}}});
  const json& row = result["summary"][0];
  EXPECT_EQ(row["convex"], 3);
  ASSERT_TRUE(row.contains("worst"));
  EXPECT_EQ(row["worst"]["trial"], 3);
  ASSERT_TRUE(row["worst"].contains("spec"));
  testing::ScratchDir dir;
  const auto written = write_convexity(result, dir.path());
  ASSERT_GE(written.size(), 3u);
  const json spec = json::parse(testing::read_text(dir / "convexity-counterexample-quad-2-condition.json"));
  const json rerun = run_segment(spec);
  EXPECT_GT(rerun["violation"].get<double>(), 0.0);
  EXPECT_NEAR(rerun["level"].get<double>(), row["worst"]["level"].get<double>(), 1e-12);
  EXPECT_EQ(testing::read_text(dir / "convexity.csv").rfind("case,metric,trials,", 0), 0u);
}

std::string error_of(const json& spec) {
  try {
    parse_convexity_spec(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Convexity, SpecErrorsNameTheJsonPath) {
  EXPECT_EQ(error_of({{"trials", 0}}), "trials: expected a positive integer");
  EXPECT_EQ(error_of({{"seed", -1}}), "seed: expected a non-negative integer");
  EXPECT_EQ(error_of({{"cases", {"quad-1", "hex-3"}}}).rfind("cases[1]: unknown case 'hex-3'", 0), 0u);
  EXPECT_EQ(error_of({{"cases", "quad-1"}}), "cases: expected a non-empty array of strings");
  EXPECT_EQ(error_of({{"metrics", {"condition", 3}}}), "metrics[1]: expected a string");
  EXPECT_EQ(error_of({{"metrics", {"conditon"}}}).rfind("metrics[0]: unknown metric 'conditon'", 0), 0u);
  EXPECT_EQ(error_of({{"options", {{"pool", "big"}}}}), "options.pool: expected a positive integer");
  EXPECT_EQ(error_of({{"options", {{"pol", 3}}}}).rfind("options.pol: unknown key", 0), 0u);
  EXPECT_EQ(error_of({{"amplitude", 0.7}}), "amplitude: expected a number in [0, 0.5)");
  EXPECT_EQ(error_of({{"trails", 3}}).rfind("trails: unknown key", 0), 0u);
  EXPECT_EQ(error_of({{"multistart", -2}}), "multistart: expected an integer from 0 to 1000");
  EXPECT_EQ(error_of({{"name", "../x"}}), "name: expected a plain name, not a path (no '/' or '\\') (got \"../x\")");

  auto segment_error = [](const json& spec) {
    try {
      parse_segment_spec(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(segment_error({{"type", "segment"}}), "case: missing (required)");
  EXPECT_EQ(segment_error({{"case", "quad-1"}, {"nodes", {1}}}), "nodes: expected 9 nodes [x, y] for quad-1");
}

}  // namespace
}  // namespace hexshape::experiments
