#include "analysis/stats/paired.h"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace shc::stats {
namespace {

// Hand-computed binomial sums are exact dyadic fractions; allow only round-off.
constexpr double kRoundOff = 1e-12;
// The published interval is quoted to 4 decimals.
constexpr double kFourDecimals = 5e-5;

TEST(McNemarExact, HandComputed) {
  // b = 1, c = 9: P(X ≤ 1) for X ~ Bin(10, 1/2) = (1 + 10)/1024, p = 22/1024.
  EXPECT_NEAR(McNemarExact(PairedTable{40, 1, 9, 50}).p_value, 22.0 / 1024.0, kRoundOff);
  // b = 0, c = 6: p = 2/64.
  EXPECT_NEAR(McNemarExact(PairedTable{10, 0, 6, 3}).p_value, 2.0 / 64.0, kRoundOff);
  // b = 3, c = 0: p = 2/8.
  EXPECT_NEAR(McNemarExact(PairedTable{0, 3, 0, 0}).p_value, 0.25, kRoundOff);
  // b = 2, c = 5: P(X ≤ 2) for Bin(7, 1/2) = (1 + 7 + 21)/128, p = 58/128.
  EXPECT_NEAR(McNemarExact(PairedTable{0, 2, 5, 0}).p_value, 58.0 / 128.0, kRoundOff);
  // Balanced discordance and no discordance: p = 1.
  EXPECT_EQ(McNemarExact(PairedTable{5, 4, 4, 5}).p_value, 1.0);
  EXPECT_EQ(McNemarExact(PairedTable{5, 0, 0, 5}).p_value, 1.0);
}

TEST(TabulatePairs, CountsCells) {
  const std::vector<bool> first = {true, true, false, false, true};
  const std::vector<bool> second = {true, false, true, false, false};
  const PairedTable table = TabulatePairs(first, second);
  EXPECT_EQ(table.both, 1u);
  EXPECT_EQ(table.only_first, 2u);
  EXPECT_EQ(table.only_second, 1u);
  EXPECT_EQ(table.neither, 1u);
  EXPECT_EQ(table.first().k, 3u);
  EXPECT_EQ(table.second().k, 2u);
  EXPECT_THROW(TabulatePairs(first, std::vector<bool>(3)), std::logic_error);
}

TEST(NewcombePairedDifference, PublishedExample) {
  // Cavo et al. (2012) complete response before/after consolidation, as worked in Fagerland,
  // Lydersen & Laake, "Statistical Analysis of Contingency Tables" (2017), ch. 8: the table
  // [[59, 6], [16, 80]] gives −0.0621 (95 % CI −0.1186 to −0.0046) by Newcombe's method.
  const PairedDifference difference = *NewcombePairedDifference(PairedTable{59, 6, 16, 80});
  EXPECT_NEAR(difference.estimate, -10.0 / 161.0, kRoundOff);
  EXPECT_NEAR(difference.interval.lower, -0.1186, kFourDecimals);
  EXPECT_NEAR(difference.interval.upper, -0.0046, kFourDecimals);
}

TEST(NewcombePairedDifference, Properties) {
  // Swapping the arms mirrors the interval; it always contains the estimate and stays in [−1, 1].
  const PairedTable tables[] = {{10, 0, 0, 10}, {0, 20, 0, 0}, {3, 7, 1, 9}, {900, 2, 30, 68},
                                {0, 0, 0, 1}};
  for (const PairedTable& t : tables) {
    const PairedDifference forward = *NewcombePairedDifference(t);
    const PairedDifference backward =
        *NewcombePairedDifference(PairedTable{t.both, t.only_second, t.only_first, t.neither});
    EXPECT_NEAR(forward.estimate, -backward.estimate, kRoundOff);
    EXPECT_NEAR(forward.interval.lower, -backward.interval.upper, kRoundOff);
    EXPECT_NEAR(forward.interval.upper, -backward.interval.lower, kRoundOff);
    EXPECT_LE(-1.0, forward.interval.lower);
    EXPECT_LE(forward.interval.lower, forward.estimate);
    EXPECT_LE(forward.estimate, forward.interval.upper);
    EXPECT_LE(forward.interval.upper, 1.0);
  }
  EXPECT_FALSE(NewcombePairedDifference(PairedTable{}).has_value());
}

}  // namespace
}  // namespace shc::stats
