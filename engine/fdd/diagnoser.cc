#include "engine/fdd/diagnoser.h"

namespace shc::fdd {

DiagnoserOptions DefaultDiagnoserOptions(const model::HeliParameters& params) {
  DiagnoserOptions o;
  o.ekf = DefaultEkfOptions(params);
  return o;
}

FaultDiagnoser::FaultDiagnoser(const SimplifiedModel& model, const LnnWeights& weights,
                               const DiagnoserOptions& options)
    : ekf_(model, options.ekf),
      detector_(options.detector),
      bank_(model, weights, options.isolation),
      ahc_(options.ahc),
      post_detection_process_noise_(options.post_detection_process_noise),
      initial_process_noise_(options.ekf.process_noise) {}

void FaultDiagnoser::Reset(const State& x0) {
  ekf_.Reset(x0);
  detector_.Reset();
  bank_.Reset();
  ahc_.Reset();
  residual_.setZero();
  identified_actuator_ = -1;
  ekf_.SetProcessNoise(initial_process_noise_);
  tracking_ = false;
}

DiagnoserStep FaultDiagnoser::Step(double t, const Input& command, const MeasurementVector& y) {
  DiagnoserStep out;
  const Input u = command.cwiseMax(-1.0).cwiseMin(1.0);
  const EkfPredictResult prediction = ekf_.Predict(u);
  const EkfUpdateResult update = ekf_.Update(y);
  out.ok = prediction.ok && update.ok;
  out.nis = update.nis;
  residual_ = update.residual;
  out.detection = detector_.Step(t, update.residual, update.residual_variance);
  if (out.detection.detected && !tracking_) {
    ekf_.SetProcessNoise(post_detection_process_noise_);
    tracking_ = true;
  }
  out.isolation = bank_.Step(t, ekf_.previous_state(), ekf_.previous_input(), ekf_.state(),
                             update.residual, ekf_.G(), update.residual_variance,
                             out.detection.detected);
  const int isolated = out.isolation.isolated;
  if (isolated != identified_actuator_) {
    ahc_.Reset();
    identified_actuator_ = isolated;
  }
  if (isolated >= 0) {
    out.manipulated_estimate = out.isolation.estimate[isolated];
    out.ahc = ahc_.Add(u(isolated), out.manipulated_estimate);
  }
  return out;
}

}  // namespace shc::fdd
