#pragma once
/// @file
/// The per-step safety monitor of a flight (docs/outcomes.md): fed once per control period with
/// the true state, the reference being tracked and whether a command was clipped, it decides at
/// the end whether the flight survived, completed its mission and recovered from its fault.
///
/// With d_path(t) the distance of the position p(t) from the scene's path (from the goal for a
/// one-node scene), d_goal(t) = |p(t) − goal| and d_ref(t) = |p(t) − r(t)| (r: the reference the
/// controller tracks), and the thresholds of SafetyThresholds (safety_limits.h):
///   survived          no sample with a non-finite state, |roll| or |pitch| > max_attitude_rad,
///                     rotor speed < min_rotor_speed_fraction · nominal, d_path > corridor_half_width_m
///                     or inside an obstacle; no clipped run of ≥ saturation_window_s lasting to the
///                     end (unrecovered saturation); and an outcome the envelope did not end
///                     (reached_goal or timeout).
///   mission_complete  survived, d_goal ≤ goal_tolerance_m at the end, and the final run of samples
///                     with d_goal ≤ goal_tolerance_m began at or before deadline_s.
///   recovered         (fault flights only) survived, and the final run of post-onset samples with
///                     d_ref ≤ recovery_tolerance_m lasts to the end and at least hold_time_s.
///   t_recover_s       start of that run − onset [s] (0 if the flight never left the tolerance).
///   max_deviation_after_fault_m  max d_path over the samples at or after onset [m].
///   t_unsafe_s        time of the first broken survival rule [s].
///   fault_path_fraction  where the fault began: the arc length of the projection of p onto the
///                     path at the first sample at or after onset, over the path's length (absent
///                     for a fault-free flight and a one-node scene) [-].
///
/// Samples are judged as given: a departure and a return between two samples is not seen. A flight
/// feeds one sample per control period, the state after each plant step (flight.cc).
///
/// Thread-safety: one monitor per flight; no shared state, no allocation per Step.

#include <optional>
#include <string>
#include <vector>

#include "engine/common/eigen_types.h"
#include "engine/model/state.h"
#include "engine/planning/path.h"
#include "engine/shc/flight.h"
#include "engine/shc/flight_record.h"
#include "engine/shc/safety_limits.h"

namespace shc {

/// The thresholds a flight is judged by: its SafetyLimits with every absent value taken from the
/// flight's own envelope and scene (safety_limits.h).
SafetyThresholds SafetyThresholdsFor(const FlightSpec& spec);

/// One judged sample.
struct SafetySample {
  double t_s = 0.0;
  Vector3d position = Vector3d::Zero();   ///< NED [m]
  Vector3d euler = Vector3d::Zero();      ///< roll, pitch, yaw [rad]
  double rotor_speed_fraction = 1.0;      ///< main-rotor speed / nominal [-]
  Vector3d reference = Vector3d::Zero();  ///< position the controller tracks [m]
  bool saturated = false;                 ///< a command was clipped in the period ending here
  bool finite = true;                     ///< the state is finite
};

/// What the monitor says of the whole flight (the record's safety fields).
struct SafetyVerdict {
  bool survived = false;
  bool mission_complete = false;
  std::optional<bool> recovered;              ///< absent for a fault-free flight
  std::optional<double> t_recover_s;          ///< absent unless recovered
  std::optional<double> max_deviation_after_fault_m;
  std::optional<double> t_unsafe_s;           ///< absent when survived
  std::optional<double> fault_path_fraction;  ///< in [0, 1]; absent fault-free or for a one-node scene
  std::string violation;                      ///< the first broken rule, "" when survived
};

class SafetyMonitor {
 public:
  /// `path`: the scene's nodes (path[0] the start, the last the goal); `fault_onset_s`: absent
  /// for a fault-free flight.
  SafetyMonitor(const SafetyThresholds& thresholds, const std::vector<Vector3d>& path,
                const std::vector<SphereObstacle>& obstacles, std::optional<double> fault_onset_s);
  /// The monitor of a flight: its thresholds, scene and fault.
  SafetyMonitor(const FlightSpec& spec, double nominal_rotor_speed_rad_s);

  void Step(const SafetySample& sample);
  /// The sample of the plant's state `x` at time t.
  void Step(double t_s, const model::AirframeState& x, const Vector3d& reference, bool saturated);

  /// The verdict for a flight whose envelope gave `outcome`.
  SafetyVerdict Verdict(FlightOutcome outcome) const;
  /// Verdict(record->outcome) into the record's safety fields.
  void Fill(FlightRecord* record) const;

 private:
  void Violate(double t_s, const char* rule);

  SafetyThresholds limits_;
  std::vector<Vector3d> path_nodes_;
  std::optional<planning::Polyline> path_;
  std::vector<SphereObstacle> obstacles_;
  std::optional<double> onset_s_;
  double nominal_rotor_speed_ = 1.0;

  bool any_sample_ = false;
  double t_last_ = 0.0;
  std::optional<double> t_unsafe_;
  const char* violation_ = "";
  double saturated_since_ = 0.0;              // start of the current clipped run
  bool saturated_ = false;
  std::optional<double> goal_run_since_;      // start of the current run within goal tolerance
  std::optional<double> reference_run_since_; // start of the current post-onset run within recovery tolerance
  std::optional<double> max_deviation_after_fault_;
  std::optional<double> fault_path_fraction_;
};

}  // namespace shc
