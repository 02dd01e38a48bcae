// worst-cg's line search, the feasible Armijo search with a model step (line_search.hpp,
// LineSearchOptions::model_step; worst-cg's setting line_search "model", its default "auto" with a fixed boundary): the step
// goes to the minimizer of the quadratic through F(0), F'(0) and a value-only trial and is
// evaluated with its gradient, so an iteration costs one F and one F + gradient where the paper's
// search doubles an accepted first trial (two or more F, then F + gradient); a tangled trial is
// never accepted; worst-cg with it needs fewer evaluations per iteration than with the paper's
// search and gives the same bits for any thread count.
#include "optimizer_test_util.hpp"

#include "optimizers/line_search.hpp"
#include "optimizers/minimizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace hexshape {
namespace {

using optimizers::LineSearchOptions;
using optimizers::LineSearchResult;
using optimizers::LineSearchWorkspace;

constexpr double kInf = std::numeric_limits<double>::infinity();

// F(x) = (x - 1)^2 along d = 1 from 0 (F = 1, slope -2), +infinity from `wall` on (a tangled
// element), counting its value-only and value + gradient calls.
class WalledParabola : public optimizers::Objective {
 public:
  explicit WalledParabola(double wall = kInf, double centre = 1.0) : wall_(wall), centre_(centre) {}
  int num_variables() const override { return 1; }
  double value(const double* x) override {
    ++values;
    return f(x[0]);
  }
  double value_and_gradient(const double* x, double* g) override {
    ++gradients;
    g[0] = 2.0 * (x[0] - centre_);
    return f(x[0]);
  }
  long values = 0, gradients = 0;

