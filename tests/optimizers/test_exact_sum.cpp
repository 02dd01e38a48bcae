// ExactSum (optimizers/exact_sum.hpp): the total of doubles rounded once, whatever the order of
// the terms or how they are split among accumulators (processes) whose words are added.
#include "optimizers/exact_sum.hpp"
#include "optimizers/objective.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace hexshape::testing {
namespace {

using optimizers::ExactSum;

double total(const std::vector<double>& terms) {
  ExactSum s;
  for (double x : terms) s.add(x);
  return s.value();
}

TEST(ExactSum, IsExactWhereFloatingPointLosesEverything) {
  EXPECT_EQ(total({1e16, 1.0, -1e16}), 1.0);
  EXPECT_EQ(total({1e308, 1e308, -1e308}), 1e308);  // no overflow in between
  EXPECT_EQ(total({0.1, 0.2, -0.3}), std::ldexp(1.0, -55));  // the three doubles' exact sum
  EXPECT_EQ(total({std::ldexp(1.0, -1074), std::ldexp(1.0, -1074)}), std::ldexp(1.0, -1073));  // subnormals
  EXPECT_EQ(total({-3.5, 1.25}), -2.25);
  EXPECT_EQ(total({}), 0.0);
  EXPECT_EQ(total({2.0, -2.0}), 0.0);
  // Ten times 0.1: the exact sum of the ten doubles, rounded once, is 1 (the loop gives 0.9999999999999999).
  EXPECT_EQ(total(std::vector<double>(10, 0.1)), 1.0);
}

TEST(ExactSum, RoundsTheExactTotalToNearest) {
  // 1 + 2^-53 + 2^-60: above the half-way point between 1 and its successor, so it rounds up.
  EXPECT_EQ(total({1.0, std::ldexp(1.0, -53), std::ldexp(1.0, -60)}), 1.0 + std::ldexp(1.0, -52));
  // 1 + 2^-54: below the half-way point: 1.
  EXPECT_EQ(total({1.0, std::ldexp(1.0, -54)}), 1.0);
  // Against long double on random sums that long double holds exactly (terms of a few magnitudes).
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> mantissa(-(1 << 20), 1 << 20);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<double> terms;
    long double reference = 0.0L;
    for (int i = 0; i < 50; ++i) {
      const double x = std::ldexp(static_cast<double>(mantissa(rng)), -(trial % 30));
      terms.push_back(x);
      reference += x;
    }
    EXPECT_EQ(total(terms), static_cast<double>(reference));
  }
}

TEST(ExactSum, GivesTheSameBitsInAnyOrderAndAnySplit) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<double> terms(5000);
  for (double& x : terms) x = normal(rng) * std::exp(10.0 * normal(rng));
  const double reference = total(terms);
  double naive_min = std::numeric_limits<double>::infinity(), naive_max = -naive_min;
  for (int shuffle = 0; shuffle < 20; ++shuffle) {
    std::shuffle(terms.begin(), terms.end(), rng);
    EXPECT_EQ(total(terms), reference);
    double naive = 0.0;
    for (double x : terms) naive += x;
    naive_min = std::min(naive_min, naive);
    naive_max = std::max(naive_max, naive);
    // Three "processes": their words added, as Reduction::sum_words does.
    ExactSum parts[3];
    for (std::size_t i = 0; i < terms.size(); ++i) parts[(i * 7 + shuffle) % 3].add(terms[i]);
    std::int64_t words[3][ExactSum::kWords];
    for (int p = 0; p < 3; ++p) parts[p].words(words[p]);
    for (int k = 0; k < ExactSum::kWords; ++k) words[0][k] += words[1][k] + words[2][k];
    EXPECT_EQ(ExactSum::value_of(words[0]), reference);
  }
  EXPECT_LT(naive_min, naive_max) << "the test's terms should make the plain sum depend on the order";
}

TEST(ExactSum, InfinitiesAndNansAsInFloatingPoint) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(total({1.0, inf}), inf);
  EXPECT_EQ(total({1.0, -inf}), -inf);
  EXPECT_TRUE(std::isnan(total({inf, -inf})));
  EXPECT_TRUE(std::isnan(total({1.0, std::nan("")})));
}

TEST(ExactSum, TheDotProductsOfOneProcess) {
  Eigen::VectorXd a(4), b(4);
  a << 1e16, 1.0, -1e16, 3.0;
  b << 1.0, 1.0, 1.0, 0.5;
  EXPECT_EQ(optimizers::Reduction::local().dot(a, b), 2.5);
  // Long vectors take the binned path: the same integer as term by term, in any order.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const int n = 20000;
  Eigen::VectorXd x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = normal(rng) * std::exp(20.0 * normal(rng));
    y[i] = normal(rng);
  }
  x[7] = std::ldexp(1.0, -1070);  // a product in the subnormals
  y[7] = std::ldexp(1.0, -3);
  ExactSum one_by_one;
  for (int i = 0; i < n; ++i) one_by_one.add(x[i] * y[i]);
  const double reference = one_by_one.value();
  EXPECT_EQ(optimizers::Reduction::local().dot(x, y), reference);
  ExactSum binned;
  binned.add_products(x.data(), y.data(), n);
  EXPECT_EQ(binned.value(), reference);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  Eigen::VectorXd xs(n), ys(n);
  for (int i = 0; i < n; ++i) {
    xs[i] = x[order[i]];
    ys[i] = y[order[i]];
  }
  EXPECT_EQ(optimizers::Reduction::local().dot(xs, ys), reference);
  x[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(optimizers::Reduction::local().dot(x, y), y[3] > 0 ? x[3] : -x[3]);
}

}  // namespace
}  // namespace hexshape::testing
