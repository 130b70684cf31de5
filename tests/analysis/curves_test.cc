#include "analysis/stats/curves.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "engine/common/random.h"

namespace shc::stats {
namespace {

// Exact rational results; allow only round-off.
constexpr double kRoundOff = 1e-12;

TEST(ConvergenceCurve, RunningCounts) {
  const std::vector<bool> outcomes = {true, false, true, true, false, true, true, true};
  const std::vector<std::uint64_t> checkpoints = {1, 2, 4, 8};
  const std::vector<ConvergencePoint> curve = ConvergenceCurve(outcomes, checkpoints);
  ASSERT_EQ(curve.size(), 4u);
  EXPECT_EQ(curve[0].proportion.k, 1u);
  EXPECT_EQ(curve[1].proportion.k, 1u);
  EXPECT_EQ(curve[2].proportion.k, 3u);
  EXPECT_EQ(curve[3].proportion.k, 6u);
  EXPECT_NEAR(curve[3].p, 0.75, kRoundOff);
  const Interval wilson = *WilsonInterval(Proportion{6, 8});
  EXPECT_EQ(curve[3].wilson.lower, wilson.lower);
  EXPECT_EQ(curve[3].wilson.upper, wilson.upper);
  const std::vector<std::uint64_t> bad = {2, 2};
  EXPECT_THROW(ConvergenceCurve(outcomes, bad), std::logic_error);
  const std::vector<std::uint64_t> too_far = {9};
  EXPECT_THROW(ConvergenceCurve(outcomes, too_far), std::logic_error);
}

TEST(LogSpacedCheckpoints, IncreasingAndEndsAtTotal) {
  const std::vector<std::uint64_t> checkpoints = LogSpacedCheckpoints(10000, 10, 10);
  ASSERT_FALSE(checkpoints.empty());
  EXPECT_EQ(checkpoints.front(), 10u);
  EXPECT_EQ(checkpoints.back(), 10000u);
  for (std::size_t i = 1; i < checkpoints.size(); ++i) EXPECT_LT(checkpoints[i - 1], checkpoints[i]);
  EXPECT_EQ(checkpoints.size(), 31u);  // 3 decades × 10 + the end point
  EXPECT_EQ(LogSpacedCheckpoints(5, 10, 10), std::vector<std::uint64_t>{5});
  EXPECT_TRUE(LogSpacedCheckpoints(0).empty());
}

TEST(ComputeRoc, HandExample) {
  // Negatives {0.1, 0.4}, positives {0.35, 0.8}: three of four (positive, negative) pairs are
  // ordered correctly, AUC = 3/4.
  const std::vector<double> negatives = {0.4, 0.1};
  const std::vector<double> positives = {0.35, 0.8};
  const RocCurve roc = ComputeRoc(negatives, positives);
  ASSERT_EQ(roc.points.size(), 4u);
  EXPECT_EQ(roc.points[0].threshold, 0.8);
  EXPECT_EQ(roc.points[0].false_positive.k, 0u);
  EXPECT_EQ(roc.points[0].true_positive.k, 1u);
  EXPECT_EQ(roc.points[1].threshold, 0.4);
  EXPECT_EQ(roc.points[1].false_positive.k, 1u);
  EXPECT_EQ(roc.points[2].true_positive.k, 2u);
  EXPECT_EQ(roc.points[3].false_positive.k, 2u);
  EXPECT_EQ(roc.points[3].false_positive.n, 2u);
  EXPECT_NEAR(*roc.auc, 0.75, kRoundOff);
}

TEST(ComputeRoc, AucEqualsMannWhitneyWithTies) {
  // Scores on a coarse grid so that ties occur; fixed seed.
  RandomStream stream(2024, 0, StreamId("roc_test"));
  std::vector<double> negatives(300);
  std::vector<double> positives(200);
  for (double& s : negatives) s = std::floor(stream.Uniform() * 20.0);
  for (double& s : positives) s = std::floor(stream.Uniform() * 20.0 + 5.0);
  double wins = 0.0;
  for (const double p : positives) {
    for (const double n : negatives) wins += p > n ? 1.0 : (p == n ? 0.5 : 0.0);
  }
  const double mann_whitney = wins / (300.0 * 200.0);
  EXPECT_NEAR(*ComputeRoc(negatives, positives).auc, mann_whitney, kRoundOff);
}

TEST(ComputeRoc, EmptyNegativesAreNotMeasured) {
  const std::vector<double> positives = {1.0, 2.0};
  const RocCurve roc = ComputeRoc({}, positives);
  EXPECT_FALSE(roc.auc.has_value());
  ASSERT_EQ(roc.points.size(), 2u);
  EXPECT_FALSE(roc.points[0].false_positive.measured());
}

}  // namespace
}  // namespace shc::stats
