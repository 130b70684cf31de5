#include "engine/fdd/detector.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace shc::fdd {
namespace {

DetectorOptions Options(double threshold, int persistence) {
  DetectorOptions o;
  o.threshold = threshold;
  o.persistence = persistence;
  return o;
}

// A residual whose WSSR (unit variances) is exactly `value`.
State ResidualWithWssr(double value) {
  State r = State::Zero();
  r(3) = std::sqrt(value);
  return r;
}

TEST(WssrTest, IsTheInverseVarianceWeightedSum) {
  State r = State::Zero(), var = State::Ones();
  r(0) = 2.0;
  r(9) = 3.0;
  var(0) = 4.0;
  var(9) = 0.5;
  // 4/4 + 9/0.5 = 19.
  EXPECT_DOUBLE_EQ(Wssr(r, var, 1e-24), 19.0);
}

TEST(WssrDetectorTest, PersistenceRuleSetsAlarmAndDetectionTimes) {
  WssrDetector detector(Options(10.0, 3));
  const std::vector<double> wssr = {1, 12, 1, 11, 13, 15, 2, 20};
  for (std::size_t k = 0; k < wssr.size(); ++k) {
    detector.Step(0.1 * static_cast<double>(k), ResidualWithWssr(wssr[k]), State::Ones());
  }
  EXPECT_TRUE(detector.detected());
  EXPECT_NEAR(detector.first_exceedance_time(), 0.1, 1e-12);  // the single exceedance at k = 1
  EXPECT_NEAR(detector.alarm_time(), 0.3, 1e-12);             // start of the confirmed run
  EXPECT_NEAR(detector.detect_time(), 0.5, 1e-12);            // third consecutive exceedance
  EXPECT_NEAR(detector.max_wssr(), 20.0, 1e-9);
  EXPECT_NEAR(detector.max_persistent_wssr(), 11.0, 1e-9);    // min of {11, 13, 15}
}

TEST(WssrDetectorTest, IsolatedExceedancesDoNotDetect) {
  WssrDetector detector(Options(10.0, 2));
  for (int k = 0; k < 20; ++k) detector.Step(k, ResidualWithWssr(k % 2 == 0 ? 50.0 : 1.0), State::Ones());
  EXPECT_FALSE(detector.detected());
  EXPECT_TRUE(std::isnan(detector.detect_time()));
  EXPECT_FALSE(std::isnan(detector.first_exceedance_time()));
  // Detection at γ happens iff the persistent maximum exceeds γ: here it is 1 < 10.
  EXPECT_NEAR(detector.max_persistent_wssr(), 1.0, 1e-9);
}

TEST(WssrDetectorTest, NonFiniteResidualCountsAsExceedance) {
  WssrDetector detector(Options(10.0, 1));
  State r = State::Zero();
  r(0) = std::nan("");
  detector.Step(0.0, r, State::Ones());
  EXPECT_TRUE(detector.detected());
}

TEST(CalibrateThresholdTest, EmpiricalQuantileTimesMargin) {
  std::vector<double> maxima;
  for (int i = 1; i <= 99; ++i) maxima.push_back(i);
  // ⌈0.9 · 100⌉ = 90th order statistic = 90.
  EXPECT_DOUBLE_EQ(CalibrateThreshold(maxima, 0.1, 1.0), 90.0);
  EXPECT_DOUBLE_EQ(CalibrateThreshold(maxima, 0.1, 1.5), 135.0);
  // A target below 1/(N+1) cannot be resolved by the sample: the largest value is used.
  EXPECT_DOUBLE_EQ(CalibrateThreshold(maxima, 0.001, 1.0), 99.0);
}

}  // namespace
}  // namespace shc::fdd
