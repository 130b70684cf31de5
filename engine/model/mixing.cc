#include "engine/model/mixing.h"

#include <algorithm>
#include <cmath>

namespace shc::model {
namespace {
constexpr double kHalfSqrt3 = 0.86602540378443864676;
}

Matrix3d MixingMatrix(double servo_gain_rad) {
  Matrix3d m;
  m << 1, 0.5, kHalfSqrt3, 1, 0.5, -kHalfSqrt3, 1, -1, 0;
  return m / servo_gain_rad;
}

Matrix3d UnmixingMatrix(double servo_gain_rad) {
  Matrix3d m;
  m << 1.0 / 3, 1.0 / 3, 1.0 / 3, 1.0 / 3, 1.0 / 3, -2.0 / 3, 1.0 / (2 * kHalfSqrt3),
      -1.0 / (2 * kHalfSqrt3), 0;
  return m * servo_gain_rad;
}

RotorControls ControlsFromServos(const ActuatorParameters& actuators, const MainRotorParameters& rotor,
                                 const TailRotorParameters& tail, const ServoVector& s) {
  const Vector3d swash = UnmixingMatrix(actuators.swash_servo_gain_rad) * s.head<3>();
  RotorControls c;
  c.collective_rad = swash(0);
  c.longitudinal_rad = swash(1);
  c.lateral_rad = swash(2);
  c.tail_pitch_rad = actuators.tail_command_limit_rad * s(3) + tail.pitch_trim_offset_rad;
  c.rotor_speed_command_rad_s =
      rotor.nominal_speed_rad_s + actuators.rotor_speed_command_range_rad_s * s(4);
  return c;
}

ServoVector ServosFromControls(const ActuatorParameters& actuators, const MainRotorParameters& rotor,
                               const TailRotorParameters& tail, const RotorControls& c,
                               bool apply_ring) {
  double col = c.collective_rad, lon = c.longitudinal_rad, lat = c.lateral_rad;
  if (apply_ring) {
    col = std::clamp(col, -actuators.collective_limit_rad, actuators.collective_limit_rad);
    const double ring = std::hypot(lon, lat);
    if (ring > actuators.cyclic_limit_rad) {
      lon *= actuators.cyclic_limit_rad / ring;
      lat *= actuators.cyclic_limit_rad / ring;
    }
  }
  ServoVector s;
  s.head<3>() = MixingMatrix(actuators.swash_servo_gain_rad) * Vector3d(col, lon, lat);
  s(3) = (c.tail_pitch_rad - tail.pitch_trim_offset_rad) / actuators.tail_command_limit_rad;
  s(4) = (c.rotor_speed_command_rad_s - rotor.nominal_speed_rad_s) /
         actuators.rotor_speed_command_range_rad_s;
  return s;
}

Matrix<5, 5> ControlsFromServosJacobian(const ActuatorParameters& actuators) {
  Matrix<5, 5> j = Matrix<5, 5>::Zero();
  j.topLeftCorner<3, 3>() = UnmixingMatrix(actuators.swash_servo_gain_rad);
  j(3, 3) = actuators.tail_command_limit_rad;
  j(4, 4) = actuators.rotor_speed_command_range_rad_s;
  return j;
}

}  // namespace shc::model
