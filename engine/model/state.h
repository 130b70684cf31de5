#pragma once
/// @file
/// State layouts of the helicopter, defined once as named slices (PX4 ekf2 style).
///
/// Airframe state (17), docs/model.md §2.2, frames as docs/frames.md:
///   p_NB_N  [m]      position of the c.g. in the flat-earth NED frame
///   v_NB_B  [m/s]    velocity of the c.g. in body axes (u, v, w)
///   q_NB    [-]      unit quaternion body→NED, scalar first (q0, q1, q2, q3)
///   w_NB_B  [rad/s]  body rates (p, q, r)
///   a1, b1  [rad]    tip-path-plane flapping: a1 > 0 aft, b1 > 0 right
///   Omega   [rad/s]  main-rotor speed relative to the airframe
///   omega_i [rad]    governor integrator state
///
/// Euler-coordinates state (16) used for linearisation: the quaternion replaced by (φ, θ, ψ).
/// Design state (14) of seed Eq. E130: [px py pz u v w φ θ ψ p q r a1s b1s].

#include <array>
#include <optional>
#include <string_view>

#include "engine/common/eigen_types.h"
#include "engine/common/names.h"

namespace shc::model {

inline constexpr Slice kPosition{0, 3};
inline constexpr Slice kVelocity{3, 3};
inline constexpr Slice kQuaternion{6, 4};
inline constexpr Slice kBodyRate{10, 3};
inline constexpr int kFlapA = 13;
inline constexpr int kFlapB = 14;
inline constexpr int kRotorSpeedState = 15;
inline constexpr int kGovernorIntegral = 16;
inline constexpr int kAirframeStates = 17;
static_assert(kGovernorIntegral + 1 == kAirframeStates);

using AirframeState = Vector<kAirframeStates>;

/// Euler-coordinate layout: 0-2 position, 3-5 velocity, 6-8 (φ θ ψ), 9-11 rates, 12 a1, 13 b1,
/// 14 Ω, 15 ωi.
inline constexpr int kEulerStates = 16;
inline constexpr Slice kEulerAngles{6, 3};
inline constexpr int kEulerRotorSpeed = 14;
inline constexpr int kEulerGovernorIntegral = 15;
using EulerState = Vector<kEulerStates>;

/// The design model keeps the first 14 Euler-coordinate states; Ω and ωi are residualised.
inline constexpr int kDesignStates = 14;
inline constexpr int kDesignOutputs = 4;  ///< y = [px py pz ψ]

/// Actuator channels, in the chapter's order u = [θl θr θb θt ωr] (seed §2.1).
enum class Actuator : int { kLeft = 0, kRight = 1, kBack = 2, kTail = 3, kRotorSpeed = 4 };
inline constexpr int kNumActuators = 5;
inline constexpr int kNumFailableActuators = 4;  ///< the rotor-speed actuator never fails (seed §3)
using ServoVector = Vector<kNumActuators>;

/// The actuators' names (common/names.h); the first kNumFailableActuators rows are the failable ones.
inline constexpr std::array<NamedValue<Actuator>, kNumActuators> kActuatorNames{{
    {Actuator::kLeft, "left"},
    {Actuator::kRight, "right"},
    {Actuator::kBack, "back"},
    {Actuator::kTail, "tail"},
    {Actuator::kRotorSpeed, "rotor_speed"},
}};
/// "left", "right", "back", "tail", "rotor_speed".
const char* ActuatorName(Actuator a);
/// The actuator named `name`, or std::nullopt.
std::optional<Actuator> ActuatorFromName(std::string_view name);
/// The name of actuator index 0..4, "none" for −1 (an index the record and the schema keep for
/// "no actuator"), "?" for anything else.
const char* ActuatorIndexName(int index);

/// Names of the design states, inputs and outputs, for JSON and traces.
const char* DesignStateName(int i);
const char* FullStateName(int i);

/// Quaternion (scalar first, body→NED) from roll φ, pitch θ, yaw ψ (3-2-1 sequence).
Vector4d QuaternionFromEuler(double roll, double pitch, double yaw);
/// (φ, θ, ψ) from a unit quaternion.
Vector3d EulerFromQuaternion(const Vector4d& q);
/// Rotation matrix R_NB (body → NED) of a unit quaternion.
Matrix3d RotationFromQuaternion(const Vector4d& q);

/// Converts between the quaternion and Euler layouts.
EulerState ToEuler(const AirframeState& x);
AirframeState FromEuler(const EulerState& e);

}  // namespace shc::model
