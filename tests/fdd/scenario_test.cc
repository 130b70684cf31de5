// Scenario tests of the FDD (label: scenario), GIVEN/WHEN/THEN:
//  GIVEN hover under the fault-free LQR (fed by the EKF estimate), the trained LNN and the
//        default γ;  WHEN an actuator loses effectiveness;  THEN it is detected, isolated and
//        identified.

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "tests/fdd/fdd_test_support.h"

namespace shc::fdd {
namespace {

// Seed §7.1 / issue 3 acceptance.
constexpr double kMaxAlarmDelay = 0.5;      // s after onset
constexpr double kMaxIsolationDelay = 1.5;  // s after onset
constexpr double kPaperLambdaTolerance = 0.05;
constexpr double kTableLambdaTolerance = 0.1;

FddFlightSpec FaultSpec(int actuator, double lambda, double bias, double onset, double duration) {
  FddFlightSpec spec;
  spec.seed = 71;
  spec.index = static_cast<std::uint64_t>(actuator * 100 + std::lround(lambda * 10));
  spec.duration_s = duration;
  spec.fdd = DefaultDiagnoserOptions(test::DefaultSetup().params);
  spec.fault.actuator = actuator;
  spec.fault.kind = model::FaultKind::kAbrupt;
  spec.fault.onset_s = onset;
  spec.fault.effectiveness = lambda;
  spec.fault.bias = bias;
  return spec;
}

TEST(FddScenarioTest, Paper71LeftServoAtSixtyPercent) {
  // GIVEN the chapter's scenario: left servo λ1 = 0.6 from t = 20 s.
  const FddFlightSpec spec = FaultSpec(0, 0.6, 0.0, 20.0, 40.0);
  // WHEN flown
  const FddFlightResult r = FlyFddFlight(test::DefaultSetup(), spec, test::TrainedLnn().weights);
  std::printf("7.1: alarm +%.3f s, detect +%.3f s, isolated %d at +%.3f s (switches %d), "
              "mean lambda_hat %.4f, final %.4f\n",
              r.t_alarm - 20, r.t_detect - 20, r.isolated_actuator, r.t_isolate - 20,
              r.isolation_switches, r.lambda_hat_mean, r.lambda_hat);
  // THEN
  ASSERT_EQ(r.outcome, FddFlightOutcome::kCompleted);
  ASSERT_TRUE(r.detected);
  EXPECT_GE(r.t_alarm, 20.0);  // no alarm before onset
  EXPECT_LE(r.t_alarm - 20.0, kMaxAlarmDelay);
  EXPECT_EQ(r.isolated_actuator, 0);
  EXPECT_LE(r.t_isolate - 20.0, kMaxIsolationDelay);
  EXPECT_EQ(r.isolation_switches, 0);  // held to the end of the flight
  EXPECT_NEAR(r.lambda_hat_mean, 0.6, kPaperLambdaTolerance);
}

TEST(FddScenarioTest, EveryActuatorAtThreeSeverities) {
  std::printf("actuator lambda | outcome   detect[s] isolate[s] isolated switches | "
              "lambda_hat(5s mean) final\n");
  for (int actuator = 0; actuator < kFailable; ++actuator) {
    for (double lambda : {0.3, 0.5, 0.7}) {
      const FddFlightSpec spec = FaultSpec(actuator, lambda, 0.0, 10.0, 25.0);
      const FddFlightResult r = FlyFddFlight(test::DefaultSetup(), spec, test::TrainedLnn().weights);
      std::printf("%8d %6.1f | %-9s %9.2f %10.2f %8d %8d | %8.3f %8.3f\n", actuator, lambda,
                  ToString(r.outcome), r.t_detect - 10, r.t_isolate - 10, r.isolated_actuator,
                  r.isolation_switches, r.lambda_hat_mean, r.lambda_hat);
      // FDD figures are taken whether or not the airframe later departs (λ = 0.3 on a swash
      // servo may not reach trim); every case here must at least reach the 5 s window.
      EXPECT_GE(r.t_end, r.t_isolate + spec.lambda_mean_window_s) << actuator << " " << lambda;
      EXPECT_TRUE(r.detected) << actuator << " " << lambda;
      EXPECT_EQ(r.isolated_actuator, actuator) << lambda;
      EXPECT_NEAR(r.lambda_hat_mean, lambda, kTableLambdaTolerance) << actuator;
    }
  }
}

TEST(FddScenarioTest, BiasFaultIsDetectedIsolatedAndItsEffectiveRatioIdentified) {
  // GIVEN λ = 0.6 and ū = 0.2 on the back servo: u = 0.6 v + 0.08.
  const FddFlightSpec spec = FaultSpec(2, 0.6, 0.2, 10.0, 25.0);
  std::vector<FddTraceRow> trace;
  const FddFlightResult r = FlyFddFlight(test::DefaultSetup(), spec, test::TrainedLnn().weights, &trace);
  ASSERT_TRUE(r.detected);
  EXPECT_EQ(r.isolated_actuator, 2);
  // In steady hover λ and ū are not separately identifiable: the estimate is the effective
  // ratio Σ u v / Σ v² of actual to commanded position, compared with the same ratio of the
  // true manipulated variable over the estimator's last window.
  double suv = 0, svv = 0;
  for (const FddTraceRow& row : trace) {
    if (row.t <= r.t_end - 5.0) continue;
    suv += row.manipulated(2) * row.command(2);
    svv += row.command(2) * row.command(2);
  }
  const double true_ratio = suv / svv;
  std::printf("bias fault: isolated %d at +%.2f s, effective ratio %.3f (true %.3f), bias "
              "identified %d\n", r.isolated_actuator, r.t_isolate - 10, r.lambda_hat, true_ratio,
              r.bias_identified);
  EXPECT_FALSE(r.bias_identified);
  EXPECT_NEAR(r.lambda_hat, true_ratio, kTableLambdaTolerance);
}

}  // namespace
}  // namespace shc::fdd
