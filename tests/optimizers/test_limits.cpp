// The limits every optimizer honours (OptimizerOptions): the time limit (the paper's q) stops a
// run with status time-limit soon after it, the interrupt flag stops it with status interrupted
// at a feasible iterate, and the iteration and evaluation limits.
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>

namespace hexshape::testing {
namespace {

using optimizers::Status;

// Every registered shape optimizer, the NLopt family by two members.
std::vector<std::string> all_optimizers() {
  return registered_optimizers([](const optimizers::OptimizerInfo&) { return true; },
                               {{"nlopt:", {"nlopt:LD_LBFGS", "nlopt:LD_MMA"}}});
}

// A problem none of them finishes quickly: 20^3 perturbed hexes, everything free, no target,
// and Laplace tolerances that are never met.
struct LongRun {
  // Large enough that every optimizer needs several seconds to converge on one thread.
  mesh::HexMesh mesh = perturbed_box(40, 0.35, 5);
  optimizers::ProblemOptions problem() const {
    optimizers::ProblemOptions o;
    o.cull = false;
    o.floor = 0.0;
    o.threads = 1;
    return o;
  }
  optimizers::OptimizerOptions options(const std::string& optimizer) const {
    optimizers::OptimizerOptions options;
    options.stop_at_target = false;
    // Tolerances that are never met, where the optimizer has them.
    if (optimizer == "laplace" || optimizer == "smart-laplace") options.settings = {{"tolerance", 0.0}};
    if (optimizer.rfind("nlopt:", 0) == 0) options.settings = {{"ftol_rel", 0.0}, {"xtol_edge", 0.0}};
    if (optimizer == "worst-cg") options.settings = {{"stage_tolerance", 0.0}, {"stall_iterations", 0}};
    return options;
  }
};

// A limit worth many evaluations on this machine, now: the test is about stopping, and a shared
// machine can make one evaluation take longer than any fixed limit.
double limit_for(const LongRun& run) {
  auto problem = optimizers::make_problem(run.mesh, "condition", run.problem());
  Eigen::VectorXd x = problem->initial_point(), g(x.size());
  const auto start = std::chrono::steady_clock::now();
  problem->value_and_gradient(x.data(), g.data());
  problem->quality(x.data());
  const double once = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return std::max(0.3, 20.0 * once);
}

TEST(Limits, TimeLimitIsHonoured) {
  const LongRun run;
  const double limit = limit_for(run);
  for (const std::string& optimizer : all_optimizers()) {
    optimizers::OptimizerOptions options = run.options(optimizer);
    options.time_limit = limit;
    OptimizerRun r = run_optimizer(run.mesh, optimizer, "condition", run.problem(), options);
    EXPECT_EQ(r.summary.status, Status::kTimeLimit) << optimizer << ": " << r.summary.reason;
    EXPECT_GE(r.summary.wall_seconds, limit) << optimizer;
    // It stops at the first check after the limit: every recorded iteration but the last one
    // ended within the limit (a logical test, not a timing one: the machine is shared).
    const auto& trace = r.summary.trace;
    for (std::size_t i = 0; i + 1 < trace.size(); ++i) EXPECT_LE(trace[i].seconds, limit) << optimizer << " row " << i;
    EXPECT_GT(r.summary.evaluations, 1) << optimizer;
    EXPECT_TRUE(r.problem->feasible(r.x.data())) << optimizer;
  }
  // Derivative-free, on a small problem.
  optimizers::OptimizerOptions options;
  options.stop_at_target = false;
  options.time_limit = limit;
  optimizers::ProblemOptions o = run.problem();
  OptimizerRun r = run_optimizer(perturbed_box(4, 0.35, 5), "nlopt:LN_NELDERMEAD", "condition", o, options);
  EXPECT_EQ(r.summary.status, Status::kTimeLimit) << r.summary.reason;
  EXPECT_LT(r.summary.wall_seconds, limit + 0.7);
}

TEST(Limits, InterruptStopsAtAFeasibleIterate) {
  const LongRun run;
  for (const std::string& optimizer : all_optimizers()) {
    std::atomic<bool> stop{false};
    int records = 0;
    optimizers::OptimizerOptions options = run.options(optimizer);
    options.interrupt = &stop;
    // As a SIGINT handler would, from outside the optimizer's loop: raise the flag at the third
    // recorded iterate.
    options.on_iterate = [&](const double*) {
      if (++records == 3) stop = true;
    };
    OptimizerRun r = run_optimizer(run.mesh, optimizer, "condition", run.problem(), options);
    EXPECT_EQ(r.summary.status, Status::kInterrupted) << optimizer << ": " << r.summary.reason;
    EXPECT_LE(r.summary.iterations, 3) << optimizer;
    EXPECT_TRUE(r.problem->feasible(r.x.data())) << optimizer;
    EXPECT_EQ(r.summary.final.tangled, 0) << optimizer;
    // Stopped after some progress (those that minimize F keep their best point; worst-cg keeps
    // the iterate with the lowest worst element, which may be its start).
    if (optimizers::optimizer_entry(optimizer).value.minimizes_objective) {
      EXPECT_LT(r.summary.final_objective, r.summary.initial_objective) << optimizer;
    }
  }
}

TEST(Limits, IterationAndEvaluationLimits) {
  const LongRun run;
  for (const std::string& optimizer : all_optimizers()) {
    optimizers::OptimizerOptions options = run.options(optimizer);
    options.max_iterations = 4;
    OptimizerRun r = run_optimizer(run.mesh, optimizer, "condition", run.problem(), options);
    if (optimizers::optimizer_entry(optimizer).value.iteration_limit_per_stage) {
      // Each stage stops at the limit; the run goes on to the next stage.
      for (std::size_t i = 1; i < r.summary.trace.size(); ++i)
        EXPECT_EQ(r.summary.trace[i].iteration, static_cast<int>(i)) << optimizer;
      EXPECT_EQ(r.summary.iterations % 4, 0) << optimizer << ": " << r.summary.iterations;
      EXPECT_GT(r.summary.iterations, 4) << optimizer;
      continue;
    }
    EXPECT_EQ(r.summary.status, Status::kIterationLimit) << optimizer << ": " << r.summary.reason;
    EXPECT_EQ(r.summary.iterations, 4) << optimizer;
  }
  for (const char* optimizer : {"paper-cg", "nlopt:LD_LBFGS"}) {
    optimizers::OptimizerOptions options = run.options(optimizer);
    options.max_evaluations = 30;
    OptimizerRun r = run_optimizer(run.mesh, optimizer, "condition", run.problem(), options);
    EXPECT_EQ(r.summary.status, Status::kEvaluationLimit) << optimizer << ": " << r.summary.reason;
    // paper-cg checks between iterations, so a line search may run over.
    EXPECT_LE(r.summary.evaluations, 30 + 60) << optimizer;
  }
  optimizers::OptimizerOptions options = run.options("nlopt:LD_LBFGS");
  options.settings["max_evaluations"] = 20;
  OptimizerRun r = run_optimizer(run.mesh, "nlopt:LD_LBFGS", "condition", run.problem(), options);
  EXPECT_EQ(r.summary.status, Status::kEvaluationLimit) << r.summary.reason;
  EXPECT_LE(r.summary.evaluations, 21);  // and the gradient at the start
}

}  // namespace
}  // namespace hexshape::testing
