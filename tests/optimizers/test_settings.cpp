// Typed optimizer settings, checked without a mesh (validate_settings), agree with what each
// optimizer's minimize reports on a mesh; presets and the registries' entries.
#include "metrics/registry.hpp"
#include "optimizers/optimize.hpp"
#include "optimizers/presets.hpp"
#include "optimizers/registry.hpp"
#include "optimizers/settings_types.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <functional>

namespace hexshape::testing {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A concrete optimizer name for every registry entry ("nlopt:" is a family).
std::vector<std::string> concrete_optimizers() {
  std::vector<std::string> names;
  for (const auto& e : optimizers::optimizer_entries())
    names.push_back(e.name.back() == ':' ? e.name + "LD_LBFGS" : e.name);
  return names;
}

// Settings that break each optimizer's reading in a different way.
std::vector<nlohmann::json> bad_settings() {
  return {
      {{"nonsense", 1}},
      nlohmann::json::array(),
      {{"armijo", 0.9}},
      {{"initial_step", "long"}},
      {{"tolerance", -1.0}},
      {{"scheme", "sor"}},
      {{"line_search", "wolfe"}},
      {{"stages", 2.5}},
      {{"growth", 100.0}},
      {{"memory", 0}},
      {{"barrier", "wall"}},
      {{"record_every", 0}},
  };
}

TEST(Settings, ValidateWithoutAMeshSaysWhatMinimizeSays) {
  const mesh::HexMesh m = perturbed_box(3, 0.2, 4);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  for (const auto& name : concrete_optimizers()) {
    if (optimizers::optimizer_entry(name).value.untangles_only) continue;  // checked below: optimize() never calls their minimize
    for (const auto& settings : bad_settings()) {
      optimizers::OptimizerOptions options;
      options.max_iterations = 1;
      options.settings = settings;
      const std::string on_mesh = error_of([&] { run_optimizer(m, name, "condition", o, options); });
      const std::string without = error_of([&] { optimizers::validate_settings(name, settings); });
      EXPECT_EQ(without, on_mesh) << name << " " << settings.dump();
    }
    EXPECT_EQ(error_of([&] { optimizers::validate_settings(name, nlohmann::json::object()); }), "") << name;
  }
}

TEST(Settings, MessagesNameTheKey) {
  EXPECT_EQ(error_of([] { optimizers::validate_settings("paper-cg", {{"armijo", 0.9}}); }),
            "settings.armijo: expected a number in [0.000000, 0.500000], got 0.900000");
  EXPECT_EQ(error_of([] { optimizers::validate_settings("laplace", {{"scheme", "sor"}}); }),
            "settings.scheme: expected one of gauss-seidel, jacobi");
  EXPECT_EQ(error_of([] { optimizers::validate_settings("smart-laplace", {{"relaxation", 1}}); }),
            "settings.relaxation: unknown setting for smart-laplace (known: record_every, tolerance)");
  EXPECT_EQ(error_of([] { optimizers::validate_settings("worst-cg", {{"stages", 13}}); }),
            "settings.stages: expected an integer in [1, 12]");
  EXPECT_EQ(error_of([] { optimizers::validate_settings("worst-cg", {{"line_search", "wolfe"}}); }),
            "settings.line_search: expected one of auto, model, paper");
  // Checks that need the algorithm: a global NLopt algorithm needs a box, and gets one by default.
  EXPECT_EQ(error_of([] { optimizers::validate_settings("nlopt:GN_DIRECT", {{"bound", 0.0}}); }),
            "nlopt:GN_DIRECT: a global algorithm needs settings.bound > 0 (a box around the start)");
  EXPECT_EQ(error_of([] { optimizers::validate_settings("nlopt:GN_DIRECT", nlohmann::json::object()); }), "");
  EXPECT_NE(error_of([] { optimizers::validate_settings("nlopt:LD_NEWTON", nlohmann::json::object()); })
                .find("unknown NLopt algorithm 'LD_NEWTON'"),
            std::string::npos);
  EXPECT_NE(error_of([] { optimizers::validate_settings("paper", nlohmann::json::object()); })
                .find("unknown optimizer 'paper' (known: "),
            std::string::npos);
  // The untangling methods take no optimizer settings (theirs are the untangling stage's).
  EXPECT_NE(error_of([] { optimizers::validate_settings("untangle-knupp", {{"beta", 0.1}}); }).find("settings.beta"),
            std::string::npos);
}

TEST(Settings, IsValidChecksAStructBuiltInCode) {
  optimizers::PaperCgSettings cg;
  std::string why;
  EXPECT_TRUE(cg.IsValid(&why));
  cg.max_line_search = 0;
  EXPECT_FALSE(cg.IsValid(&why));
  EXPECT_EQ(why, "settings.max_line_search: expected an integer in [1, 1000]");
  EXPECT_EQ(why, error_of([] { optimizers::PaperCgSettings::parse({{"max_line_search", 0}}); }));

  optimizers::LaplaceSettings laplace;
  laplace.scheme = "sor";
  EXPECT_FALSE(laplace.IsValid(&why));
  EXPECT_EQ(why, "settings.scheme: expected one of gauss-seidel, jacobi");

  optimizers::NloptSettings mma = optimizers::NloptSettings::defaults_for("nlopt:LD_MMA");
  EXPECT_TRUE(mma.IsValid(&why));
  EXPECT_EQ(mma.bound, 0.0);
  EXPECT_EQ(mma.local_algorithm, "");
  EXPECT_EQ(optimizers::NloptSettings::defaults_for("nlopt:AUGLAG").local_algorithm, "LD_LBFGS");
  EXPECT_EQ(optimizers::NloptSettings::defaults_for("nlopt:GN_DIRECT").bound, 0.5);
  // Parsing keeps the defaults of the keys not given.
  const auto parsed = optimizers::WorstCgSettings::parse({{"stages", 3}});
  EXPECT_EQ(parsed.stages, 3);
  EXPECT_EQ(parsed.growth, optimizers::WorstCgSettings{}.growth);
}

TEST(Presets, FastAndPaper) {
  EXPECT_EQ(optimizers::presets().names(), (std::vector<std::string>{"fast", "paper"}));
  optimizers::OptimizeRequest request;
  request.metric = "mean-ratio";
  request.problem.p = 1.5;
  optimizers::apply(optimizers::preset("fast"), request);
  EXPECT_EQ(request.optimizer, "worst-cg");
  EXPECT_EQ(request.problem.floor, 0.0);
  EXPECT_FALSE(request.problem.cull);
  EXPECT_EQ(request.problem.gradient, optimizers::GradientMode::kAnalytic);
  optimizers::apply(optimizers::preset("paper"), request);
  EXPECT_EQ(request.optimizer, "paper-cg");
  EXPECT_FALSE(request.problem.floor.has_value());  // the metric's default
  EXPECT_TRUE(request.problem.cull);
  EXPECT_EQ(request.metric, "mean-ratio");
  EXPECT_EQ(request.problem.p, 1.5);
  EXPECT_EQ(error_of([] { optimizers::preset("quick"); }), "unknown preset 'quick' (known: fast, paper)");
  for (const auto& e : optimizers::presets().entries()) {
    EXPECT_TRUE(optimizers::has_optimizer(e.value.optimizer)) << e.name;
    EXPECT_FALSE(e.description.empty()) << e.name;
  }
}

TEST(Presets, PaperFloorIsTheMetricsDefault) {
  // The problem resolves an unset floor from the metric: p^2 for condition, none for the others.
  const mesh::HexMesh m = perturbed_box(3, 0.2, 4);
  optimizers::ProblemOptions o;
  o.p = 1.7;
  o.threads = 1;
  EXPECT_DOUBLE_EQ(optimizers::make_problem(m, "condition", o)->floor(), 1.7 * 1.7);
  EXPECT_DOUBLE_EQ(metrics::default_floor("condition", 1.7), 1.7 * 1.7);
  for (const char* metric : {"mean-ratio", "modified-winslow", "inverse-condition"}) {
    EXPECT_EQ(optimizers::make_problem(m, metric, o)->floor(), 0.0) << metric;
    EXPECT_EQ(metrics::default_floor(metric, 1.7), 0.0) << metric;
    EXPECT_FALSE(metrics::make_metric(metric)->default_floor(1.7).has_value()) << metric;
  }
}

TEST(Registries, EveryEntryIsDescribedAndMadeByItsName) {
  for (const auto& e : optimizers::optimizer_entries()) {
    EXPECT_FALSE(e.description.empty()) << e.name;
    EXPECT_TRUE(static_cast<bool>(e.value.make)) << e.name;
  }
  for (const auto& name : concrete_optimizers()) EXPECT_EQ(optimizers::make_optimizer(name)->name(), name);
  EXPECT_EQ(optimizers::optimizer_names().size(), optimizers::optimizer_entries().size());
  for (const auto& e : metrics::metric_entries()) {
    EXPECT_FALSE(e.description.empty()) << e.name;
    EXPECT_EQ(e.value()->name(), e.name);
  }
  EXPECT_EQ(metrics::metric_names(), (std::vector<std::string>{"condition", "inverse-condition", "mean-ratio",
                                                               "modified-winslow", "scaled-jacobian"}));
  EXPECT_EQ(error_of([] { metrics::make_metric("kappa"); }),
            "unknown metric 'kappa' (known: condition, inverse-condition, mean-ratio, modified-winslow, "
            "scaled-jacobian)");
}

}  // namespace
}  // namespace hexshape::testing
