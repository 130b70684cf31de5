// Fault-free statistics over seeded 60 s hover flights (label: statistical):
//  * NEES: the grand mean over 50 flights lies in the two-sided 95 % band of χ²(50·14)/50;
//  * WSSR threshold: calibrated on 50 flights, then no false detection in ≥ 49 of 50 others.

#include <algorithm>
#include <cstdio>
#include <vector>

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include "tests/fdd/fdd_test_support.h"

namespace shc::fdd {
namespace {

constexpr int kFlights = 50;            // issue 3: at least 50 seeds
constexpr double kFlightSeconds = 60.0; // issue 3: of 60 s
// Target false-detection probability per flight for the calibration, and the margin on the
// order statistic: with 50 calibration flights the 0.01 quantile is the sample maximum.
constexpr double kTargetFalseAlarm = 0.01;
constexpr double kThresholdMargin = 1.25;
constexpr int kMinCleanFlights = 49;    // issue 3: no alarm in at least 49 of 50

FddFlightResult FaultFree(std::uint64_t index) {
  const FddFlightSetup& setup = test::DefaultSetup();
  FddFlightSpec spec;
  spec.seed = 2024;
  spec.index = index;
  spec.duration_s = kFlightSeconds;
  spec.fdd = DefaultDiagnoserOptions(setup.params);
  return FlyFddFlight(setup, spec, test::TrainedLnn().weights);
}

TEST(FddStatisticalTest, FaultFreeNeesInChiSquareBandAndCalibratedThreshold) {
  std::vector<double> calibration_maxima;
  double nees_sum = 0.0;
  long nees_count = 0;
  double flight_nees_mean = 0.0;
  for (int i = 0; i < kFlights; ++i) {
    const FddFlightResult r = FaultFree(i);
    ASSERT_EQ(r.outcome, FddFlightOutcome::kCompleted) << i;
    calibration_maxima.push_back(r.max_persistent_wssr);
    nees_sum += r.nees_sum;
    nees_count += r.nees_count;
    flight_nees_mean += r.NeesMean() / kFlights;
  }
  // Each flight's time-averaged NEES has mean n = 14; its spread is smaller than one χ²(14)
  // sample's, so the band of a mean of 50 independent χ²(14) values is a conservative band for
  // the mean of the 50 flight averages.
  const boost::math::chi_squared_distribution<double> chi2(kFlights * kStates);
  const double lower = boost::math::quantile(chi2, 0.025) / kFlights;
  const double upper = boost::math::quantile(chi2, 0.975) / kFlights;
  std::printf("mean NEES %.3f (all samples %.3f), 95%% band [%.3f, %.3f]\n", flight_nees_mean,
              nees_sum / static_cast<double>(nees_count), lower, upper);
  EXPECT_GT(flight_nees_mean, lower);
  EXPECT_LT(flight_nees_mean, upper);

  const double gamma = CalibrateThreshold(calibration_maxima, kTargetFalseAlarm, kThresholdMargin);
  std::sort(calibration_maxima.begin(), calibration_maxima.end());
  std::printf("persistent WSSR maxima: median %.1f, max %.1f; gamma %.1f (default %.1f)\n",
              calibration_maxima[kFlights / 2], calibration_maxima.back(), gamma,
              DetectorOptions{}.threshold);
  // The shipped default threshold is at least the calibrated one.
  EXPECT_GE(DetectorOptions{}.threshold, gamma);

  int clean = 0, raw_exceedances = 0;
  for (int i = 0; i < kFlights; ++i) {
    const FddFlightResult r = FaultFree(1000 + i);  // fresh noise streams
    if (r.max_persistent_wssr <= gamma) ++clean;
    if (r.max_wssr > gamma) ++raw_exceedances;
  }
  std::printf("test flights without detection at gamma: %d/%d (single-sample exceedances in %d)\n",
              clean, kFlights, raw_exceedances);
  EXPECT_GE(clean, kMinCleanFlights);
}

}  // namespace
}  // namespace shc::fdd
