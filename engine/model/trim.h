#pragma once
/// @file
/// Trim for hover and level forward flight (docs/model.md §5.2), solved with Ceres.
///
/// Unknowns z = [δcol δlon δlat δr θ φ a1 b1 ωi] (rad, rad, rad, rad, rad, rad, rad, rad, rad).
/// Given ground speed U [m/s] north, ψ = 0, no climb, Ω = Ωc = Ωnom (the governor's integral
/// action makes this exact), solve the nine equations
///   u' = v' = w' = p' = q' = r' = a1' = b1' = Ω' = 0
/// with body velocity v_B = R_NBᵀ [U 0 0]ᵀ. The λ0 iteration runs to full convergence inside each
/// residual evaluation. Converged means max |residual| ≤ kTrimResidualTolerance.
///
/// Wind: U is the speed over the ground; the airframe sees the air-relative velocity
/// v_B − R_NBᵀ W_N with the model's steady wind W_N (environment.wind_*), so a hover in wind is
/// Trim(params with the wind, 0): the attitude and the rotor lean into the wind with the heading
/// held at north (the tail rotor and fin balance the side wind). With a c.g. offset the same
/// equations include the rotor force's moment about the c.g. When no trim exists (too much wind
/// for the controls, a plant dispersed out of trim), `converged` is false and the result holds
/// the best point found: the caller makes that an outcome (shc::Fly: `error`, "no trim ...").

#include "engine/model/airframe.h"
#include "engine/model/mixing.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"

namespace shc::model {

/// Acceptance bound on the largest trim residual [m/s², rad/s², rad/s, rad/s²].
inline constexpr double kTrimResidualTolerance = 1e-10;

struct TrimResult {
  bool converged = false;
  double residual_max = 0.0;   ///< max |ẋ| over the nine trimmed equations
  int iterations = 0;
  double speed_m_s = 0.0;
  AirframeState state;         ///< trimmed airframe state (position 0)
  RotorControls controls;      ///< trimmed blade pitch and rotor-speed command
  ServoVector servos;          ///< the same as normalised servo positions
  AirframeOutputs outputs;     ///< thrust, torques, throttle, ... at trim
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

/// Trims at ground speed `speed_m_s` (0 = hover). Never throws for a non-converged trim: check
/// `converged`.
TrimResult Trim(const HeliParameters& params, double speed_m_s = 0.0);

}  // namespace shc::model
