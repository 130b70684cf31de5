#pragma once
/// @file
/// The whole FDD of seed §3 per control period: EKF → WSSR detector → isolation bank →
/// identification of the isolated actuator's AHC. One call per 0.02 s step.
///
///   Step(t, v, y):  EKF predict with u° = clip(v, ±1) (the commands of the last period: the
///                   filter assumes healthy actuators), update with y; WSSR on r = x̂k|k − x̂k|k−1;
///                   the bank runs every step (its residuals are traced) and decides after
///                   detection; after isolation of actuator i, (v_i, û_i) feed the AHC window.
///                   From the step after detection the EKF uses the fault-tracking Q.
///
/// No heap after construction; deterministic; not thread-safe (one per flight).

#include "engine/fdd/detector.h"
#include "engine/fdd/ekf.h"
#include "engine/fdd/identification.h"
#include "engine/fdd/isolation.h"
#include "engine/fdd/lnn.h"
#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

struct DiagnoserOptions {
  EkfOptions ekf;
  DetectorOptions detector;
  IsolationOptions isolation;
  AhcOptions ahc;
  /// Q of the EKF from the step after detection on (FaultTrackingProcessNoise()).
  State post_detection_process_noise = FaultTrackingProcessNoise();
};

/// Defaults for a model: EKF as DefaultEkfOptions, the other options at their defaults.
DiagnoserOptions DefaultDiagnoserOptions(const model::HeliParameters& params);

struct DiagnoserStep {
  bool ok = true;                  ///< false once the EKF has diverged
  double nis = 0.0;
  DetectorStep detection;
  IsolationStep isolation;
  double manipulated_estimate = 0.0;  ///< û of the isolated actuator (0 before isolation)
  AhcEstimate ahc;                     ///< λ̂, ū̂ of the isolated actuator
};

class FaultDiagnoser {
 public:
  FaultDiagnoser(const SimplifiedModel& model, const LnnWeights& weights, const DiagnoserOptions& options);

  /// Restarts every module; the EKF from x0.
  void Reset(const State& x0);

  /// One control period: `command` = v applied over the last period, `y` = measurements now.
  DiagnoserStep Step(double t, const Input& command, const MeasurementVector& y);

  const Ekf& ekf() const { return ekf_; }
  const WssrDetector& detector() const { return detector_; }
  const IsolationBank& bank() const { return bank_; }
  const AhcEstimate& ahc() const { return ahc_.estimate(); }
  /// Filter residual r and diag(K S Kᵀ) of the last step.
  const State& residual() const { return residual_; }

 private:
  Ekf ekf_;
  WssrDetector detector_;
  IsolationBank bank_;
  AhcEstimator ahc_;
  State residual_ = State::Zero();
  int identified_actuator_ = -1;
  State post_detection_process_noise_;
  State initial_process_noise_;
  bool tracking_ = false;
};

}  // namespace shc::fdd
