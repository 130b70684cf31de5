// Trim: residuals, the trimmed state holds under RK4, published trim properties.

#include "engine/model/trim.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/model/plant.h"

namespace shc::model {
namespace {

// docs/model.md §5.3: "Hover trim residual < 1e-9".
constexpr double kTrimResidual = 1e-9;
// docs/model.md §5.3: "drift < 1e-8 after 1 s".
constexpr double kTrimDrift = 1e-8;
constexpr double kDeg = M_PI / 180.0;

TEST(TrimTest, HoverResidualIsBelowBound) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 0.0);
  ASSERT_TRUE(t.converged);
  EXPECT_LT(t.residual_max, kTrimResidual);
}

TEST(TrimTest, HoverMatchesPublishedProperties) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 0.0);
  ASSERT_TRUE(t.converged);
  // G5: the model trims about 4.9° right side low; b1 only ≈ 0.48°.
  EXPECT_NEAR(t.roll_rad / kDeg, 4.9, 0.1);
  EXPECT_NEAR(t.state(kFlapB) / kDeg, 0.48, 0.03);
  // §5.1: main-rotor torque at hover 6.2–6.5 N m.
  EXPECT_GT(t.outputs.main_rotor_torque_n_m, 6.2);
  EXPECT_LT(t.outputs.main_rotor_torque_n_m, 6.5);
  // Thrust carries the weight plus the fuselage download of R2 (½ρSz·Vi² ≈ 1.8 N) and the bank.
  const double weight = p.body.mass_kg * p.environment.gravity_m_s2;
  EXPECT_GT(t.outputs.thrust_n, weight + 1.0);
  EXPECT_LT(t.outputs.thrust_n, weight + 3.0);
  // §5.1: hover induced velocity 4.17 m/s for ηw = 1; ηw = 0.9 raises it by 1/√0.9 and the
  // extra thrust by √(T/mg).
  const double expected_vi = 4.17 / std::sqrt(p.main_rotor.wake_contraction) *
                             std::sqrt(t.outputs.thrust_n / weight);
  EXPECT_NEAR(t.outputs.induced_velocity_m_s, expected_vi, 0.02);
  // Tail thrust balances the engine torque: Ytr · ltr ≈ −Qe (fin and bank make the rest).
  EXPECT_NEAR(-t.outputs.tail_thrust_n * p.tail_rotor.arm_m, t.outputs.engine_torque_n_m, 0.3);
  // Every nominal trim keeps the servos inside their travel.
  EXPECT_LT(t.servos.cwiseAbs().maxCoeff(), 1.0);
}

TEST(TrimTest, TrimmedHoverHoldsUnderRk4) {
  HeliParameters p;
  p.integration.plant_substeps = 2;  // h = 0.01 s, the source's integration step
  const TrimResult t = Trim(p, 0.0);
  ASSERT_TRUE(t.converged);
  Plant plant(p, t.state, t.servos);
  const int steps = static_cast<int>(std::lround(1.0 / p.integration.control_period_s));
  for (int k = 0; k < steps; ++k) plant.Step(t.servos);
  EXPECT_NEAR(plant.time(), 1.0, 1e-12);
  const double drift = (plant.state() - t.state).cwiseAbs().maxCoeff();
  EXPECT_LT(drift, kTrimDrift) << "state drift after 1 s";
}

TEST(TrimTest, ForwardFlightTrimsAndHolds) {
  const HeliParameters p;
  for (double speed : {5.0, 10.0, 14.5, 20.0}) {
    const TrimResult t = Trim(p, speed);
    ASSERT_TRUE(t.converged) << speed;
    EXPECT_LT(t.residual_max, kTrimResidual) << speed;
    EXPECT_LT(t.pitch_rad, 0.0) << "nose down in forward flight at " << speed;
    Plant plant(p, t.state, t.servos);
    for (int k = 0; k < 50; ++k) plant.Step(t.servos);
    AirframeState expected = t.state;
    expected(kPosition.start) += speed * plant.time();
    EXPECT_LT((plant.state() - expected).cwiseAbs().maxCoeff(), kTrimDrift * std::max(1.0, speed)) << speed;
  }
}

TEST(TrimTest, PitchAtFourteenAndAHalfMetresPerSecondIsNearTheFitValue) {
  // §5.1: "trim pitch at 14.5 m/s: −10°, used to fit Sx = 0.1 m²". Our fuselage/rotor build-up
  // reproduces the sign and magnitude; the source fitted Sx on its own implementation.
  const TrimResult t = Trim(HeliParameters{}, 14.5);
  ASSERT_TRUE(t.converged);
  EXPECT_NEAR(t.pitch_rad / kDeg, -10.0, 2.0);
}

}  // namespace
}  // namespace shc::model
