#pragma once
/// @file
/// Extended Kalman filter on the simplified model (seed §3, Eq. (1)); fixed sizes, no heap.
///
/// Predict:  x̂k|k−1 = f(x̂k−1|k−1, uk−1),   Pk|k−1 = F P Fᵀ + Q,   F = ∂f/∂x at (x̂k−1|k−1, uk−1)
/// Update:   ν = y − H x̂k|k−1,  S = H P Hᵀ + R,  K = P Hᵀ S⁻¹ (Cholesky solve, no inverse),
///           x̂k|k = x̂k|k−1 + K ν,  Pk|k = (I − KH) P (I − KH)ᵀ + K R Kᵀ (Joseph form), symmetrised.
/// The filter residual of seed Eq. (E106) is r = x̂k|k − x̂k|k−1 = K ν; its covariance under the
/// filter's own model is K S Kᵀ, whose diagonal gives the weights of the WSSR (detector.h).
///
/// Numerical trouble (S not positive definite, non-finite values) is reported in the result and
/// latched in `diverged()`; the filter then holds its last good estimate. Never throws after
/// construction. Not thread-safe (one filter per flight).

#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

struct EkfOptions {
  /// Diagonal of the process-noise covariance Q per step (units² of each state).
  State process_noise = State::Constant(1e-10);
  /// Diagonal of the measurement-noise covariance R (units² of each measurement).
  MeasurementVector measurement_noise = MeasurementVector::Constant(2.5e-5);
  /// Diagonal of the initial covariance P0.
  State initial_covariance = State::Constant(1e-4);
};

/// Q of this project: model-mismatch noise chosen by the fault-free NEES test (docs/fdd.md §2).
State DefaultProcessNoise();
/// R = σ² of the 12 sensor channels of `params.sensors` (seed §7.1's R by default).
MeasurementVector MeasurementNoiseOf(const model::HeliParameters& params);
/// Q after detection: the model is known to be wrong until the fault is identified, so the
/// filter must track the measured states instead of its prediction (docs/fdd.md §2).
State FaultTrackingProcessNoise();
/// Default options for a model: Q = DefaultProcessNoise(), R from the sensors, P0 = R on measured
/// states and (0.01 rad)² on the flapping states.
EkfOptions DefaultEkfOptions(const model::HeliParameters& params);

struct EkfPredictResult {
  State prior;          ///< x̂k|k−1
  bool ok = true;       ///< false if the prediction is not finite (the filter diverged)
};

struct EkfUpdateResult {
  MeasurementVector innovation = MeasurementVector::Zero();  ///< ν
  State residual = State::Zero();                            ///< r = x̂k|k − x̂k|k−1 = K ν
  State residual_variance = State::Zero();                   ///< diag(K S Kᵀ)
  double nis = 0.0;                                          ///< νᵀ S⁻¹ ν
  bool ok = true;       ///< false if S was not positive definite or the result not finite
};

class Ekf {
 public:
  Ekf(const SimplifiedModel& model, const EkfOptions& options);

  /// Restarts from x0 with P = diag(initial_covariance).
  void Reset(const State& x0);

  /// Time update with the actuator outputs u applied over the last period.
  EkfPredictResult Predict(const Input& u);
  /// Replaces the diagonal of Q (e.g. the fault-tracking Q after detection).
  void SetProcessNoise(const State& process_noise);

  /// Measurement update with the 12 measurements y.
  EkfUpdateResult Update(const MeasurementVector& y);

  const State& state() const { return x_; }
  const StateMatrix& covariance() const { return P_; }
  /// x̂k−1|k−1 and the input of the last Predict: the linearisation point of Eq. (3).
  const State& previous_state() const { return x_previous_; }
  const Input& previous_input() const { return u_previous_; }
  /// F and G of the last Predict.
  const StateMatrix& F() const { return F_; }
  const InputMatrix& G() const { return G_; }
  bool diverged() const { return diverged_; }
  const SimplifiedModel& model() const { return model_; }

 private:
  SimplifiedModel model_;  // a copy: small, and no lifetime coupling
  EkfOptions options_;
  MeasurementMatrix H_;
  StateMatrix Q_;
  Matrix<kMeasurements, kMeasurements> R_;
  State x_;
  StateMatrix P_;
  State x_previous_;
  Input u_previous_;
  StateMatrix F_;
  InputMatrix G_;
  bool diverged_ = false;
};

/// Normalised estimation error squared (x − x̂)ᵀ P⁻¹ (x − x̂) by a Cholesky solve; NaN if P is
/// not positive definite.
double Nees(const State& truth, const State& estimate, const StateMatrix& P);

}  // namespace shc::fdd
