// The NLopt adapter: algorithm names, settings, the derivative-free size limit, the barrier
// that keeps NLopt out of tangled meshes, the best feasible iterate, the target p, and the
// registry entries of the optimizers of this folder.
#include "mesh/error.hpp"
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <functional>

namespace hexshape::testing {
namespace {

using optimizers::Status;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Nlopt, AlgorithmNames) {
  EXPECT_EQ(optimizers::make_optimizer("nlopt:LD_LBFGS")->name(), "nlopt:LD_LBFGS");
  EXPECT_NO_THROW(optimizers::make_optimizer("nlopt:ld_mma"));
  EXPECT_NO_THROW(optimizers::make_optimizer("nlopt:NLOPT_LD_CCSAQ"));
  for (const char* name : {"LD_TNEWTON_PRECOND_RESTART", "LD_VAR2", "LN_SBPLX", "LN_NELDERMEAD", "LN_BOBYQA"})
    EXPECT_NO_THROW(optimizers::make_optimizer(std::string("nlopt:") + name)) << name;
  // An unknown name once went through nlopt_algorithm_from_string's out-of-enum -1 (UBSan,
  // found by fuzz_experiment_spec with "nlopt:LD_Mge").
  EXPECT_NE(error_of([] { optimizers::make_optimizer("nlopt:LD_Mge"); }).find("unknown NLopt algorithm 'LD_Mge'"), std::string::npos);
  const std::string unknown = error_of([] { optimizers::make_optimizer("nlopt:LD_NEWTON"); });
  EXPECT_NE(unknown.find("LD_NEWTON"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("LD_LBFGS"), std::string::npos) << unknown;  // lists valid ones
  EXPECT_NE(unknown.find("LN_SBPLX"), std::string::npos) << unknown;
  EXPECT_NE(error_of([] { optimizers::make_optimizer("nlopt:"); }).find("LD_LBFGS"), std::string::npos);
  EXPECT_NE(error_of([] { optimizers::make_optimizer("nlopt:GD_STOGO"); }).find("not compiled"), std::string::npos);
}

TEST(Nlopt, RegistryKnowsTheOptimizersOfThisFolder) {
  for (const char* name : {"paper-cg", "laplace", "smart-laplace", "nlopt:LD_LBFGS"}) {
    EXPECT_TRUE(optimizers::has_optimizer(name)) << name;
    EXPECT_EQ(optimizers::make_optimizer(name)->name(), name);
  }
  const std::string unknown = error_of([] { optimizers::make_optimizer("laplacian"); });
  EXPECT_NE(unknown.find("nlopt:<ALGORITHM>"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("smart-laplace"), std::string::npos) << unknown;
}

TEST(Nlopt, SettingsAreChecked) {
  const mesh::HexMesh m = perturbed_box(4, 0.3, 1);
  optimizers::ProblemOptions o;
  o.threads = 1;
  auto with = [&](const nlohmann::json& s) {
    optimizers::OptimizerOptions options;
    options.settings = s;
    return error_of([&] { run_optimizer(m, "nlopt:LD_LBFGS", "condition", o, options); });
  };
  EXPECT_NE(with({{"xtol", 1e-6}}).find("unknown setting"), std::string::npos);
  EXPECT_NE(with({{"xtol_rel", -1.0}}).find("xtol_rel"), std::string::npos);
  EXPECT_NE(with({{"vector_storage", 2.5}}).find("vector_storage"), std::string::npos);
  EXPECT_NE(with({{"barrier", "wall"}}).find("barrier"), std::string::npos);
  EXPECT_EQ(with({{"xtol_rel", 1e-8}, {"ftol_rel", 1e-10}, {"max_evaluations", 500}, {"vector_storage", 5}}), "");
}

TEST(Nlopt, DerivativeFreeMethodsOnlyForSmallProblems) {
  const mesh::HexMesh big = perturbed_box(8, 0.3, 1);  // 343 free nodes
  optimizers::ProblemOptions o;
  o.cull = false;
  for (const char* name : {"nlopt:LN_SBPLX", "nlopt:LN_BOBYQA", "nlopt:LD_SLSQP"}) {
    const std::string error = error_of([&] { run_optimizer(big, name, "condition", o); });
    EXPECT_NE(error.find("1029 variables"), std::string::npos) << name << ": " << error;
    EXPECT_NE(error.find("nlopt:LD_LBFGS"), std::string::npos) << error;
  }
  // Small ones converge back towards the uniform grid.
  const mesh::HexMesh small = perturbed_box(3, 0.35, 2);  // 8 free nodes
  o.floor = 0.0;
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  for (const char* name : {"nlopt:LN_SBPLX", "nlopt:LN_NELDERMEAD", "nlopt:LN_BOBYQA", "nlopt:LN_COBYLA"}) {
    OptimizerRun r = run_optimizer(small, name, "condition", o, options);
    EXPECT_LT(r.summary.final.max_worst_corner, 1.0 + 0.1 * (r.summary.initial.max_worst_corner - 1.0))
        << name << ": " << optimizers::to_string(r.summary.status) << " " << r.summary.reason;
    EXPECT_TRUE(std::isnan(r.summary.trace.back().max_gradient)) << name;
  }
}

// The number of evaluations at tangled points, from the summary's reason.
long barrier_hits(const std::string& reason) {
  const auto at = reason.find(" evaluations at tangled points");
  if (at == std::string::npos) return -1;
  const auto start = reason.rfind(' ', at - 1);
  return std::stol(reason.substr(start + 1, at - start - 1));
}

// Amplitude 0.45 gives near-degenerate hexes (worst corner condition over 200); first steps of
// one and three typical edges make the line searches meet tangled trial points, which NLopt
// must back off from (the default first step of 0.1 edges meets none here).
TEST(Nlopt, BarrierKeepsLbfgsConverging) {
  const mesh::HexMesh uniform = mesh::structured_box(8, 8, 8);
  const mesh::HexMesh m = perturbed_box(8, 0.45, 3);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  for (const char* barrier : {"value", "restart"})
    for (double initial_step : {1.0, 3.0}) {
      optimizers::OptimizerOptions options;
      options.stop_at_target = false;
      options.settings = {{"barrier", barrier}, {"initial_step", initial_step}};
      OptimizerRun r = run_optimizer(m, "nlopt:LD_LBFGS", "condition", o, options);
      const std::string what = std::string(barrier) + " " + std::to_string(initial_step) + ": " +
                               optimizers::to_string(r.summary.status) + " " + r.summary.reason;
      EXPECT_GT(barrier_hits(r.summary.reason), 0) << what;
      EXPECT_EQ(r.summary.status, Status::kConverged) << what;
      EXPECT_LT(largest_offset(r.problem->points_at(r.x.data()), uniform.points), 1e-3 / 8) << what;
      EXPECT_EQ(r.summary.final.tangled, 0);
      // The result is the best point seen: no recorded iterate is better.
      for (const auto& row : r.summary.trace) EXPECT_GE(row.objective, r.summary.final_objective) << what;
      EXPECT_EQ(r.summary.trace.back().objective, r.summary.final_objective) << what;
    }
}

TEST(Nlopt, StopsAtTheTarget) {
  const mesh::HexMesh m = perturbed_box(8, 0.35, 4);
  optimizers::ProblemOptions o;
  o.p = 1.6;
  o.threads = 1;
  for (const char* name : {"nlopt:LD_LBFGS", "nlopt:LD_MMA", "nlopt:LD_CCSAQ", "nlopt:LD_VAR2",
                           "nlopt:LD_TNEWTON_PRECOND_RESTART"}) {
    OptimizerRun r = run_optimizer(m, name, "condition", o);
    EXPECT_EQ(r.summary.status, Status::kTargetReached) << name << ": " << r.summary.reason;
    EXPECT_LT(r.summary.final.max_condition, 1.6) << name;
    // The trace's rows come from the objective's fused statistics, the final figure from the
    // one assessment of the result: two computations of the same point, equal but for rounding.
    EXPECT_NEAR(r.summary.trace.back().max_condition, r.summary.final.max_condition, 1e-12 * r.summary.final.max_condition)
        << name;
    EXPECT_GT(r.summary.trace.size(), 2u) << name;
  }
}

}  // namespace
}  // namespace hexshape::testing
