#pragma once
/// @file
/// Servo actuators and actuator faults (docs/model.md §4; seed chapter §2.2).
///
/// Per control period the controller issues a normalised command v ∈ ℝ⁵ (left, right, back, tail,
/// rotor speed). A fault on failable actuator i applies the actuator health coefficient (AHC)
///     c_i = λ_i v_i + (1 − λ_i) ū_i          (seed Eq. E103)
/// after the mixer, then the servo clips to |c_i| ≤ 1, slews at no more than its rate limit, and
/// (option) follows the identified servo dynamics. The rotor-speed actuator never fails.
/// Fault kinds: abrupt (λ, ū from onset), incipient (λ, ū ramp linearly from healthy over ramp_s),
/// stuck (λ = 0, ū = the servo position at onset), hard-over (λ = 0, ū = ±1).

#include "engine/common/eigen_types.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"

namespace shc::model {

enum class FaultKind : int { kNone = 0, kAbrupt, kIncipient, kStuck, kHardOver };
/// The fault kinds' names (common/names.h); row 0 is "none", the rest are faults.
inline constexpr std::array<NamedValue<FaultKind>, 5> kFaultKindNames{{
    {FaultKind::kNone, "none"},
    {FaultKind::kAbrupt, "abrupt"},
    {FaultKind::kIncipient, "incipient"},
    {FaultKind::kStuck, "stuck"},
    {FaultKind::kHardOver, "hard_over"},
}};
const char* FaultKindName(FaultKind kind);
/// The kind named `name` ("none" | "abrupt" | "incipient" | "stuck" | "hard_over"), or std::nullopt.
std::optional<FaultKind> FaultKindFromName(std::string_view name);

/// One actuator fault (ground truth of a flight).
struct ActuatorFault {
  int actuator = -1;              ///< 0..3 (left, right, back, tail); −1 = fault-free
  FaultKind kind = FaultKind::kNone;
  double onset_s = 0.0;           ///< fault time [s]
  double effectiveness = 1.0;     ///< λ ∈ [0, 1] (abrupt, incipient)
  double bias = 0.0;              ///< ū, normalised servo units (abrupt, incipient)
  double ramp_s = 0.0;            ///< incipient ramp duration [s]
  double hard_over_position = 1.0;///< ±1 for kHardOver

  bool active() const { return actuator >= 0 && kind != FaultKind::kNone; }
};

/// (λ, ū) of one actuator at one instant.
struct ActuatorHealth {
  double effectiveness = 1.0;
  double bias = 0.0;
};

/// AHC of `fault` at time t. `position_at_onset` is the servo position latched at onset (stuck).
ActuatorHealth HealthAt(const ActuatorFault& fault, double t, double position_at_onset);

/// c = λ v + (1 − λ) ū (no clipping).
inline double ApplyHealth(const ActuatorHealth& h, double v) {
  return h.effectiveness * v + (1.0 - h.effectiveness) * h.bias;
}

/// The five servos: rate limits, clipping and optional identified dynamics
///   swash: H(s) = (s/ωz + 1)/(s/ωp + 1) · ωn²/(s² + 2ζωn s + ωn²)   (3 states each)
///   tail:  H(s) = ωn²/(s² + 2ζωn s + ωn²)                          (2 states)
/// Fixed-size state; Advance() does not allocate.
class ServoBank {
 public:
  explicit ServoBank(const ActuatorParameters& params, const ServoVector& initial_position);

  /// Advances h seconds towards the (already faulted and clipped) command c.
  void Advance(const ServoVector& c, double h);

  const ServoVector& position() const { return position_; }
  /// Resets every servo to rest at `position`.
  void Reset(const ServoVector& position);

 private:
  ActuatorParameters params_;
  ServoVector slewed_;    // rate-limited command
  ServoVector position_;  // servo output
  Matrix<3, 3> swash_a_;
  Vector3d swash_b_;
  Matrix<1, 3> swash_c_;
  double swash_d_ = 0.0;
  Matrix<2, 2> tail_a_;
  Vector<2> tail_b_;
  Matrix<1, 2> tail_c_;
  Matrix<3, 3> swash_state_;  // column i: state of swash servo i
  Vector<2> tail_state_;
};

}  // namespace shc::model
