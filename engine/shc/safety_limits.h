#pragma once
/// @file
/// The thresholds that judge a flight's safety (`[safety]` of a campaign spec; docs/outcomes.md):
/// what "survived", "mission complete" and "recovered" mean for one flight. They judge a flight;
/// they do not end it. The flight ends where the envelope (FlightSpec::max_attitude_rad,
/// max_path_deviation_m, the rotor-speed floor) says, and a flight the envelope ended has not
/// survived whatever these say.
///
/// Every threshold is optional: absent, it takes the value the flight's outcome already uses
/// (SafetyThresholdsFor), so a spec without `[safety]` judges exactly as the `outcome` column:
///   goal tolerance    Scene::goal_tolerance_m                     [m]
///   deadline          FlightSpec::duration_s (the end of the flight) [s]
///   corridor          FlightSpec::max_path_deviation_m (half-width about the path) [m]
///   attitude          FlightSpec::max_attitude_rad (|roll|, |pitch|) [rad]
///   rotor speed       0.6 of the nominal main-rotor speed (the lost_control floor) [-]
///   saturation window FlightSpec::saturation_window_s [s]
///   recovery tolerance the goal tolerance [m]; hold time the saturation window [s]
///
/// Plain values; no state.

#include <optional>

namespace shc {

/// The `[safety]` settings as written (absent = the envelope's or the scene's value).
struct SafetyLimits {
  std::optional<double> goal_tolerance_m;       ///< mission: within this of the goal [m]
  std::optional<double> deadline_s;             ///< mission: goal reached (and kept) by this time [s]
  std::optional<double> corridor_half_width_m;  ///< survival: distance from the path [m]
  std::optional<double> max_attitude_rad;       ///< survival: |roll| and |pitch| [rad]
  std::optional<double> min_rotor_speed_fraction;  ///< survival: rotor speed / nominal [-]
  std::optional<double> saturation_window_s;    ///< survival: a clipped run this long at the end [s]
  std::optional<double> recovery_tolerance_m;   ///< recovery: within this of the reference [m]
  std::optional<double> hold_time_s;            ///< recovery: kept within tolerance this long [s]
};

/// The resolved thresholds one flight is judged by (every value finite and positive).
struct SafetyThresholds {
  double goal_tolerance_m = 0.5;
  double deadline_s = 60.0;
  double corridor_half_width_m = 15.0;
  double max_attitude_rad = 1.0;
  double min_rotor_speed_fraction = 0.6;
  double saturation_window_s = 2.0;
  double recovery_tolerance_m = 0.5;
  double hold_time_s = 2.0;
};

}  // namespace shc
