// Joint state–health EKF oracles (docs/fdd.md §10): the augmented Jacobian against central
// differences, no heap per diagnoser step, the reported λ̂ is the projection onto [0, 1], and seed §7.1's fault
// (left servo λ = 0.6 abrupt at t = 20 s, campaigns/paper-7-1.toml) identified within ±0.05 in
// 3 s of onset, detected after onset and isolated to the left servo.

#include "engine/fdd/joint_ekf.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "engine/fdd/joint_diagnoser.h"
#include "engine/fdd/joint_flight.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"
#include "tests/fdd/fdd_test_support.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/compare.h"

namespace shc::fdd {
namespace {

using shc::test::CompareMatrices;
using shc::test::Tolerance;

constexpr double kJacobianTolerance = 1e-6;  // as the chapter's EKF (tests/fdd/ekf_test.cc)
constexpr double kDifferenceStep = 1e-6;
// Seed §7.1 and the issue-19 acceptance figures.
constexpr double kOnset = 20.0;
constexpr double kFaultEffectiveness = 0.6;
constexpr double kSettleTolerance = 0.05;
constexpr double kSettleDeadline = 3.0;

model::ActuatorFault LeftServoFault(double onset_s) {
  model::ActuatorFault fault;
  fault.actuator = 0;
  fault.kind = model::FaultKind::kAbrupt;
  fault.effectiveness = kFaultEffectiveness;
  fault.onset_s = onset_s;
  return fault;
}

JointState OffTrimJointState(const SimplifiedModel& model) {
  State delta;
  delta << 0.5, -0.3, 0.2, 1.0, -0.6, 0.4, 0.08, -0.05, 0.3, 0.2, -0.15, 0.1, 0.01, -0.008;
  JointState z;
  z << model.trim_state() + delta, 0.7, 0.9, 0.55, 0.8;
  return z;
}

TEST(JointEkfTest, AugmentedJacobianEqualsCentralDifferences) {
  const SimplifiedModel& model = test::DefaultSetup().model;
  const JointState z = OffTrimJointState(model);
  const Input v = model.trim_input() + Input(0.05, -0.04, 0.03, -0.1, 0.2);
  const JointLinearisation lin = JointStepWithJacobian(model, z, v);
  EXPECT_TRUE(CompareMatrices(lin.next, JointStep(model, z, v), 1e-14, Tolerance::kRelative));
  JointMatrix F;
  for (int j = 0; j < kJointStates; ++j) {
    JointState plus = z, minus = z;
    plus(j) += kDifferenceStep;
    minus(j) -= kDifferenceStep;
    F.col(j) = (JointStep(model, plus, v) - JointStep(model, minus, v)) / (2 * kDifferenceStep);
  }
  EXPECT_TRUE(CompareMatrices(lin.F, F, kJacobianTolerance, Tolerance::kRelative));
  // Not vacuous: every effectiveness couples into the dynamics.
  for (int i = 0; i < kFailable; ++i) {
    EXPECT_GT(lin.F.col(kJointEffectiveness.start + i).head<kStates>().cwiseAbs().maxCoeff(), 1e-4) << i;
  }
}

TEST(JointEkfTest, ReportedEffectivenessIsTheProjectionOntoUnitInterval) {
  const FddFlightSetup& setup = test::DefaultSetup();
  JointEkf filter(setup.model, DefaultJointEkfOptions(setup.params));
  // Measurements far from the model's prediction drive the filter's λ out of [0, 1].
  MeasurementVector y = setup.model.trim_state().head<kMeasurements>();
  y(4) += 3.0;
  y(10) += 2.0;
  bool outside = false;
  for (int k = 0; k < 20; ++k) {
    ASSERT_TRUE(filter.Step(setup.model.trim_input(), y).ok) << k;
    const Effectiveness internal = filter.state().segment<kFailable>(kJointEffectiveness.start);
    const Effectiveness expected = internal.cwiseMax(0.0).cwiseMin(1.0);
    EXPECT_TRUE(CompareMatrices(filter.effectiveness(), expected, 0.0)) << k;
    outside = outside || (internal.array() < 0.0).any() || (internal.array() > 1.0).any();
  }
  EXPECT_TRUE(outside);  // the projection was exercised, not vacuous
}

TEST(JointEkfTest, DiagnoserStepsDoNotAllocate) {
  const FddFlightSetup& setup = test::DefaultSetup();
  model::Plant plant(setup.params, setup.trim.state, setup.trim.servos);
  plant.SetFault(LeftServoFault(1.0));
  model::SensorModel sensors(setup.params.sensors, RandomStream(1, 0, StreamId("sensors")));
  JointDiagnoser fdd(setup.model, DefaultJointDiagnoserOptions(setup.params));
  fdd.Reset(setup.model.trim_state());
  bool detected = false;
  {
    shc::test::AllocationCounter counter;
    for (int k = 0; k < 200; ++k) {  // 4 s: the fault is detected inside the counted region
      const Input v = setup.model.trim_input() + setup.gain * (fdd.filter().model_state() - setup.model.trim_state());
      plant.Step(v);
      detected = fdd.Step(plant.time(), v, sensors.Measure(plant.state())).band.detected;
    }
    EXPECT_EQ(counter.count(), 0);
  }
  EXPECT_TRUE(detected);
}

TEST(JointEkfTest, IdentifiesSection71FaultWithinThreeSeconds) {
  const FddFlightSetup& setup = test::DefaultSetup();
  JointFlightSpec spec;
  spec.seed = 71;
  spec.duration_s = kOnset + 10.0;
  spec.fault = LeftServoFault(kOnset);
  spec.fdd = DefaultJointDiagnoserOptions(setup.params);
  spec.settle_tolerance = kSettleTolerance;
  const JointFlightResult r = FlyJointFlight(setup, spec);
  std::printf("§7.1: settled +%.2f s, alarm +%.2f s, detect +%.2f s, isolated %d, lambda_hat %.3f %.3f %.3f %.3f\n",
              r.t_settled - kOnset, r.t_alarm - kOnset, r.t_detect - kOnset, r.isolated_actuator,
              r.lambda_hat(0), r.lambda_hat(1), r.lambda_hat(2), r.lambda_hat(3));
  ASSERT_EQ(r.outcome, FddFlightOutcome::kCompleted);
  ASSERT_FALSE(std::isnan(r.t_settled));
  EXPECT_GT(r.t_settled, kOnset);  // it had to move: settled before onset means the fault went unseen
  EXPECT_LE(r.t_settled - kOnset, kSettleDeadline);
  EXPECT_NEAR(r.lambda_hat(0), kFaultEffectiveness, kSettleTolerance);
  ASSERT_TRUE(r.detected);
  EXPECT_GT(r.t_alarm, kOnset);
  EXPECT_EQ(r.isolated_actuator, 0);
}

}  // namespace
}  // namespace shc::fdd
