// Table IV's arithmetic on made-up numbers: the log-log least-squares fit recovers an exact power
// law and ignores unusable points; the amplitude with the smallest worst relative deviation wins,
// sizes the paper lacks do not count, ties go to the smaller sum, then the smaller amplitude.
#include "reproductions/table4_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexshape::testing {
namespace {

using reproductions::CullCounts;

TEST(Table4Fit, RecoversAnExactPowerLaw) {
  std::vector<std::pair<double, double>> points;
  for (double n : {708.0, 949.0, 1664.0, 2142.0, 4014.0, 6749.0}) points.emplace_back(n, 0.01 * std::pow(n, 1.2));
  const auto f = reproductions::fit_power_law(points);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.points, 6);
  EXPECT_NEAR(f.a, 1.2, 1e-12);
  EXPECT_NEAR(f.c, 0.01, 1e-12);
  // The paper's own extrapolation: 0.01 (10^6)^1.2 s = 44 h.
  EXPECT_NEAR(f.at(1e6) / 3600, 44.0, 0.1);
}

TEST(Table4Fit, LeastSquaresOnLogs) {
  // log T = 0, 1, 1 at log N = 0, 1, 2 (base e): slope 1/2, intercept 2/3 - 1/2 = 1/6.
  const auto f = reproductions::fit_power_law({{1.0, 1.0}, {std::exp(1.0), std::exp(1.0)}, {std::exp(2.0), std::exp(1.0)}});
  ASSERT_TRUE(f.valid);
  EXPECT_NEAR(f.a, 0.5, 1e-12);
  EXPECT_NEAR(f.c, std::exp(1.0 / 6.0), 1e-12);
}

TEST(Table4Fit, UnusablePointsAreLeftOutAndTooFewGiveNoFit) {
  const auto f = reproductions::fit_power_law({{100.0, 2.0}, {0.0, 1.0}, {200.0, 0.0}, {400.0, 8.0}});
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.points, 2);
  EXPECT_NEAR(f.a, 1.0, 1e-12);
  const auto one = reproductions::fit_power_law({{100.0, 2.0}, {100.0, 0.0}});
  EXPECT_FALSE(one.valid);
  EXPECT_TRUE(std::isnan(one.at(1e6)));
  EXPECT_FALSE(reproductions::fit_power_law({{100.0, 2.0}, {100.0, 3.0}}).valid);  // one distinct N
}

TEST(Table4Fit, AmplitudesAreScoredOnBothColumnsOfThePaperSizes) {
  const std::map<int, CullCounts> paper = {{1000, {995, 708}}, {1331, {1318, 949}}};
  const std::map<double, std::map<int, CullCounts>> counts = {
      {0.3, {{1000, {900, 500}}, {1331, {1200, 700}}}},
      {0.35, {{1000, {990, 700}}, {1331, {1320, 960}}, {8000, {1, 1}}}},  // 8000: not in the paper, ignored
      {0.4, {{1000, {995, 690}}, {1331, {1318, 990}}}},
  };
  const auto scores = reproductions::score_amplitudes(counts, paper);
  ASSERT_EQ(scores.size(), 3u);
  EXPECT_EQ(scores[1].kept_error, 5 + 2);
  EXPECT_EQ(scores[1].free_error, 8 + 11);
  EXPECT_DOUBLE_EQ(scores[1].worst_relative, 11.0 / 949);
  EXPECT_EQ(scores[2].kept_error, 0);
  EXPECT_EQ(scores[2].free_error, 18 + 41);
  EXPECT_DOUBLE_EQ(scores[2].worst_relative, 41.0 / 949);
  EXPECT_EQ(reproductions::best_amplitude(scores), 1);
  // The kept column alone would pick 0.4: both columns decide.
  EXPECT_LT(scores[2].kept_error, scores[1].kept_error);
}

TEST(Table4Fit, TheWorstRelativeDeviationDecidesNotTheSumOfCounts) {
  // a = 0.4 has the smaller sum (32 against 51) but misses the small brick by 4.5%; 0.375 is
  // within 0.8% at both sizes.
  const std::map<int, CullCounts> paper = {{1000, {995, 708}}, {8000, {7990, 6749}}};
  const auto scores = reproductions::score_amplitudes(
      {{0.375, {{1000, {995, 708}}, {8000, {7990, 6800}}}}, {0.4, {{1000, {995, 740}}, {8000, {7990, 6749}}}}}, paper);
  EXPECT_LT(scores[1].total(), scores[0].total());
  EXPECT_EQ(reproductions::best_amplitude(scores), 0);
}

TEST(Table4Fit, TiesGoToTheSmallerSumThenTheSmallerAmplitude) {
  const std::map<int, CullCounts> paper = {{1000, {995, 708}}, {1331, {1318, 949}}};
  // Same worst deviation (1/708), sums 1 and 2: the smaller sum wins although its amplitude is larger.
  auto scores = reproductions::score_amplitudes(
      {{0.45, {{1000, {995, 709}}, {1331, {1319, 949}}}}, {0.5, {{1000, {995, 707}}, {1331, {1318, 949}}}}}, paper);
  EXPECT_EQ(reproductions::best_amplitude(scores), 1);
  // Same worst deviation and sum: the smaller amplitude.
  scores = reproductions::score_amplitudes({{0.5, {{1000, {995, 709}}}}, {0.45, {{1000, {995, 707}}}}}, paper);
  EXPECT_EQ(reproductions::best_amplitude(scores), 0);
  EXPECT_DOUBLE_EQ(scores[0].amplitude, 0.45);
  EXPECT_EQ(reproductions::best_amplitude({}), -1);
}

}  // namespace
}  // namespace hexshape::testing
