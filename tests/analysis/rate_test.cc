#include "analysis/stats/rate.h"

#include <cmath>

#include <gtest/gtest.h>

namespace shc::stats {
namespace {

// Tabulated exact Poisson limits are quoted to 3 or 4 decimals: half a unit of the last digit.
constexpr double kThreeDecimals = 5e-4;
constexpr double kFourDecimals = 5e-5;
// Closed forms against the chi-square quantile: root-finder round-off only.
constexpr double kRoundOff = 1e-10;

TEST(GarwoodInterval, TabulatedValues) {
  // Exact 95 % limits for a Poisson count: k = 0 → [0, 3.689]; k = 10 → [4.795, 18.390].
  const Interval zero = *GarwoodInterval(Rate{0, 1.0});
  EXPECT_EQ(zero.lower, 0.0);
  EXPECT_NEAR(zero.upper, 3.6889, kFourDecimals);
  const Interval ten = *GarwoodInterval(Rate{10, 1.0});
  EXPECT_NEAR(ten.lower, 4.795, kThreeDecimals);
  EXPECT_NEAR(ten.upper, 18.390, kThreeDecimals);
  // Scaling by exposure: 10 false alarms in 250 flight hours.
  const Interval per_hour = *GarwoodInterval(Rate{10, 250.0});
  EXPECT_NEAR(per_hour.upper, ten.upper / 250.0, kRoundOff);
}

TEST(RateUpperBound, RuleOfThree) {
  // Zero events in T hours: −ln(0.05)/T = 2.996/T at 95 %, and k = 0 has upper = −ln(α/2) two-sided.
  EXPECT_NEAR(*RateUpperBound(Rate{0, 1000.0}), -std::log(0.05) / 1000.0, kRoundOff);
  EXPECT_NEAR(GarwoodInterval(Rate{0, 1.0})->upper, -std::log(0.025), kRoundOff);
}

TEST(Rate, NotMeasured) {
  const Rate none{0, 0.0};
  EXPECT_FALSE(none.value().has_value());
  EXPECT_FALSE(GarwoodInterval(none).has_value());
  EXPECT_FALSE(RateUpperBound(none).has_value());
  EXPECT_DOUBLE_EQ(*Rate({3, 2.0}).value(), 1.5);
}

}  // namespace
}  // namespace shc::stats
