#pragma once
/// @file
/// The step loop the two FDD-only hover flights share (fdd_flight.h with the chapter's FDD,
/// joint_flight.h with the joint diagnoser): the plant at hover trim with the spec's fault, the
/// sensors on RandomStream(seed, index, StreamId("sensors")), and per step k (t_k = k Ts)
///   v = command(plant); plant.Step(v); stop as lost_control if the state is not finite;
///   x = the design-layout true state; ok = observe(plant, t_k, v, sensors(x_k), x);
///   stop as filter_diverged if !ok; stop as lost_control if |φ| or |θ| > lost_attitude_rad or
///   |p| > lost_position_m.
/// Each flight supplies its feedback law (`command`) and its diagnoser step and figures
/// (`observe`); the loop sets result.t_fault, t_end and outcome. Internal to the fdd module.
/// Deterministic; allocates nothing beyond what `command` and `observe` allocate.

#include <cmath>
#include <limits>

#include "engine/common/random.h"
#include "engine/fdd/fdd_flight.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"

namespace shc::fdd {

/// Number of control periods of a flight of `duration_s` under `setup`.
inline long HoverSteps(const FddFlightSetup& setup, double duration_s) {
  return std::lround(duration_s / setup.params.integration.control_period_s);
}

/// |φ| or |θ| beyond lost_attitude_rad, or the position beyond lost_position_m from the origin.
inline bool HoverLost(const HoverFlightConditions& spec, const State& x) {
  return std::abs(x(6)) > spec.lost_attitude_rad || std::abs(x(7)) > spec.lost_attitude_rad ||
         x.head<3>().norm() > spec.lost_position_m;
}

/// Copies the detection times of `detector` into `result` (WssrDetector and HealthBandDetector
/// have the same four accessors).
template <class Detector>
void RecordDetection(const Detector& detector, HoverFlightResult& result) {
  result.detected = detector.detected();
  result.t_alarm = detector.alarm_time();
  result.t_detect = detector.detect_time();
  result.t_first_exceedance = detector.first_exceedance_time();
}

/// Flies the loop of the file comment. `command(const model::Plant&) -> Input`;
/// `observe(const model::Plant&, double t, const Input& v, const model::Measurement& y,
/// const State& x_true) -> bool` (false: the filter diverged).
template <class Command, class Observe>
void FlyHoverLoop(const FddFlightSetup& setup, const HoverFlightConditions& spec, HoverFlightResult& result,
                  Command&& command, Observe&& observe) {
  const long steps = HoverSteps(setup, spec.duration_s);
  model::Plant plant(setup.params, setup.trim.state, setup.trim.servos);
  plant.SetFault(spec.fault);
  model::SensorModel sensors(setup.params.sensors, RandomStream(spec.seed, spec.index, StreamId("sensors")));
  result.t_fault = spec.fault.active() ? spec.fault.onset_s : std::numeric_limits<double>::quiet_NaN();
  for (long k = 1; k <= steps; ++k) {
    const Input v = command(static_cast<const model::Plant&>(plant));
    plant.Step(v);
    const double t = plant.time();
    result.t_end = t;
    if (!plant.finite()) {
      result.outcome = FddFlightOutcome::kLostControl;
      return;
    }
    const State x_true = DesignStateOf(plant.state());
    if (!observe(static_cast<const model::Plant&>(plant), t, v, sensors.Measure(plant.state()), x_true)) {
      result.outcome = FddFlightOutcome::kFilterDiverged;
      return;
    }
    if (HoverLost(spec, x_true)) {
      result.outcome = FddFlightOutcome::kLostControl;
      return;
    }
  }
}

}  // namespace shc::fdd