 private:
  double f(double x) const { return x >= wall_ ? kInf : (x - centre_) * (x - centre_); }
  double wall_, centre_;
};

LineSearchOptions model_options() {
  LineSearchOptions o;
  o.model_step = true;
  return o;
}

LineSearchResult search(optimizers::LineSearch& s, optimizers::Objective& f, double centre, double first,
                        LineSearchWorkspace& work) {
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(1), g = Eigen::VectorXd::Constant(1, -2.0 * centre),
                        d = Eigen::VectorXd::Constant(1, 1.0);
  return s.search(f, x, centre * centre, g, d, first, work, {});
}

TEST(ModelStep, TakesTheQuadraticsMinimizerWithItsGradient) {
  // F is a parabola, so the model is exact: from any finite first trial the step is 1 at once.
  for (double first : {0.3, 0.8, 1.7, 4.0}) {
    SCOPED_TRACE(first);
    WalledParabola f;
    const auto s = optimizers::make_line_search(model_options());
    LineSearchWorkspace work;
    s->reserve(work, 1);
    const LineSearchResult r = search(*s, f, 1.0, first, work);
    EXPECT_NEAR(r.alpha, 1.0, 1e-12);
    EXPECT_NEAR(r.value, 0.0, 1e-24);
    EXPECT_TRUE(r.has_gradient);
    EXPECT_EQ(r.trials, 2);
    EXPECT_EQ(f.values, 1);
    EXPECT_EQ(f.gradients, 1);
    EXPECT_DOUBLE_EQ(work.trial[0], r.alpha);
    EXPECT_NEAR(work.trial_gradient[0], 0.0, 1e-12);
  }
  // A first trial of 0.125: the model's minimizer 1 is beyond 4 a, so one value-only
  // extrapolation to 0.5 first. The paper's search takes five value-only trials here
  // (0.125 doubled to 1, then 2) and the minimizer then one F + gradient.
  WalledParabola f;
  const auto s = optimizers::make_line_search(model_options());
  LineSearchWorkspace work;
  s->reserve(work, 1);
  const LineSearchResult r = search(*s, f, 1.0, 0.125, work);
  EXPECT_NEAR(r.alpha, 1.0, 1e-12);
  EXPECT_EQ(f.values, 2);
  EXPECT_EQ(f.gradients, 1);
  WalledParabola g;
  LineSearchWorkspace paper_work;
  const auto paper = optimizers::make_line_search(LineSearchOptions{});
  paper->reserve(paper_work, 1);
  EXPECT_EQ(search(*paper, g, 1.0, 0.125, paper_work).trials, 5);
}

TEST(ModelStep, ARejectedStepFallsBackAndThePapersSearchFollowsUntilTheModelPredictsAgain) {
  // A wall at 0.6: from 0.5 the model's step 1 is tangled, so 0.5 is accepted (no gradient).
  WalledParabola f(0.6);
  const auto s = optimizers::make_line_search(model_options());
  LineSearchWorkspace work;
  s->reserve(work, 1);
  LineSearchResult r = search(*s, f, 1.0, 0.5, work);
  EXPECT_DOUBLE_EQ(r.alpha, 0.5);
  EXPECT_DOUBLE_EQ(work.trial[0], 0.5);
  EXPECT_FALSE(r.has_gradient);
  EXPECT_EQ(f.values, 1);
  EXPECT_EQ(f.gradients, 1);
  // The next search is the paper's: 0.05 accepted and doubled while F decreases (0.1, 0.2,
  // 0.4; 0.8 is tangled), value only. The model's step from 0.05 (1) is not within a factor 2 of
  // 0.4, so the model stays distrusted.
  r = search(*s, f, 1.0, 0.05, work);
  EXPECT_DOUBLE_EQ(r.alpha, 0.4);
  EXPECT_FALSE(r.has_gradient);
  EXPECT_EQ(r.trials, 5);
  EXPECT_EQ(f.gradients, 1);
  // On a line without the wall, the paper's search from 0.6 takes 1.2 (2.4 is no better), and
  // the model's step from 0.6, 1, lies within a factor 2 of it: trusted again, so the next
  // search is the model's (one F, then F + gradient at 1).
  WalledParabola open;
  r = search(*s, open, 1.0, 0.6, work);
  EXPECT_DOUBLE_EQ(r.alpha, 1.2);
  EXPECT_EQ(r.trials, 3);
  EXPECT_EQ(open.gradients, 0);
  r = search(*s, open, 1.0, 0.6, work);
  EXPECT_NEAR(r.alpha, 1.0, 1e-12);
  EXPECT_TRUE(r.has_gradient);
  EXPECT_EQ(r.trials, 2);
  EXPECT_EQ(open.gradients, 1);
}

TEST(ModelStep, NeverAcceptsATangledOrNonDescentStepOnRandomLines) {
  // Random walls, minimizers and first trials; the same search object throughout, so both of
  // its modes are exercised. Every accepted step is finite, short of the wall, and meets Armijo.
  std::mt19937_64 random(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto s = optimizers::make_line_search(model_options());
  LineSearchWorkspace work;
  s->reserve(work, 1);
  int accepted = 0, with_gradient = 0;
  for (int i = 0; i < 2000; ++i) {
    const double centre = std::exp(4.0 * unit(random) - 2.0);
    const double wall = unit(random) < 0.5 ? kInf : centre * (0.05 + 2.0 * unit(random));
    const double first = centre * std::exp(8.0 * unit(random) - 4.0);
    WalledParabola f(wall, centre);
    const LineSearchResult r = search(*s, f, centre, first, work);
    ASSERT_GE(r.alpha, 0.0);
    if (r.alpha == 0.0) continue;
    ++accepted;
    with_gradient += r.has_gradient;
    ASSERT_LT(r.alpha, wall) << i;
    ASSERT_TRUE(std::isfinite(r.value)) << i;
    ASSERT_LE(r.value, centre * centre + 1e-4 * r.alpha * (-2.0 * centre)) << i;
    ASSERT_DOUBLE_EQ(work.trial[0], r.alpha) << i;
    if (r.has_gradient) {
      ASSERT_DOUBLE_EQ(work.trial_gradient[0], 2.0 * (r.alpha - centre)) << i;
    }
  }
  EXPECT_GT(accepted, 1900);
  EXPECT_GT(with_gradient, 1000);  // most searches end with the model's step and its gradient
}

optimizers::ProblemOptions plain(int threads) {
  optimizers::ProblemOptions o;
  o.cull = false;
  o.floor = 0.0;
  o.threads = threads;
  return o;
}

testing::OptimizerRun converge(const mesh::HexMesh& m, const std::string& line_search, int threads) {
  optimizers::OptimizerOptions options;
  options.max_iterations = 400;
  if (!line_search.empty()) options.settings = {{"line_search", line_search}};
  optimizers::ProblemOptions problem = plain(threads);
  problem.p = 1.0001;
  return testing::run_optimizer(m, "worst-cg", "condition", problem, options);
}

TEST(ModelStep, WorstCgNeedsFewerEvaluationsPerIterationThanWithThePapersSearch) {
  // A perturbed grid run to worst kappa/3 < 1.0001 (the target is met in the first stage):
  // the default (the model step) against the paper's search (29 evaluations in 11 iterations
  // against 48 in 14 when written).
  const mesh::HexMesh m = testing::perturbed_box(10, 0.35, 1);
  const testing::OptimizerRun model = converge(m, "", 1);
  const testing::OptimizerRun paper = converge(m, "paper", 1);
  ASSERT_EQ(model.summary.status, optimizers::Status::kTargetReached) << model.summary.reason;
  ASSERT_EQ(paper.summary.status, optimizers::Status::kTargetReached) << paper.summary.reason;
  const auto per_iteration = [](const optimizers::Summary& s) {
    return static_cast<double>(s.evaluations) / s.iterations;
  };
  EXPECT_LT(per_iteration(model.summary), 3.0) << model.summary.evaluations << " / " << model.summary.iterations;
  EXPECT_GT(per_iteration(paper.summary), 3.0) << paper.summary.evaluations << " / " << paper.summary.iterations;
  EXPECT_LT(model.summary.evaluations, paper.summary.evaluations);
  EXPECT_EQ(model.summary.final.tangled, 0);
}

TEST(ModelStep, WorstCgIsTheSameForAnyThreadCount) {
  const mesh::HexMesh m = testing::perturbed_box(9, 0.4, 5);
  const testing::OptimizerRun one = converge(m, "model", 1);
  const testing::OptimizerRun two = converge(m, "model", 2);
  EXPECT_EQ(one.summary.evaluations, two.summary.evaluations);
  EXPECT_EQ(one.summary.iterations, two.summary.iterations);
  ASSERT_EQ(one.x.size(), two.x.size());
  for (Eigen::Index i = 0; i < one.x.size(); ++i) ASSERT_EQ(one.x[i], two.x[i]) << i;
}

}  // namespace
}  // namespace hexshape
