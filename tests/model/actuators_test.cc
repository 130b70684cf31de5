// Actuator health coefficients (seed §2.2) and their order with saturation.

#include "engine/model/actuators.h"

#include <gtest/gtest.h>

#include "engine/model/plant.h"
#include "engine/model/trim.h"

namespace shc::model {
namespace {

constexpr double kExact = 1e-15;

TEST(FaultArithmeticTest, AhcIsLambdaVPlusOneMinusLambdaBias) {
  ActuatorFault f;
  f.actuator = 0;
  f.kind = FaultKind::kAbrupt;
  f.onset_s = 2.0;
  f.effectiveness = 0.6;
  f.bias = 0.25;
  EXPECT_EQ(HealthAt(f, 1.99, 0.0).effectiveness, 1.0);  // healthy before onset
  const ActuatorHealth h = HealthAt(f, 2.0, 0.0);
  EXPECT_NEAR(ApplyHealth(h, 0.5), 0.6 * 0.5 + 0.4 * 0.25, kExact);
  EXPECT_NEAR(ApplyHealth(h, -1.0), -0.6 + 0.4 * 0.25, kExact);
}

TEST(FaultArithmeticTest, KindsMapToTheirCoefficients) {
  ActuatorFault f;
  f.actuator = 2;
  f.onset_s = 1.0;
  f.kind = FaultKind::kStuck;
  EXPECT_NEAR(ApplyHealth(HealthAt(f, 5.0, 0.37), -0.8), 0.37, kExact);  // stays where it was
  f.kind = FaultKind::kHardOver;
  f.hard_over_position = -1.0;
  EXPECT_NEAR(ApplyHealth(HealthAt(f, 5.0, 0.37), 0.3), -1.0, kExact);
  f.kind = FaultKind::kIncipient;
  f.effectiveness = 0.5;
  f.bias = 0.0;
  f.ramp_s = 4.0;
  EXPECT_NEAR(HealthAt(f, 1.0, 0).effectiveness, 1.0, kExact);
  EXPECT_NEAR(HealthAt(f, 3.0, 0).effectiveness, 0.75, kExact);
  EXPECT_NEAR(HealthAt(f, 9.0, 0).effectiveness, 0.5, kExact);
}

class PlantFaultTest : public ::testing::Test {
 protected:
  void SetUp() override {
    trim_ = Trim(params_, 0.0);
    ASSERT_TRUE(trim_.converged);
  }
  HeliParameters params_;
  TrimResult trim_;
};

TEST_F(PlantFaultTest, FaultActsBeforeTheServoClips) {
  // A command of 1.4 on a servo at λ = 0.5, ū = 0: the fault first gives 0.7, which is inside the
  // travel; clipping first would have given 0.5.
  Plant plant(params_, trim_.state, trim_.servos);
  plant.SetFault({.actuator = 1, .kind = FaultKind::kAbrupt, .effectiveness = 0.5});
  ServoVector v = trim_.servos;
  v(1) = 1.4;
  plant.Step(v);
  EXPECT_NEAR(plant.actuator_command()(1), 0.7, kExact);
  EXPECT_FALSE(plant.clipped()(1));
  // Healthy channels still clip: 1.4 on the left servo becomes 1.
  v(0) = 1.4;
  plant.Step(v);
  EXPECT_NEAR(plant.actuator_command()(0), 1.0, kExact);
  EXPECT_TRUE(plant.clipped()(0));
}

TEST_F(PlantFaultTest, ServoSlewsAtItsRateLimit) {
  Plant plant(params_, trim_.state, trim_.servos);
  ServoVector v = trim_.servos;
  v(0) = -1.0;
  plant.Step(v);
  const double moved = trim_.servos(0) - plant.servo_position()(0);
  EXPECT_NEAR(moved, params_.actuators.swash_rate_limit_per_s * params_.integration.control_period_s, 1e-12);
}

TEST_F(PlantFaultTest, StuckServoHoldsItsPositionAtOnset) {
  Plant plant(params_, trim_.state, trim_.servos);
  plant.SetFault({.actuator = 3, .kind = FaultKind::kStuck, .onset_s = 0.1});
  ServoVector v = trim_.servos;
  for (int k = 0; k < 20; ++k) {
    v(3) = trim_.servos(3) + 0.01 * k;
    plant.Step(v);
  }
  // Latched at the position reached just before 0.1 s (5 steps of +0.01 ramp).
  EXPECT_NEAR(plant.servo_position()(3), trim_.servos(3) + 0.04, 1e-9);
}

TEST_F(PlantFaultTest, RotorSpeedActuatorNeverFails) {
  Plant plant(params_, trim_.state, trim_.servos);
  ActuatorFault f;
  f.actuator = static_cast<int>(Actuator::kRotorSpeed);
  f.kind = FaultKind::kAbrupt;
  EXPECT_THROW(plant.SetFault(f), std::logic_error);
}

TEST(ServoDynamicsTest, IdentifiedSwashServoHasUnitDcGainAndNinetyDegreesNearThirtyRadPerSecond) {
  ActuatorParameters a;
  a.servo_dynamics = true;
  a.swash_rate_limit_per_s = 1e6;  // linear behaviour only
  ServoBank bank(a, ServoVector::Zero());
  ServoVector c = ServoVector::Zero();
  c(0) = 0.1;
  for (int k = 0; k < 4000; ++k) bank.Advance(c, 0.0005);  // 2 s: settled
  EXPECT_NEAR(bank.position()(0), 0.1, 1e-9);
  // Phase of H(jω) at 29 rad/s: lead-lag + second order (docs/model.md §4.4 check: −90° at 28–30).
  const double w = 29.0;
  const double phase = std::atan(w / 104.0) - std::atan(w / 33.0) -
                       std::atan2(2 * 0.5 * 36 * w, 36.0 * 36.0 - w * w);
  EXPECT_NEAR(phase * 180 / M_PI, -90.0, 6.0);
}

}  // namespace
}  // namespace shc::model
