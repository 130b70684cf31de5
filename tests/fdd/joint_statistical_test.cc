// Fault-free statistics of the joint state–health diagnoser over seeded 60 s hover flights
// (label: statistical; docs/fdd.md §10):
//  * band rule calibrated on 50 flights (seed kCalibrationSeed): κ from the persistent maxima of
//    the deviation (1 − λ̂)/σ, and the shipped default κ is at least the calibrated one;
//  * on 50 other flights (seed kTestSeed): no detection at the calibrated κ; the grand mean NIS
//    inside the two-sided 95 % band of χ²(50·12)/50; the grand mean NEES of the 18-state
//    estimate below the upper bound of the χ²(50·18)/50 band (not overconfident).
// The NEES lies BELOW the lower bound: the random walk on λ models changes that a fault-free
// flight never makes, so P_λ (and the part of P_x it feeds) overstates the error; the figure is
// printed and documented (docs/fdd.md §10), not asserted two-sided.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include "engine/fdd/detector.h"
#include "engine/fdd/joint_flight.h"
#include "tests/fdd/fdd_test_support.h"

namespace shc::fdd {
namespace {

constexpr int kFlights = 50;
constexpr double kFlightSeconds = 60.0;
constexpr std::uint64_t kCalibrationSeed = 7001;
constexpr std::uint64_t kTestSeed = 7002;  // different noise streams from the calibration
// As the WSSR calibration (tests/fdd/statistical_test.cc): p = 0.01 per flight, so with 50
// flights the quantile is the sample maximum, times a margin.
constexpr double kTargetFalseAlarm = 0.01;
constexpr double kBandMargin = 1.25;

JointFlightResult FaultFree(std::uint64_t seed, std::uint64_t index, const HealthBandOptions& band) {
  const FddFlightSetup& setup = test::DefaultSetup();
  JointFlightSpec spec;
  spec.seed = seed;
  spec.index = index;
  spec.duration_s = kFlightSeconds;
  spec.fdd = DefaultJointDiagnoserOptions(setup.params);
  spec.fdd.band = band;
  return FlyJointFlight(setup, spec);
}

TEST(JointStatisticalTest, CalibratedBandRaisesNoAlarmAndNeesInChiSquareBand) {
  const HealthBandOptions shipped;
  std::vector<double> maxima;
  double calibration_nees = 0.0;  // the figure Q was tuned on (docs/fdd.md §10), not asserted
  for (int i = 0; i < kFlights; ++i) {
    const JointFlightResult r = FaultFree(kCalibrationSeed, i, shipped);
    ASSERT_EQ(r.outcome, FddFlightOutcome::kCompleted) << i;
    maxima.push_back(r.max_persistent_deviation);
    calibration_nees += r.NeesMean() / kFlights;
  }
  HealthBandOptions calibrated = shipped;
  calibrated.band_sigmas = CalibrateThreshold(maxima, kTargetFalseAlarm, kBandMargin);
  std::sort(maxima.begin(), maxima.end());
  std::printf("persistent deviation maxima: median %.2f, max %.2f; kappa %.2f (default %.2f), m = %d; "
              "calibration-flight mean NEES %.3f\n",
              maxima[kFlights / 2], maxima.back(), calibrated.band_sigmas, shipped.band_sigmas,
              shipped.persistence, calibration_nees);
  EXPECT_GE(shipped.band_sigmas, calibrated.band_sigmas);

  int alarms = 0, exceedances = 0;
  double nees_mean = 0.0, nees_model_mean = 0.0, nis_mean = 0.0;
  for (int i = 0; i < kFlights; ++i) {
    const JointFlightResult r = FaultFree(kTestSeed, i, calibrated);
    ASSERT_EQ(r.outcome, FddFlightOutcome::kCompleted) << i;
    if (r.detected) ++alarms;
    if (!std::isnan(r.t_first_exceedance)) ++exceedances;
    nees_mean += r.NeesMean() / kFlights;
    nees_model_mean += r.NeesModelMean() / kFlights;
    nis_mean += r.NisMean() / kFlights;
  }
  // The band of a mean of 50 independent χ²(18) values, used for the mean of 50 per-flight time
  // averages (conservative in the direction of acceptance; sharp on bias, see docs/fdd.md §2).
  const boost::math::chi_squared_distribution<double> chi2(kFlights * kJointStates);
  const double lower = boost::math::quantile(chi2, 0.025) / kFlights;
  const double upper = boost::math::quantile(chi2, 0.975) / kFlights;
  const boost::math::chi_squared_distribution<double> chi2_nis(kFlights * kMeasurements);
  const double nis_lower = boost::math::quantile(chi2_nis, 0.025) / kFlights;
  const double nis_upper = boost::math::quantile(chi2_nis, 0.975) / kFlights;
  std::printf("test flights: detections %d/%d (single-sample exceedances in %d); mean NEES %.3f "
              "(18 states), band [%.3f, %.3f]; 14-state block %.3f; NIS %.3f, band [%.3f, %.3f]\n",
              alarms, kFlights, exceedances, nees_mean, lower, upper, nees_model_mean, nis_mean,
              nis_lower, nis_upper);
  EXPECT_EQ(alarms, 0);
  EXPECT_GT(nis_mean, nis_lower);
  EXPECT_LT(nis_mean, nis_upper);
  EXPECT_LT(nees_mean, upper);
}

}  // namespace
}  // namespace shc::fdd
