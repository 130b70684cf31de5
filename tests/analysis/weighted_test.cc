// Self-normalised importance-sampling estimates (analysis/stats/weighted.h) on an analytic
// indicator with a known probability: x ~ U(0, 1) nominally, event x < 0.01 (p = 0.01). The
// proposal is the defensive mixture q = ½ U(0, 1) + ½ U(0, 0.02) (Hesterberg, "Weighted average
// importance sampling and defensive mixture distributions", Technometrics 37 (1995) 185–194): its
// support covers the nominal one, and half its draws land near the event.

#include "analysis/stats/weighted.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/common/random.h"

namespace shc::stats {
namespace {

constexpr double kP = 0.01, kNear = 0.02;
constexpr int kFlights = 500, kRuns = 2000;

std::vector<WeightedOutcome> Draw(bool importance, std::uint64_t run) {
  RandomStream rng(9, run, StreamId(importance ? "test.is" : "test.mc"));
  std::vector<WeightedOutcome> out;
  for (int i = 0; i < kFlights; ++i) {
    double x = rng.Uniform();
    double w = 1.0;
    if (importance) {
      if (rng.Uniform() < 0.5) x *= kNear;
      w = 1.0 / (0.5 + (x < kNear ? 0.5 / kNear : 0.0));  // p(x)/q(x), p = 1 on [0, 1]
    }
    out.push_back({x < kP, w});
  }
  return out;
}

TEST(SelfNormalisedEstimate, HandComputed) {
  const auto e = SelfNormalisedEstimate({{true, 2.0}, {false, 1.0}, {false, 1.0}});
  ASSERT_TRUE(e.has_value());
  EXPECT_DOUBLE_EQ(e->estimate, 0.5);
  EXPECT_DOUBLE_EQ(e->kish_ess, 16.0 / 6.0);
  EXPECT_DOUBLE_EQ(e->variance, (4.0 * 0.25 + 0.25 + 0.25) / 16.0);
  EXPECT_FALSE(SelfNormalisedEstimate({}).has_value());
  EXPECT_FALSE(SelfNormalisedEstimate({{true, 0.0}}).has_value());
  EXPECT_THROW(SelfNormalisedEstimate({{true, -1.0}}), std::logic_error);
}

TEST(SelfNormalisedEstimate, UnitWeightsGiveWilson) {
  std::vector<WeightedOutcome> v(100);
  for (int i = 0; i < 7; ++i) v[static_cast<std::size_t>(i)].event = true;
  const auto e = SelfNormalisedEstimate(v);
  const auto w = WilsonInterval(MakeProportion(7, 100));
  EXPECT_NEAR(e->effective_trials, 100.0, 1e-9);
  EXPECT_NEAR(e->interval.lower, w->lower, 1e-12);
  EXPECT_NEAR(e->interval.upper, w->upper, 1e-12);
}

// Over 2000 runs of 500 draws: the weighted estimates average to p within 3 standard errors of
// their mean, their intervals cover p in about 95 % of runs, and their variance is below plain
// Monte Carlo's at the same number of draws.
TEST(SelfNormalisedEstimate, UnbiasedCoveringAndBetterThanPlainMonteCarlo) {
  double sum = 0.0, sum2 = 0.0, mc_sum = 0.0, mc_sum2 = 0.0, ess = 0.0;
  int covered = 0, mc_covered = 0;
  for (int run = 0; run < kRuns; ++run) {
    const WeightedEstimate is = *SelfNormalisedEstimate(Draw(true, static_cast<std::uint64_t>(run)));
    const WeightedEstimate mc = *SelfNormalisedEstimate(Draw(false, static_cast<std::uint64_t>(run)));
    sum += is.estimate;
    sum2 += is.estimate * is.estimate;
    mc_sum += mc.estimate;
    mc_sum2 += mc.estimate * mc.estimate;
    ess += is.kish_ess;
    covered += is.interval.lower <= kP && kP <= is.interval.upper;
    mc_covered += mc.interval.lower <= kP && kP <= mc.interval.upper;
  }
  const double mean = sum / kRuns, variance = sum2 / kRuns - mean * mean;
  const double mc_mean = mc_sum / kRuns, mc_variance = mc_sum2 / kRuns - mc_mean * mc_mean;
  std::printf("p = %.3f, n = %d, %d runs: IS mean %.6f var %.3e (mean Kish ESS %.0f, coverage %.4f); plain MC mean "
              "%.6f var %.3e (coverage %.4f); variance ratio %.1f\n", kP, kFlights, kRuns, mean, variance,
              ess / kRuns, covered / double(kRuns), mc_mean, mc_variance, mc_covered / double(kRuns),
              mc_variance / variance);
  EXPECT_NEAR(mean, kP, 3.0 * std::sqrt(variance / kRuns));
  EXPECT_LT(variance, mc_variance);
  // 2000 runs: the coverage's standard error is ~0.005; the interval is approximate (delta method).
  EXPECT_GE(covered / double(kRuns), 0.93);
}

}  // namespace
}  // namespace shc::stats
