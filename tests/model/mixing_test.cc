// 120° CCPM mixing (docs/model.md §4.2).

#include "engine/model/mixing.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/support/compare.h"

namespace shc::model {
namespace {

constexpr double kRoundOff = 1e-14;  // 3×3 products of O(1) entries

TEST(MixingTest, MixingTimesItsInverseIsTheIdentity) {
  const double ks = ActuatorParameters{}.swash_servo_gain_rad;
  EXPECT_TRUE(test::CompareMatrices(MixingMatrix(ks) * UnmixingMatrix(ks), Matrix3d::Identity(), kRoundOff));
  EXPECT_TRUE(test::CompareMatrices(UnmixingMatrix(ks) * MixingMatrix(ks), Matrix3d::Identity(), kRoundOff));
}

TEST(MixingTest, FactorsAreArduPilotH3_120) {
  // roll (+0.866, −0.866, 0), pitch (+0.5, +0.5, −1), collective (1, 1, 1) — times 1/k_s.
  const Matrix3d m = MixingMatrix(1.0);
  EXPECT_TRUE(test::CompareMatrices(m.col(0), Vector3d(1, 1, 1), kRoundOff));
  EXPECT_TRUE(test::CompareMatrices(m.col(1), Vector3d(0.5, 0.5, -1), kRoundOff));
  EXPECT_TRUE(test::CompareMatrices(m.col(2), Vector3d(std::sqrt(3) / 2, -std::sqrt(3) / 2, 0), kRoundOff));
}

TEST(MixingTest, BackServoHardOverGivesThePublishedAngles) {
  // Back servo at +1, left and right at centre: δlon = −0.186 rad, δcol = +0.093 rad, δlat = 0.
  const HeliParameters p;
  ServoVector s = ServoVector::Zero();
  s(2) = 1.0;
  const RotorControls c = ControlsFromServos(p.actuators, p.main_rotor, p.tail_rotor, s);
  EXPECT_NEAR(c.longitudinal_rad, -0.186, 5e-4);
  EXPECT_NEAR(c.collective_rad, 0.093, 5e-4);
  EXPECT_NEAR(c.lateral_rad, 0.0, kRoundOff);
}

TEST(MixingTest, CyclicRingKeepsEveryNominalCommandInsideTheServoTravel) {
  const HeliParameters p;
  for (int i = 0; i < 360; i += 5) {
    for (double col : {-0.183, 0.0, 0.183}) {
      RotorControls c;
      c.collective_rad = col;
      c.longitudinal_rad = 0.2 * std::cos(i * M_PI / 180);  // beyond the ring: limited to 0.096
      c.lateral_rad = 0.2 * std::sin(i * M_PI / 180);
      c.tail_pitch_rad = p.tail_rotor.pitch_trim_offset_rad;
      c.rotor_speed_command_rad_s = p.main_rotor.nominal_speed_rad_s;
      const ServoVector s = ServosFromControls(p.actuators, p.main_rotor, p.tail_rotor, c, true);
      EXPECT_LE(s.head<3>().cwiseAbs().maxCoeff(), 1.0 + kRoundOff) << i << " " << col;
    }
  }
}

TEST(MixingTest, TailAndRotorSpeedChannelsScale) {
  const HeliParameters p;
  ServoVector s = ServoVector::Zero();
  s(3) = 1.0;
  s(4) = -1.0;
  const RotorControls c = ControlsFromServos(p.actuators, p.main_rotor, p.tail_rotor, s);
  EXPECT_NEAR(c.tail_pitch_rad, 0.38 + 0.1, kRoundOff);  // δr = 0.38 s_T + 0.1
  EXPECT_NEAR(c.rotor_speed_command_rad_s, 167.0 - 16.7, 1e-12);
  const ServoVector back = ServosFromControls(p.actuators, p.main_rotor, p.tail_rotor, c, false);
  EXPECT_TRUE(test::CompareMatrices(back, s, 1e-12));
}

}  // namespace
}  // namespace shc::model
