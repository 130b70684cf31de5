#include "engine/model/state.h"

#include <cmath>

namespace shc::model {

const char* ActuatorName(Actuator a) { return NameIn(kActuatorNames, a); }

std::optional<Actuator> ActuatorFromName(std::string_view name) { return FromNameIn(kActuatorNames, name); }

const char* ActuatorIndexName(int index) {
  if (index == -1) return "none";
  return index >= 0 && index < kNumActuators ? ActuatorName(static_cast<Actuator>(index)) : "?";
}

const char* DesignStateName(int i) {
  static constexpr const char* kNames[kDesignStates] = {
      "px_m", "py_m", "pz_m", "u_m_s", "v_m_s", "w_m_s", "phi_rad", "theta_rad", "psi_rad",
      "p_rad_s", "q_rad_s", "r_rad_s", "a1s_rad", "b1s_rad"};
  return (i >= 0 && i < kDesignStates) ? kNames[i] : "?";
}

const char* FullStateName(int i) {
  if (i < kDesignStates) return DesignStateName(i);
  if (i == kEulerRotorSpeed) return "rotor_speed_rad_s";
  if (i == kEulerGovernorIntegral) return "governor_integral_rad";
  return "?";
}

Vector4d QuaternionFromEuler(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  const double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  return Vector4d(cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                  cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy);
}

Vector3d EulerFromQuaternion(const Vector4d& q) {
  const double q0 = q(0), q1 = q(1), q2 = q(2), q3 = q(3);
  const double roll = std::atan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2));
  double s = 2 * (q0 * q2 - q3 * q1);
  s = s > 1 ? 1 : (s < -1 ? -1 : s);
  const double pitch = std::asin(s);
  const double yaw = std::atan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3));
  return Vector3d(roll, pitch, yaw);
}

Matrix3d RotationFromQuaternion(const Vector4d& q) {
  const double q0 = q(0), q1 = q(1), q2 = q(2), q3 = q(3);
  Matrix3d r;
  r << 1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2),
      2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1),
      2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2);
  return r;
}

EulerState ToEuler(const AirframeState& x) {
  EulerState e;
  e.segment<3>(0) = x.segment<3>(kPosition.start);
  e.segment<3>(3) = x.segment<3>(kVelocity.start);
  e.segment<3>(kEulerAngles.start) = EulerFromQuaternion(x.segment<4>(kQuaternion.start));
  e.segment<3>(9) = x.segment<3>(kBodyRate.start);
  e(12) = x(kFlapA);
  e(13) = x(kFlapB);
  e(kEulerRotorSpeed) = x(kRotorSpeedState);
  e(kEulerGovernorIntegral) = x(kGovernorIntegral);
  return e;
}

AirframeState FromEuler(const EulerState& e) {
  AirframeState x;
  x.segment<3>(kPosition.start) = e.segment<3>(0);
  x.segment<3>(kVelocity.start) = e.segment<3>(3);
  x.segment<4>(kQuaternion.start) = QuaternionFromEuler(e(6), e(7), e(8));
  x.segment<3>(kBodyRate.start) = e.segment<3>(9);
  x(kFlapA) = e(12);
  x(kFlapB) = e(13);
  x(kRotorSpeedState) = e(kEulerRotorSpeed);
  x(kGovernorIntegral) = e(kEulerGovernorIntegral);
  return x;
}

}  // namespace shc::model
