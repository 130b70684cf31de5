#include "engine/model/plant.h"

#include <algorithm>

#include "engine/common/check.h"

namespace shc::model {

Plant::Plant(const HeliParameters& params, const AirframeState& initial_state,
             const ServoVector& servo_position, const DynamicsOptions& options)
    : params_(params),
      options_(options),
      state_(initial_state),
      servos_(params.actuators, servo_position),
      actuator_command_(servo_position) {
  SHC_CHECK(params.integration.plant_substeps >= 1) << params.integration.plant_substeps;
  clipped_.setConstant(false);
}

void Plant::SetFault(const ActuatorFault& fault) {
  SHC_CHECK(!fault.active() || (fault.actuator >= 0 && fault.actuator < kNumFailableActuators))
      << "fault on actuator " << fault.actuator << " (the rotor-speed actuator never fails)";
  fault_ = fault;
  onset_latched_ = false;
  health_ = ActuatorHealth{};
}

void Plant::SetWind(const Vector3d& wind_ned_m_s) {
  params_.environment.wind_north_m_s = wind_ned_m_s(0);
  params_.environment.wind_east_m_s = wind_ned_m_s(1);
  params_.environment.wind_down_m_s = wind_ned_m_s(2);
}

void Plant::Step(const ServoVector& command) {
  const double ts = params_.integration.control_period_s;
  const int substeps = params_.integration.plant_substeps;
  const double h = ts / substeps;

  ServoVector c = command;
  if (fault_.active() && time_ + 1e-12 >= fault_.onset_s) {
    const int i = fault_.actuator;
    if (!onset_latched_) {
      position_at_onset_ = servos_.position()(i);
      onset_latched_ = true;
    }
    health_ = HealthAt(fault_, time_, position_at_onset_);
    c(i) = ApplyHealth(health_, command(i));
  }
  for (int i = 0; i < kNumActuators; ++i) {
    clipped_(i) = std::abs(c(i)) > 1.0;
    c(i) = std::clamp(c(i), -1.0, 1.0);
  }
  actuator_command_ = c;

  for (int k = 0; k < substeps; ++k) {
    servos_.Advance(c, h);
    const RotorControls controls =
        ControlsFromServos(params_.actuators, params_.main_rotor, params_.tail_rotor, servos_.position());
    RungeKuttaStep(h, controls);
  }
  ++step_count_;
  time_ = step_count_ * ts;  // no accumulated round-off in the clock
}

void Plant::RungeKuttaStep(double h, const RotorControls& controls) {
  const AirframeState k1 = AirframeDerivative(params_, state_, controls, options_, &outputs_);
  const AirframeState k2 = AirframeDerivative(params_, state_ + 0.5 * h * k1, controls, options_);
  const AirframeState k3 = AirframeDerivative(params_, state_ + 0.5 * h * k2, controls, options_);
  const AirframeState k4 = AirframeDerivative(params_, state_ + h * k3, controls, options_);
  state_ += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  const double norm = state_.segment<4>(kQuaternion.start).norm();
  if (norm > 0.0) state_.segment<4>(kQuaternion.start) /= norm;
}

}  // namespace shc::model
