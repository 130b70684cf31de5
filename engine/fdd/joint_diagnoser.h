#pragma once
/// @file
/// The second diagnosis method (docs/fdd.md §10): the joint state–health EKF (joint_ekf.h)
/// followed by the healthy-band rule (health_band.h). One call per control period.
///
///   Step(t, v, y):  JointEkf step with the clipped commands v of the last period and the 12
///                   measurements y; HealthBandDetector on (λ̂, σ_λ).
/// Detection and isolation: by the band rule (the same step, latched). Identification: λ̂ of the
/// isolated actuator read directly off the filter — no window, no LNN, no bias estimate.
/// The outputs mirror DiagnoserStep / FddFlightResult (detected, t_alarm, t_detect, isolated,
/// t_isolate, λ̂) so that it can be plugged in as a diagnosis component.
///
/// No heap after construction; deterministic; not thread-safe (one per flight).

#include "engine/fdd/health_band.h"
#include "engine/fdd/joint_ekf.h"

namespace shc::fdd {

struct JointDiagnoserOptions {
  JointEkfOptions filter;
  HealthBandOptions band;
};

/// DefaultJointEkfOptions with the default (calibrated, docs/fdd.md §10) band rule.
JointDiagnoserOptions DefaultJointDiagnoserOptions(const model::HeliParameters& params);

struct JointDiagnoserStep {
  bool ok = true;                   ///< false once the filter has diverged
  double nis = 0.0;
  HealthBandStep band;              ///< deviations, detected, isolated
  Effectiveness lambda_hat = Effectiveness::Ones();
  Effectiveness lambda_sigma = Effectiveness::Zero();
  double isolated_effectiveness = 1.0;  ///< λ̂ of the isolated actuator (1 before isolation)
};

class JointDiagnoser {
 public:
  JointDiagnoser(const SimplifiedModel& model, const JointDiagnoserOptions& options);
  /// Restarts both modules; the filter from x0 and λ = 1.
  void Reset(const State& x0);
  /// One control period: v = commands applied over the last period, y = measurements now.
  JointDiagnoserStep Step(double t, const Input& command, const MeasurementVector& y);

  const JointEkf& filter() const { return filter_; }
  const HealthBandDetector& band() const { return band_; }

 private:
  JointEkf filter_;
  HealthBandDetector band_;
};

}  // namespace shc::fdd
