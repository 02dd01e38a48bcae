// The minimizer with a distributed objective (objective.hpp: Reduction), without MPI: two threads
// play two processes, each holding half of the variables of a separable, non-quadratic function
// with a feasibility bound, and sum or max their partial values at a barrier. For every direction
// the minimizer distributes and both line searches, the two halves together must end where one
// process holding all variables ends (the same iterations, x to rounding), which fails as soon as
// one dot product, maximum or decision is taken over the local half only.
#include "optimizers/minimizer.hpp"

#include <gtest/gtest.h>

#include <barrier>
#include <cmath>
#include <limits>
#include <thread>

namespace hexshape::optimizers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kHalf = 7;

// Two "processes" reducing at a barrier: each writes its values, both read the combination.
class Exchange {
 public:
  void combine(int rank, double* values, int count, bool take_max) {
    for (int i = 0; i < count; ++i) slot_[rank][i] = values[i];
    barrier_.arrive_and_wait();
    for (int i = 0; i < count; ++i)
      values[i] = take_max ? std::max(slot_[0][i], slot_[1][i]) : slot_[0][i] + slot_[1][i];
    barrier_.arrive_and_wait();
  }
  // The exact sums' words (Reduction::sum_words: at most kMaxExact accumulators).
  void combine_words(int rank, std::int64_t* words, int count) {
    for (int i = 0; i < count; ++i) words_[rank][i] = words[i];
    barrier_.arrive_and_wait();
    for (int i = 0; i < count; ++i) words[i] = words_[0][i] + words_[1][i];
    barrier_.arrive_and_wait();
  }

 private:
  std::barrier<> barrier_{2};
  double slot_[2][16] = {};
  std::int64_t words_[2][Reduction::kMaxExact * ExactSum::kWords] = {};
};

class HalfReduction final : public Reduction {
 public:
  HalfReduction(Exchange& exchange, int rank) : exchange_(exchange), rank_(rank) {}
  void sum(double* values, int count) const override { exchange_.combine(rank_, values, count, false); }
  void max(double* values, int count) const override { exchange_.combine(rank_, values, count, true); }
  void sum_words(std::int64_t* words, int count) const override { exchange_.combine_words(rank_, words, count); }
  bool distributed() const override { return true; }

 private:
  Exchange& exchange_;
  int rank_;
};

// F = sum_i 1 + w_i (x_i - c_i)^2 + (x_i - c_i)^4 / 4 over variables first .. first + count - 1 (the
// partial sum reduced over the holders), w_i = 1 + i/2, c_i = 2.5 - 0.3 i: separable, so the
// halves are coupled through the reductions only. +infinity when some x_i > 3 (a feasibility
// bound the line search must respect).
class Separable : public Objective {
 public:
  Separable(int first, int count, const Reduction& reduce) : first_(first), count_(count), reduce_(reduce) {}
  int num_variables() const override { return count_; }
  double value(const double* x) override { return evaluate(x, nullptr); }
  double value_and_gradient(const double* x, double* g) override { return evaluate(x, g); }
  const Reduction& reduction() const override { return reduce_; }

 private:
  double evaluate(const double* x, double* g) const {
    double f = 0.0;
    for (int j = 0; j < count_; ++j) {
      const int i = first_ + j;
      const double w = 1.0 + 0.5 * i, c = 2.5 - 0.3 * i, e = x[j] - c;
      if (x[j] > 3.0) f = kInf;
      f += 1.0 + w * e * e + 0.25 * e * e * e * e;
      if (g) g[j] = 2.0 * w * e + e * e * e;
    }
    reduce_.sum(&f, 1);
    return f;
  }
  int first_, count_;
  const Reduction& reduce_;
};

struct Run {
  Eigen::VectorXd x;
  MinimizerSummary summary;
};

void expect_same_as_one_process(const MinimizerOptions& options) {
  const Eigen::VectorXd start = Eigen::VectorXd::LinSpaced(2 * kHalf, -1.0, 0.5);
  Separable whole(0, 2 * kHalf, Reduction::local());
  Run one{start, {}};
  Solve(options, whole, one.x, nullptr, &one.summary);

  Exchange exchange;
  const HalfReduction r0(exchange, 0), r1(exchange, 1);
  Separable left(0, kHalf, r0), right(kHalf, kHalf, r1);
  Run a{start.head(kHalf), {}}, b{start.tail(kHalf), {}};
  std::thread other([&] { Solve(options, right, b.x, nullptr, &b.summary); });
  Solve(options, left, a.x, nullptr, &a.summary);
  other.join();

  EXPECT_EQ(one.summary.iterations, 8);
  EXPECT_EQ(a.summary.iterations, one.summary.iterations);
  EXPECT_EQ(b.summary.iterations, one.summary.iterations);
  EXPECT_EQ(a.summary.status, one.summary.status);
  EXPECT_EQ(a.summary.evaluations + a.summary.gradient_evaluations,
            one.summary.evaluations + one.summary.gradient_evaluations);
  EXPECT_NEAR(a.summary.final_value, one.summary.final_value, 1e-12 * std::abs(one.summary.final_value));
  for (int i = 0; i < kHalf; ++i) {
    EXPECT_NEAR(a.x[i], one.x[i], 1e-10) << i;
    EXPECT_NEAR(b.x[i], one.x[kHalf + i], 1e-10) << i;
  }
}

MinimizerOptions configuration(DirectionType direction, LineSearchType search) {
  MinimizerOptions o;
  o.direction.type = direction;
  o.line_search.type = search;
  o.initial_step_length = 6.0;  // long enough that first trials cross the bound x <= 3
  o.max_iterations = 8;  // far from the minimum, where x is determined beyond the rounding of F
  return o;
}

TEST(DistributedMinimizer, PolakRibiereFeasibleArmijoMatchesOneProcess) {
  expect_same_as_one_process(configuration(DirectionType::kPolakRibiere, LineSearchType::kFeasibleArmijo));
}

TEST(DistributedMinimizer, LbfgsFeasibleArmijoWithGradientAtTrialsMatchesOneProcess) {
  MinimizerOptions o = configuration(DirectionType::kLbfgs, LineSearchType::kFeasibleArmijo);
  o.line_search.gradient_at_trials = true;
  o.line_search.max_extrapolations = 0;
  expect_same_as_one_process(o);
}

TEST(DistributedMinimizer, SteepestDescentStrongWolfeMatchesOneProcess) {
  expect_same_as_one_process(configuration(DirectionType::kSteepestDescent, LineSearchType::kStrongWolfe));
}

TEST(DistributedMinimizer, LbfgsStrongWolfeMatchesOneProcess) {
  expect_same_as_one_process(configuration(DirectionType::kLbfgs, LineSearchType::kStrongWolfe));
}

}  // namespace
}  // namespace hexshape::optimizers
