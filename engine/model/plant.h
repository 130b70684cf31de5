#pragma once
/// @file
/// The simulated helicopter: airframe dynamics + servos + actuator fault, advanced one control
/// period Ts at a time with `plant_substeps` fixed RK4 steps (h = Ts / substeps). The command is
/// held over the period (zero-order hold); the servos slew within it.
///
/// Per period: c = clip(Λ(t) v + (I − Λ(t)) ū, ±1) → servos → mixer⁻¹ → rotor controls → RK4.
/// The quaternion is renormalised after each RK4 step.
///
/// No heap allocation after construction; deterministic; not thread-safe (one Plant per flight).

#include "engine/common/eigen_types.h"
#include "engine/model/actuators.h"
#include "engine/model/airframe.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"

namespace shc::model {

class Plant {
 public:
  /// @param servo_position initial servo positions (e.g. the trim servos); servos start at rest.
  Plant(const HeliParameters& params, const AirframeState& initial_state,
        const ServoVector& servo_position, const DynamicsOptions& options = {});

  /// Injects (or, with an inactive fault, clears) the actuator fault.
  void SetFault(const ActuatorFault& fault);

  /// Sets the wind W_N (steady + gust, NED) [m/s] the airframe sees from the next Step on, held
  /// over the period (zero-order hold at the control period; airframe.h: v_air = v_B − R_NBᵀ W_N).
  /// A plant never given a wind keeps the model's constant wind (environment.wind_*).
  void SetWind(const Vector3d& wind_ned_m_s);

  /// Advances one control period under the normalised command `command`.
  void Step(const ServoVector& command);

  double time() const { return time_; }
  const AirframeState& state() const { return state_; }
  /// Servo outputs at the end of the last period.
  const ServoVector& servo_position() const { return servos_.position(); }
  /// The faulted and clipped command c of the last period (what the servos were driven to).
  const ServoVector& actuator_command() const { return actuator_command_; }
  /// Per channel: true if the faulted command had to be clipped in the last period.
  const Eigen::Matrix<bool, kNumActuators, 1>& clipped() const { return clipped_; }
  const ActuatorFault& fault() const { return fault_; }
  /// AHC of the faulty actuator in the last period.
  const ActuatorHealth& health() const { return health_; }
  const AirframeOutputs& outputs() const { return outputs_; }
  const HeliParameters& params() const { return params_; }
  /// True if every state is finite.
  bool finite() const { return state_.allFinite(); }

 private:
  void RungeKuttaStep(double h, const RotorControls& controls);

  HeliParameters params_;
  DynamicsOptions options_;
  AirframeState state_;
  ServoBank servos_;
  ActuatorFault fault_;
  ActuatorHealth health_;
  double position_at_onset_ = 0.0;
  bool onset_latched_ = false;
  ServoVector actuator_command_;
  Eigen::Matrix<bool, kNumActuators, 1> clipped_;
  AirframeOutputs outputs_;
  double time_ = 0.0;
  long step_count_ = 0;
};

}  // namespace shc::model
