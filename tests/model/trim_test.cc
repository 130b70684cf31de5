// Trim: residuals, the trimmed state holds under RK4, published trim properties.

#include "engine/model/trim.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/model/canonical.h"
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

// The main-rotor force (−T a1, T b1, −T) of airframe.h in NED at trim (the total force is −m g:
// at trim the fuselage drag cancels the rotor's lean).
Vector3d ForceNed(const TrimResult& t) {
  const double thrust = t.outputs.thrust_n;
  const Vector3d rotor_b(-thrust * t.state(kFlapA), thrust * t.state(kFlapB), -thrust);
  return RotationFromQuaternion(t.state.segment<4>(kQuaternion.start)) * rotor_b;
}

// Trim in a steady wind: hover over the ground (ground speed 0), the airframe sees −W. A wind
// from the north (W_N = −5 m/s, blowing south) needs a force towards the north: the rotor and the
// attitude lean north (nose down); a wind from the east leans them east (right side down).
TEST(TrimTest, HoverInSteadyWindLeansIntoTheWind) {
  const HeliParameters still;
  const TrimResult calm = Trim(still, 0.0);
  ASSERT_TRUE(calm.converged);
  HeliParameters north = still;
  north.environment.wind_north_m_s = -5.0;  // from the north (meteorological 0°)
  const TrimResult t = Trim(north, 0.0);
  ASSERT_TRUE(t.converged);
  EXPECT_LT(t.residual_max, kTrimResidual);
  EXPECT_LT(t.state.segment<3>(kVelocity.start).norm(), 1e-15) << "hover: zero ground velocity";
  const Vector3d f = ForceNed(t);
  EXPECT_GT(f(0), 0.5) << "force towards the north balances the drag of a wind blowing south";
  EXPECT_LT(t.pitch_rad, calm.pitch_rad - 0.5 * kDeg) << "nose down, into a wind from the north";
  // The rotor's pull north balances the fuselage drag ½ρSx·W·V∞, V∞ ≈ √(W² + vi²) (R2 downwash).
  const double vi = t.outputs.induced_velocity_m_s;
  const double drag = 0.5 * still.environment.air_density_kg_m3 * still.airframe.fuselage_frontal_area_m2 * 5.0 *
                      std::sqrt(25.0 + vi * vi);
  EXPECT_NEAR(f(0), drag, 0.1 * drag);

  HeliParameters east = still;
  east.environment.wind_east_m_s = -5.0;  // from the east (90°)
  const TrimResult e = Trim(east, 0.0);
  ASSERT_TRUE(e.converged);
  EXPECT_LT(e.residual_max, kTrimResidual);
  EXPECT_GT(ForceNed(e)(1), 0.5);
  EXPECT_GT(e.roll_rad, calm.roll_rad + 0.5 * kDeg) << "right side down, into a wind from the east";
}

// A c.g. ahead of the shaft: the thrust T has the arm xc, so the rotor tilts aft until
// (Kβ + T hmr) Δa1 ≈ xc T; the model hash is unchanged while the offset is 0.
TEST(TrimTest, CgOffsetIsBalancedByFlappingAndLeavesTheNominalHashAlone) {
  const HeliParameters nominal;
  const TrimResult calm = Trim(nominal, 0.0);
  ASSERT_TRUE(calm.converged);
  HeliParameters forward = nominal;
  forward.body.cg_offset_x_m = 0.02;
  const TrimResult t = Trim(forward, 0.0);
  ASSERT_TRUE(t.converged);
  EXPECT_LT(t.residual_max, kTrimResidual);
  const double stiffness = nominal.main_rotor.hub_stiffness_n_m_rad + t.outputs.thrust_n * nominal.main_rotor.hub_height_m;
  const double expected = 0.02 * t.outputs.thrust_n / stiffness;
  EXPECT_NEAR(t.state(kFlapA) - calm.state(kFlapA), expected, 0.1 * expected);
  HeliParameters right = nominal;
  right.body.cg_offset_y_m = 0.02;
  const TrimResult r = Trim(right, 0.0);
  ASSERT_TRUE(r.converged);
  EXPECT_LT(r.state(kFlapB) - calm.state(kFlapB), -0.5 * expected) << "disc tilts left for a c.g. right";

  HeliParameters zero = nominal;
  zero.body.cg_offset_x_m = 0.0;
  EXPECT_EQ(ModelHash(zero), ModelHash(nominal));
  EXPECT_EQ(CanonicalText(nominal).find("cg_offset"), std::string::npos);
  EXPECT_NE(ModelHash(forward), ModelHash(nominal));
  EXPECT_NE(CanonicalText(forward).find("body.cg_offset_x_m = 0.02"), std::string::npos);
}

}  // namespace
}  // namespace shc::model
