#include "engine/shc/safety_monitor.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"

namespace shc {
namespace {

// Two sample times this close are the same instant (a hold of exactly hold_time_s counts).
constexpr double kTimeEpsilonS = 1e-9;
// The lost_control rotor-speed floor of the envelope (flight.cc).
constexpr double kEnvelopeRotorSpeedFraction = 0.6;

bool EnvelopeEnded(FlightOutcome outcome) {
  return outcome != FlightOutcome::kReachedGoal && outcome != FlightOutcome::kTimeout;
}

}  // namespace

SafetyThresholds SafetyThresholdsFor(const FlightSpec& spec) {
  const SafetyLimits& l = spec.safety;
  SafetyThresholds t;
  t.goal_tolerance_m = l.goal_tolerance_m.value_or(spec.scene.goal_tolerance_m);
  t.deadline_s = l.deadline_s.value_or(spec.duration_s);
  t.corridor_half_width_m = l.corridor_half_width_m.value_or(spec.max_path_deviation_m);
  t.max_attitude_rad = l.max_attitude_rad.value_or(spec.max_attitude_rad);
  t.min_rotor_speed_fraction = l.min_rotor_speed_fraction.value_or(kEnvelopeRotorSpeedFraction);
  t.saturation_window_s = l.saturation_window_s.value_or(spec.saturation_window_s);
  t.recovery_tolerance_m = l.recovery_tolerance_m.value_or(t.goal_tolerance_m);
  t.hold_time_s = l.hold_time_s.value_or(t.saturation_window_s);
  return t;
}

SafetyMonitor::SafetyMonitor(const SafetyThresholds& thresholds, const std::vector<Vector3d>& path,
                             const std::vector<SphereObstacle>& obstacles, std::optional<double> fault_onset_s)
    : limits_(thresholds), path_nodes_(path), obstacles_(obstacles), onset_s_(fault_onset_s) {
  SHC_CHECK(!path.empty()) << "safety monitor without a path";
  if (path.size() >= 2) path_.emplace(path);
}

SafetyMonitor::SafetyMonitor(const FlightSpec& spec, double nominal_rotor_speed_rad_s)
    : SafetyMonitor(SafetyThresholdsFor(spec), spec.scene.path, spec.scene.obstacles,
                    spec.fault.active() ? std::optional<double>(spec.fault.onset_s) : std::nullopt) {
  SHC_CHECK(nominal_rotor_speed_rad_s > 0.0) << "nominal rotor speed " << nominal_rotor_speed_rad_s;
  nominal_rotor_speed_ = nominal_rotor_speed_rad_s;
}

void SafetyMonitor::Violate(double t_s, const char* rule) {
  if (t_unsafe_) return;
  t_unsafe_ = t_s;
  violation_ = rule;
}

void SafetyMonitor::Step(double t_s, const model::AirframeState& x, const Vector3d& reference, bool saturated) {
  SafetySample s;
  s.t_s = t_s;
  s.finite = x.allFinite();
  s.position = x.segment<3>(model::kPosition.start);
  s.euler = s.finite ? model::EulerFromQuaternion(x.segment<4>(model::kQuaternion.start)) : Vector3d::Zero();
  s.rotor_speed_fraction = x(model::kRotorSpeedState) / nominal_rotor_speed_;
  s.reference = reference;
  s.saturated = saturated;
  Step(s);
}

void SafetyMonitor::Step(const SafetySample& s) {
  SHC_CHECK(!any_sample_ || s.t_s >= t_last_) << "safety samples out of order: " << s.t_s << " after " << t_last_;
  any_sample_ = true;
  t_last_ = s.t_s;
  if (!s.finite || !s.position.allFinite()) {
    Violate(s.t_s, "non_finite");
    goal_run_since_.reset();
    reference_run_since_.reset();
    return;
  }
  if (std::abs(s.euler(0)) > limits_.max_attitude_rad || std::abs(s.euler(1)) > limits_.max_attitude_rad) {
    Violate(s.t_s, "attitude");
  }
  if (!(s.rotor_speed_fraction >= limits_.min_rotor_speed_fraction)) Violate(s.t_s, "rotor_speed");
  const Vector3d& goal = path_nodes_.back();
  const double d_path = path_ ? (path_->PointAt(path_->Project(s.position)) - s.position).norm()
                              : (s.position - goal).norm();
  if (d_path > limits_.corridor_half_width_m) Violate(s.t_s, "corridor");
  for (const SphereObstacle& o : obstacles_) {
    if ((s.position - o.center).norm() < o.radius_m) Violate(s.t_s, "collision");
  }
  // Clipped runs (judged at the end: only a run that lasts to the end is unrecovered).
  if (s.saturated && !saturated_) saturated_since_ = s.t_s;
  saturated_ = s.saturated;
  // Mission: the current run within the goal tolerance.
  if ((s.position - goal).norm() <= limits_.goal_tolerance_m) {
    if (!goal_run_since_) goal_run_since_ = s.t_s;
  } else {
    goal_run_since_.reset();
  }
  // Recovery: post-onset samples only.
  if (onset_s_ && s.t_s >= *onset_s_) {
    if (!fault_path_fraction_ && path_) fault_path_fraction_ = path_->Project(s.position) / path_->Length();
    max_deviation_after_fault_ = std::max(max_deviation_after_fault_.value_or(0.0), d_path);
    if ((s.position - s.reference).norm() <= limits_.recovery_tolerance_m) {
      if (!reference_run_since_) reference_run_since_ = s.t_s;
    } else {
      reference_run_since_.reset();
    }
  }
}

SafetyVerdict SafetyMonitor::Verdict(FlightOutcome outcome) const {
  SafetyVerdict v;
  v.t_unsafe_s = t_unsafe_;
  v.violation = violation_;
  // A clipped run from saturated_since_ to the end: unrecovered once it is a window long. Its
  // time is the moment it became a window long.
  if (!v.t_unsafe_s && saturated_ && t_last_ - saturated_since_ >= limits_.saturation_window_s - kTimeEpsilonS) {
    v.t_unsafe_s = saturated_since_ + limits_.saturation_window_s;
    v.violation = "saturation";
  }
  if (!v.t_unsafe_s && (EnvelopeEnded(outcome) || !any_sample_)) {
    v.t_unsafe_s = t_last_;
    v.violation = std::string("outcome ") + FlightOutcomeName(outcome);
  }
  v.survived = !v.t_unsafe_s;
  v.mission_complete = v.survived && goal_run_since_ && *goal_run_since_ <= limits_.deadline_s + kTimeEpsilonS;
  if (onset_s_) {
    v.max_deviation_after_fault_m = max_deviation_after_fault_;
    v.fault_path_fraction = fault_path_fraction_;
    const bool held = reference_run_since_ && t_last_ - *reference_run_since_ >= limits_.hold_time_s - kTimeEpsilonS;
    v.recovered = v.survived && held;
    if (*v.recovered) v.t_recover_s = std::max(0.0, *reference_run_since_ - *onset_s_);
  }
  return v;
}

void SafetyMonitor::Fill(FlightRecord* record) const {
  const SafetyVerdict v = Verdict(record->outcome);
  record->survived = v.survived;
  record->mission_complete = v.mission_complete;
  record->recovered = v.recovered;
  record->t_recover_s = v.t_recover_s;
  record->max_deviation_after_fault_m = v.max_deviation_after_fault_m;
  record->t_unsafe_s = v.t_unsafe_s;
  record->safety_violation = v.violation;
  record->fault_path_fraction = v.fault_path_fraction;
}

}  // namespace shc
