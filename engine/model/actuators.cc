#include "engine/model/actuators.h"

#include <algorithm>

namespace shc::model {

const char* FaultKindName(FaultKind kind) { return NameIn(kFaultKindNames, kind); }

std::optional<FaultKind> FaultKindFromName(std::string_view name) { return FromNameIn(kFaultKindNames, name); }

ActuatorHealth HealthAt(const ActuatorFault& fault, double t, double position_at_onset) {
  ActuatorHealth h;
  if (!fault.active() || t < fault.onset_s) return h;
  switch (fault.kind) {
    case FaultKind::kNone: break;
    case FaultKind::kAbrupt:
      h.effectiveness = fault.effectiveness;
      h.bias = fault.bias;
      break;
    case FaultKind::kIncipient: {
      const double progress =
          fault.ramp_s > 0.0 ? std::clamp((t - fault.onset_s) / fault.ramp_s, 0.0, 1.0) : 1.0;
      h.effectiveness = 1.0 - progress * (1.0 - fault.effectiveness);
      // ū is reached with λ: (1 − λ(t)) ū(t) ramps linearly from 0 to (1 − λ) ū.
      h.bias = fault.bias;
      break;
    }
    case FaultKind::kStuck:
      h.effectiveness = 0.0;
      h.bias = position_at_onset;
      break;
    case FaultKind::kHardOver:
      h.effectiveness = 0.0;
      h.bias = fault.hard_over_position;
      break;
  }
  return h;
}

ServoBank::ServoBank(const ActuatorParameters& params, const ServoVector& initial_position)
    : params_(params) {
  // Swash servo: lead-lag (s/ωz + 1)/(s/ωp + 1) in series with the second-order section, as one
  // 3-state controllable canonical form of N(s)/D(s) with
  //   N = (ωp/ωz) ωn² (s + ωz),  D = (s + ωp)(s² + 2ζωn s + ωn²).
  const double wz = params.swash_servo_zero_rad_s, wp = params.swash_servo_pole_rad_s;
  const double wn = params.swash_servo_natural_rad_s, z = params.swash_servo_damping;
  const double d2 = wp + 2 * z * wn, d1 = wn * wn + 2 * z * wn * wp, d0 = wp * wn * wn;
  const double gain = wp / wz * wn * wn;
  swash_a_ << 0, 1, 0, 0, 0, 1, -d0, -d1, -d2;
  swash_b_ << 0, 0, 1;
  swash_c_ << gain * wz, gain, 0;
  swash_d_ = 0.0;
  const double tn = params.tail_servo_natural_rad_s, tz = params.tail_servo_damping;
  tail_a_ << 0, 1, -tn * tn, -2 * tz * tn;
  tail_b_ << 0, 1;
  tail_c_ << tn * tn, 0;
  Reset(initial_position);
}

void ServoBank::Reset(const ServoVector& position) {
  slewed_ = position;
  position_ = position;
  // Rest state of each filter for a constant input equal to `position` (unit DC gain).
  for (int i = 0; i < 3; ++i) {
    const double d0 = -swash_a_(2, 0);
    swash_state_.col(i) = Vector3d(position(i) / d0, 0, 0);
  }
  tail_state_ = Vector<2>(position(3) / (params_.tail_servo_natural_rad_s * params_.tail_servo_natural_rad_s), 0);
}

void ServoBank::Advance(const ServoVector& c, double h) {
  const double limits[kNumActuators] = {params_.swash_rate_limit_per_s, params_.swash_rate_limit_per_s,
                                        params_.swash_rate_limit_per_s, params_.tail_rate_limit_per_s,
                                        params_.rotor_speed_rate_limit_per_s};
  for (int i = 0; i < kNumActuators; ++i) {
    const double step = limits[i] * h;
    slewed_(i) += std::clamp(c(i) - slewed_(i), -step, step);
  }
  if (!params_.servo_dynamics) {
    position_ = slewed_;
    return;
  }
  // RK4 on the linear servo filters with the slewed command held over the step.
  for (int i = 0; i < 3; ++i) {
    const Vector3d x = swash_state_.col(i);
    const double u = slewed_(i);
    const Vector3d k1 = swash_a_ * x + swash_b_ * u;
    const Vector3d k2 = swash_a_ * (x + 0.5 * h * k1) + swash_b_ * u;
    const Vector3d k3 = swash_a_ * (x + 0.5 * h * k2) + swash_b_ * u;
    const Vector3d k4 = swash_a_ * (x + h * k3) + swash_b_ * u;
    swash_state_.col(i) = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    position_(i) = std::clamp((swash_c_ * swash_state_.col(i))(0) + swash_d_ * u, -1.0, 1.0);
  }
  {
    const Vector<2> x = tail_state_;
    const double u = slewed_(3);
    const Vector<2> k1 = tail_a_ * x + tail_b_ * u;
    const Vector<2> k2 = tail_a_ * (x + 0.5 * h * k1) + tail_b_ * u;
    const Vector<2> k3 = tail_a_ * (x + 0.5 * h * k2) + tail_b_ * u;
    const Vector<2> k4 = tail_a_ * (x + h * k3) + tail_b_ * u;
    tail_state_ = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    position_(3) = std::clamp((tail_c_ * tail_state_)(0), -1.0, 1.0);
  }
  position_(4) = slewed_(4);
}

}  // namespace shc::model
