// The beta-mixture confidence sequence (analysis/stats/confidence_sequence.h): its defining
// property checked directly, and its coverage under optional stopping (Bernoulli draws) with the
// fixed-n Wilson interval's coverage under the same stopping rule printed beside it.

#include "analysis/stats/confidence_sequence.h"

#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>

#include "engine/campaign/stopping.h"
#include "engine/common/random.h"

namespace shc::stats {
namespace {

// The bisection stops within kSequenceTolerance of the root; ln M is evaluated there.
constexpr double kRootSlack = 1e-6;

TEST(BetaMixtureSequence, EndsSolveTheMartingaleEquation) {
  const Proportion proportion = MakeProportion(870, 1000);
  const auto cs = BetaMixtureSequence(proportion, 0.95);
  ASSERT_TRUE(cs.has_value());
  const double level = std::log(20.0);
  EXPECT_NEAR(LogMixtureMartingale(proportion, cs->lower), level, kRootSlack);
  EXPECT_NEAR(LogMixtureMartingale(proportion, cs->upper), level, kRootSlack);
  // Inside: below the level; the estimate is inside.
  EXPECT_LT(LogMixtureMartingale(proportion, 0.87), level);
  EXPECT_LT(cs->lower, 0.87);
  EXPECT_GT(cs->upper, 0.87);
}

TEST(BetaMixtureSequence, WiderThanWilsonAndShrinks) {
  for (std::uint64_t n : {100u, 1000u, 10000u}) {
    const Proportion proportion = MakeProportion(n * 9 / 10, n);
    const Interval cs = *BetaMixtureSequence(proportion);
    const Interval wilson = *WilsonInterval(proportion);
    EXPECT_LT(cs.lower, wilson.lower) << n;
    EXPECT_GT(cs.upper, wilson.upper) << n;
  }
  const double w1 = BetaMixtureSequence(MakeProportion(90, 100))->upper - BetaMixtureSequence(MakeProportion(90, 100))->lower;
  const double w2 = BetaMixtureSequence(MakeProportion(9000, 10000))->upper -
                    BetaMixtureSequence(MakeProportion(9000, 10000))->lower;
  EXPECT_LT(w2, w1 / 5.0);  // ~ sqrt(log n / n): a factor ~ 7 over 100×
}

TEST(BetaMixtureSequence, EdgesAndNotMeasured) {
  EXPECT_FALSE(BetaMixtureSequence(MakeProportion(0, 0)).has_value());
  EXPECT_EQ(BetaMixtureSequence(MakeProportion(0, 50))->lower, 0.0);
  EXPECT_EQ(BetaMixtureSequence(MakeProportion(50, 50))->upper, 1.0);
  EXPECT_GT(BetaMixtureSequence(MakeProportion(0, 50))->upper, 0.0);
}

// One optional-stopping experiment: Bernoulli(p) draws in batches, the rule checked after each
// batch on the confidence sequence, stop at the first batch where it holds or at n_max.
struct Coverage {
  double sequence = 0.0;  // share of repetitions whose sequence interval at the stop covers p
  double wilson = 0.0;    // the same for Wilson at the same stop
  double mean_n = 0.0;
};

Coverage UnderStopping(const campaign::StoppingRule& rule, double p, std::uint64_t batch, std::uint64_t n_max,
                       int repetitions, std::uint64_t seed) {
  int covered_sequence = 0, covered_wilson = 0;
  double total_n = 0.0;
  for (int rep = 0; rep < repetitions; ++rep) {
    RandomStream rng(seed, static_cast<std::uint64_t>(rep), StreamId("test.coverage"));
    std::uint64_t k = 0, n = 0;
    Interval cs{};
    while (n < n_max) {
      for (std::uint64_t i = 0; i < batch; ++i, ++n) k += rng.Uniform() < p ? 1 : 0;
      cs = *BetaMixtureSequence(MakeProportion(k, n));
      if (campaign::RuleMet(rule, cs.lower, cs.upper)) break;
    }
    const Interval wilson = *WilsonInterval(MakeProportion(k, n));
    covered_sequence += cs.lower <= p && p <= cs.upper;
    covered_wilson += wilson.lower <= p && p <= wilson.upper;
    total_n += static_cast<double>(n);
  }
  return {covered_sequence / static_cast<double>(repetitions), covered_wilson / static_cast<double>(repetitions),
          total_n / repetitions};
}

campaign::StoppingRule Rule(const char* text) {
  Result<campaign::StoppingRule> rule = campaign::ParseStoppingRule(text, std::vector<std::string>{"shc"}, Diagnostic{});
  EXPECT_TRUE(rule.ok());
  return rule.value();
}

constexpr int kRepetitions = 2000;
// Nominal 95 %; 2000 repetitions put the binomial standard error of a coverage near 0.96 at
// 0.0044, so ≥ 0.95 is asserted on the sequence, whose true coverage is well above 0.95
// (Ville's bound is conservative).
constexpr double kNominal = 0.95;

TEST(BetaMixtureSequence, CoversUnderHalfwidthStopping) {
  const Coverage c = UnderStopping(Rule("halfwidth(P(survive)) <= 0.05"), 0.9, 10, 20000, kRepetitions, 1);
  std::printf("halfwidth <= 0.05, p = 0.9, batches of 10: sequence coverage %.4f, Wilson at the same stop %.4f, "
              "mean n %.0f\n", c.sequence, c.wilson, c.mean_n);
  EXPECT_GE(c.sequence, kNominal);
  RecordProperty("wilson_coverage", std::to_string(c.wilson));
}

// The optional-stopping trap: "stop as soon as the lower bound clears p0" with p = p0 exactly.
// Every stop that the rule makes is a miss for that interval, so coverage measures how often the
// rule fires by chance over up to 5000 looks.
TEST(BetaMixtureSequence, CoversUnderDemonstrationStopping) {
  const Coverage c = UnderStopping(Rule("lower(P(survive)) > 0.9"), 0.9, 10, 5000, kRepetitions, 2);
  std::printf("lower > 0.9, p = 0.9, batches of 10 up to 5000: sequence coverage %.4f, Wilson at the same stop "
              "%.4f, mean n %.0f\n", c.sequence, c.wilson, c.mean_n);
  EXPECT_GE(c.sequence, kNominal);
}

// The same trap with the rule read on Wilson itself (what a fixed-n interval would do):
// coverage collapses well below 95 %, which is why the sequence is used.
TEST(WilsonInterval, FailsUnderItsOwnDemonstrationStopping) {
  int covered = 0;
  for (int rep = 0; rep < kRepetitions; ++rep) {
    RandomStream rng(3, static_cast<std::uint64_t>(rep), StreamId("test.coverage"));
    std::uint64_t k = 0, n = 0;
    Interval wilson{};
    while (n < 5000) {
      for (int i = 0; i < 10; ++i, ++n) k += rng.Uniform() < 0.9 ? 1 : 0;
      wilson = *WilsonInterval(MakeProportion(k, n));
      if (wilson.lower > 0.9) break;
    }
    covered += wilson.lower <= 0.9 && 0.9 <= wilson.upper;
  }
  const double coverage = covered / static_cast<double>(kRepetitions);
  std::printf("Wilson read by its own rule lower > 0.9, p = 0.9: coverage %.4f\n", coverage);
  EXPECT_LT(coverage, kNominal);
}

}  // namespace
}  // namespace shc::stats
