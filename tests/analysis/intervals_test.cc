#include "analysis/stats/intervals.h"

#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/binomial.hpp>
#include <gtest/gtest.h>

namespace shc::stats {
namespace {

// Published values are quoted to 3 or 4 decimals: half a unit of the last quoted digit.
constexpr double kThreeDecimals = 5e-4;
constexpr double kFourDecimals = 5e-5;
// Two evaluations of the same Beta quantile through different Boost entry points agree to
// round-off of the root finder (Boost's default policy is ~ machine precision).
constexpr double kSameQuantile = 1e-12;

TEST(WilsonInterval, PublishedValue950Of1000) {
  const auto wilson = WilsonInterval(MakeProportion(950, 1000));
  ASSERT_TRUE(wilson.has_value());
  EXPECT_NEAR(wilson->lower, 0.935, kThreeDecimals);
  EXPECT_NEAR(wilson->upper, 0.962, kThreeDecimals);
}

TEST(Intervals, PublishedValues1000Of1000) {
  const Proportion all = MakeProportion(1000, 1000);
  EXPECT_NEAR(WilsonInterval(all)->lower, 0.9962, kFourDecimals);
  EXPECT_EQ(WilsonInterval(all)->upper, 1.0);
  EXPECT_NEAR(ClopperPearsonInterval(all)->lower, 0.9963, kFourDecimals);
  EXPECT_EQ(ClopperPearsonInterval(all)->upper, 1.0);
  EXPECT_NEAR(*LowerBound(all, IntervalMethod::kClopperPearson, 0.95), 0.9970, kFourDecimals);
  // Closed forms for k = n: two-sided lower (α/2)^(1/n), one-sided α^(1/n).
  EXPECT_NEAR(ClopperPearsonInterval(all)->lower, std::pow(0.025, 1e-3), kSameQuantile);
  EXPECT_NEAR(*LowerBound(all, IntervalMethod::kClopperPearson), std::pow(0.05, 1e-3),
              kSameQuantile);
}

TEST(ClopperPearson, ZeroOf299IsBelowOnePercent) {
  const Proportion none = MakeProportion(0, 299);
  const double upper = *UpperBound(none, IntervalMethod::kClopperPearson, 0.95);
  EXPECT_LT(upper, 0.01);
  EXPECT_NEAR(upper, 1.0 - std::pow(0.05, 1.0 / 299.0), kSameQuantile);
  EXPECT_EQ(ClopperPearsonInterval(none)->lower, 0.0);
  EXPECT_NEAR(*ZeroFailureUpperBound(299), upper, kSameQuantile);
}

TEST(ClopperPearson, EqualsBoostBinomialBounds) {
  using Binomial = boost::math::binomial_distribution<double>;
  const struct {
    std::uint64_t k, n;
  } cases[] = {{1, 10}, {5, 10}, {9, 10}, {950, 1000}, {3, 10000}, {9990, 10000}, {0, 50},
               {50, 50}};
  for (const double confidence : {0.90, 0.95, 0.99}) {
    const double alpha = 1.0 - confidence;
    for (const auto& c : cases) {
      SCOPED_TRACE(::testing::Message() << c.k << "/" << c.n << " at " << confidence);
      const Proportion proportion = MakeProportion(c.k, c.n);
      const double n = static_cast<double>(c.n);
      const double k = static_cast<double>(c.k);
      const Interval two_sided = *ClopperPearsonInterval(proportion, confidence);
      EXPECT_NEAR(two_sided.lower, Binomial::find_lower_bound_on_p(n, k, alpha / 2), kSameQuantile);
      EXPECT_NEAR(two_sided.upper, Binomial::find_upper_bound_on_p(n, k, alpha / 2), kSameQuantile);
      EXPECT_NEAR(*LowerBound(proportion, IntervalMethod::kClopperPearson, confidence),
                  Binomial::find_lower_bound_on_p(n, k, alpha), kSameQuantile);
      EXPECT_NEAR(*UpperBound(proportion, IntervalMethod::kClopperPearson, confidence),
                  Binomial::find_upper_bound_on_p(n, k, alpha), kSameQuantile);
    }
  }
}

TEST(Intervals, NestingAndContainment) {
  // Property: every interval contains p̂, lies in [0, 1], Clopper–Pearson contains Jeffreys
  // (CP is the conservative one) and a one-sided bound is tighter than the two-sided one.
  for (std::uint64_t k = 0; k <= 40; ++k) {
    const Proportion proportion = MakeProportion(k, 40);
    const double p = *proportion.p();
    for (const IntervalMethod method :
         {IntervalMethod::kWilson, IntervalMethod::kClopperPearson, IntervalMethod::kJeffreys}) {
      SCOPED_TRACE(::testing::Message() << ToString(method) << " k = " << k);
      const Interval interval = *TwoSidedInterval(proportion, method);
      EXPECT_LE(0.0, interval.lower);
      EXPECT_LE(interval.lower, p);
      EXPECT_LE(p, interval.upper);
      EXPECT_LE(interval.upper, 1.0);
      EXPECT_GE(*LowerBound(proportion, method), interval.lower);
      EXPECT_LE(*UpperBound(proportion, method), interval.upper);
    }
    const Interval cp = *ClopperPearsonInterval(proportion);
    const Interval jeffreys = *JeffreysInterval(proportion);
    EXPECT_LE(cp.lower, jeffreys.lower);
    EXPECT_GE(cp.upper, jeffreys.upper);
  }
}

TEST(Jeffreys, HandComputedEdgeConventions) {
  // k = 0: lower is 0 by convention; upper is the Beta(1/2, n + 1/2) quantile at 1 − α/2.
  const Interval none = *JeffreysInterval(MakeProportion(0, 20));
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_GT(none.upper, 0.0);
  const Interval all = *JeffreysInterval(MakeProportion(20, 20));
  EXPECT_EQ(all.upper, 1.0);
  // Symmetry: the interval for k is the mirror of the one for n − k.
  const Interval three = *JeffreysInterval(MakeProportion(3, 20));
  const Interval seventeen = *JeffreysInterval(MakeProportion(17, 20));
  EXPECT_NEAR(three.lower, 1.0 - seventeen.upper, kSameQuantile);
  EXPECT_NEAR(three.upper, 1.0 - seventeen.lower, kSameQuantile);
}

TEST(ZeroFailure, RunsNeeded) {
  EXPECT_EQ(ZeroFailureRunsNeeded(1e-2), 299u);
  EXPECT_EQ(ZeroFailureRunsNeeded(1e-3), 2995u);
  EXPECT_EQ(ZeroFailureRunsNeeded(1e-4), 29956u);
  // The bound at exactly that many runs reaches the target, one fewer does not.
  for (const double p : {1e-2, 1e-3, 1e-4}) {
    const std::uint64_t n = ZeroFailureRunsNeeded(p);
    EXPECT_LE(*ZeroFailureUpperBound(n), p);
    EXPECT_GT(*ZeroFailureUpperBound(n - 1), p);
  }
}

TEST(Proportion, NotMeasuredIsNotZero) {
  const Proportion empty = MakeProportion(0, 0);
  EXPECT_FALSE(empty.measured());
  EXPECT_FALSE(empty.p().has_value());
  EXPECT_FALSE(WilsonInterval(empty).has_value());
  EXPECT_FALSE(ClopperPearsonInterval(empty).has_value());
  EXPECT_FALSE(UpperBound(empty, IntervalMethod::kJeffreys).has_value());
  EXPECT_FALSE(ZeroFailureUpperBound(0).has_value());
  const ProportionEstimate estimate = Estimate(0, 0);
  EXPECT_FALSE(estimate.p || estimate.wilson || estimate.clopper_pearson);
  const ProportionEstimate measured = Estimate(950, 1000);
  EXPECT_DOUBLE_EQ(*measured.p, 0.95);
  EXPECT_TRUE(measured.wilson && measured.clopper_pearson);
}

TEST(Proportion, ProgrammerErrorsThrow) {
  EXPECT_THROW(MakeProportion(3, 2), std::logic_error);
  EXPECT_THROW(WilsonInterval(MakeProportion(1, 2), 1.0), std::logic_error);
  EXPECT_THROW(ZeroFailureRunsNeeded(0.0), std::logic_error);
}

}  // namespace
}  // namespace shc::stats
