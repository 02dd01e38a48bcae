// Progress lines (OptimizerOptions::progress): every registered shape optimizer prints its
// starting point once, as iteration 0, and numbers iterations from the run's start (worst-cg's
// stages continue the count instead of starting again at 0).
#include "tests/optimizers/optimizer_test_util.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace hexshape::testing {
namespace {

std::vector<int> printed_iterations(const std::string& stderr_text) {
  std::vector<int> iterations;
  std::istringstream in(stderr_text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string word;
    int iteration = -1;
    if (words >> word && word == "iteration" && words >> iteration) iterations.push_back(iteration);
  }
  return iterations;
}

TEST(Progress, StartPrintedOnceAndIterationsCountFromTheRunsStart) {
  const mesh::HexMesh m = perturbed_box(6, 0.3, 2);
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = 1;
  const auto optimizers =
      registered_optimizers([](const optimizers::OptimizerInfo&) { return true; }, {{"nlopt:", {"nlopt:LD_LBFGS"}}});
  for (const auto& optimizer : optimizers) {
    optimizers::OptimizerOptions options;
    options.progress = true;
    options.stop_at_target = false;
    options.max_iterations = 8;
    ::testing::internal::CaptureStderr();
    const OptimizerRun r = run_optimizer(m, optimizer, "condition", o, options);
    const std::vector<int> printed = printed_iterations(::testing::internal::GetCapturedStderr());
    ASSERT_FALSE(printed.empty()) << optimizer;
    EXPECT_EQ(std::count(printed.begin(), printed.end(), 0), 1) << optimizer;
    EXPECT_EQ(printed.front(), 0) << optimizer;
    for (std::size_t i = 1; i < printed.size(); ++i) EXPECT_GT(printed[i], printed[i - 1]) << optimizer;
    EXPECT_LE(printed.back(), r.summary.iterations) << optimizer;
  }
}

}  // namespace
}  // namespace hexshape::testing
