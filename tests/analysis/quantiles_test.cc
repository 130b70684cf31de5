#include "analysis/stats/quantiles.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace shc::stats {
namespace {

// Hand-computed type-7 values are exact decimals; allow only floating-point round-off.
constexpr double kRoundOff = 1e-12;
// A hand-computed binomial sum quoted to 4 decimals: half a unit of the last digit.
constexpr double kFourDecimals = 5e-5;

TEST(QuantileType7, HandComputed) {
  // x = {1, 2, 3, 4, 10}, h = 4q: q = 0.25 → x₁ = 2; 0.5 → 3; 0.9 → h = 3.6 → 4 + 0.6·6 = 7.6;
  // 0.95 → 4 + 0.8·6 = 8.8; 0.1 → h = 0.4 → 1.4.
  const std::vector<double> x = {1, 2, 3, 4, 10};
  EXPECT_NEAR(*QuantileType7(x, 0.0), 1.0, kRoundOff);
  EXPECT_NEAR(*QuantileType7(x, 0.1), 1.4, kRoundOff);
  EXPECT_NEAR(*QuantileType7(x, 0.25), 2.0, kRoundOff);
  EXPECT_NEAR(*QuantileType7(x, 0.5), 3.0, kRoundOff);
  EXPECT_NEAR(*QuantileType7(x, 0.9), 7.6, kRoundOff);
  EXPECT_NEAR(*QuantileType7(x, 0.95), 8.8, kRoundOff);
  EXPECT_NEAR(*QuantileType7(x, 1.0), 10.0, kRoundOff);
  // Even N: the median is the mean of the two middle values.
  const std::vector<double> y = {0.5, 1.5, 2.5, 7.0};
  EXPECT_NEAR(*QuantileType7(y, 0.5), 2.0, kRoundOff);
  const std::vector<double> single = {42.0};
  EXPECT_EQ(*QuantileType7(single, 0.7), 42.0);
  EXPECT_FALSE(QuantileType7(std::vector<double>{}, 0.5).has_value());
}

TEST(QuantileType7, RejectsBadInput) {
  const std::vector<double> unsorted = {3, 1, 2};
  EXPECT_THROW(QuantileType7(unsorted, 0.5), std::logic_error);
  EXPECT_THROW(QuantileType7(SortedCopy(unsorted), 1.5), std::logic_error);
  EXPECT_THROW(OrderStatistic(SortedCopy(unsorted), 0), std::logic_error);
  EXPECT_EQ(OrderStatistic(SortedCopy(unsorted), 3), 3.0);
}

TEST(Wilks, SampleSizes) {
  EXPECT_EQ(WilksSampleSize(0.95, 0.95, WilksBound::kOneSidedUpper), 59u);
  EXPECT_EQ(WilksSampleSize(0.95, 0.95, WilksBound::kTwoSided), 93u);
  // Higher orders (tables in Wilks 1941 / nuclear-safety BEPU practice): one-sided 93, 124;
  // two-sided second order 153.
  EXPECT_EQ(WilksSampleSize(0.95, 0.95, WilksBound::kOneSidedUpper, 2), 93u);
  EXPECT_EQ(WilksSampleSize(0.95, 0.95, WilksBound::kOneSidedUpper, 3), 124u);
  EXPECT_EQ(WilksSampleSize(0.95, 0.95, WilksBound::kTwoSided, 2), 153u);
  // 99 %/95 %: ln 0.05 / ln 0.99 = 298.07 → 299 (the same arithmetic as the zero-failure rule).
  EXPECT_EQ(WilksSampleSize(0.99, 0.95), 299u);
  // Closed forms: one-sided 1 − γ^N; two-sided 1 − Nγ^(N−1) + (N − 1)γ^N.
  EXPECT_NEAR(WilksConfidence(59, 0.95, 1), 1.0 - std::pow(0.95, 59), kRoundOff);
  EXPECT_NEAR(WilksConfidence(93, 0.95, 2),
              1.0 - 93 * std::pow(0.95, 92) + 92 * std::pow(0.95, 93), kRoundOff);
}

TEST(Wilks, UpperOrderStatistic) {
  EXPECT_FALSE(WilksUpperOrder(58).has_value());
  EXPECT_EQ(*WilksUpperOrder(59), 59u);   // the maximum
  EXPECT_EQ(*WilksUpperOrder(93), 92u);   // the second largest
  EXPECT_EQ(*WilksUpperOrder(124), 122u); // the third largest
  // Property for a large N: r is the smallest order reaching 95 %.
  const std::uint64_t n = 10000;
  const std::uint64_t r = *WilksUpperOrder(n);
  EXPECT_GE(WilksConfidence(n, 0.95, n - r + 1), 0.95);
  EXPECT_LT(WilksConfidence(n, 0.95, n - r + 2), 0.95);
  EXPECT_GT(r, 9500u);  // above the sample 95th percentile, as a conservative bound must be
}

TEST(Wilks, UpperBoundFromSample) {
  std::vector<double> values(100);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>(i + 1);
  const ToleranceBound bound = *WilksUpperBound(values);
  // P(Bin(100, 0.95) ≤ 97) = 0.8817 < 0.95 ≤ P(Bin(100, 0.95) ≤ 98) = 0.9629, so r − 1 = 98.
  EXPECT_EQ(bound.order, 99u);
  EXPECT_EQ(bound.value, 99.0);
  EXPECT_NEAR(bound.confidence, 0.9629, kFourDecimals);
  EXPECT_GE(bound.confidence, 0.95);
}

TEST(Summarize, DistributionOfDelays) {
  std::vector<double> delays;
  for (int i = 60; i >= 1; --i) delays.push_back(0.1 * i);  // descending on purpose
  const DistributionSummary summary = *Summarize(delays);
  EXPECT_EQ(summary.n, 60u);
  EXPECT_NEAR(summary.min, 0.1, kRoundOff);
  EXPECT_NEAR(summary.max, 6.0, kRoundOff);
  EXPECT_NEAR(summary.median, 3.05, kRoundOff);
  EXPECT_NEAR(summary.mean, 3.05, kRoundOff);
  // h = 59·0.95 = 56.05 → x₅₆ + 0.05(x₅₇ − x₅₆) = 5.7 + 0.005.
  EXPECT_NEAR(summary.p95, 5.705, kRoundOff);
  ASSERT_TRUE(summary.upper_95_95.has_value());
  EXPECT_EQ(summary.upper_95_95->order, 60u);
  EXPECT_FALSE(Summarize(std::vector<double>{}).has_value());
  EXPECT_FALSE(Summarize(std::vector<double>(10, 1.0))->upper_95_95.has_value());
}

}  // namespace
}  // namespace shc::stats
