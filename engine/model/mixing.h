#pragma once
/// @file
/// 120° CCPM swashplate mixing (docs/model.md §4.2; ArduPilot H3_120), tail and rotor-speed
/// channel scaling. Servo positions are normalised, s ∈ [−1, 1]; blade pitch angles in rad.
///
///   [s_L]           [ 1   0.5   +√3/2 ] [δcol]        δcol = k_s (s_L + s_R + s_B)/3
///   [s_R] = (1/k_s) [ 1   0.5   −√3/2 ] [δlon]        δlon = k_s (s_L + s_R − 2 s_B)/3
///   [s_B]           [ 1  −1      0    ] [δlat]        δlat = k_s (s_L − s_R)/√3
///
///   tail:        δr = δr_cmd_max · s_T + δr_trim_offset
///   rotor speed: Ωc = Ωnom + range · s_ω

#include "engine/common/eigen_types.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"

namespace shc::model {

/// Blade-pitch commands at the rotors, the inputs of the airframe dynamics.
struct RotorControls {
  double collective_rad = 0.0;
  double longitudinal_rad = 0.0;   ///< δlon > 0 → a1 > 0 (aft)
  double lateral_rad = 0.0;        ///< δlat > 0 → b1 > 0 (right)
  double tail_pitch_rad = 0.0;     ///< total δr = δr_cmd + offset
  double rotor_speed_command_rad_s = 167.0;
};

/// The 3×3 mixer M with s = M [δcol δlon δlat]ᵀ, for the given servo gain k_s.
Matrix3d MixingMatrix(double servo_gain_rad);
/// Its inverse, [δcol δlon δlat]ᵀ = M⁻¹ s.
Matrix3d UnmixingMatrix(double servo_gain_rad);

/// Servo positions → rotor controls (what the rotor actually sees, after any fault and clipping).
RotorControls ControlsFromServos(const ActuatorParameters& actuators, const MainRotorParameters& rotor,
                                 const TailRotorParameters& tail, const ServoVector& s);

/// Rotor controls → servo positions. With `apply_ring`, (δlon, δlat) are first limited to the
/// cyclic ring of radius `cyclic_limit_rad` and δcol to ±`collective_limit_rad` (command side).
ServoVector ServosFromControls(const ActuatorParameters& actuators, const MainRotorParameters& rotor,
                               const TailRotorParameters& tail, const RotorControls& c,
                               bool apply_ring);

/// d(controls)/d(servos): the 5×5 constant Jacobian of ControlsFromServos, rows
/// [δcol δlon δlat δr Ωc], columns [s_L s_R s_B s_T s_ω].
Matrix<5, 5> ControlsFromServosJacobian(const ActuatorParameters& actuators);

}  // namespace shc::model
