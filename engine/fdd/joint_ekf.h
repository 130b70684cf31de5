#pragma once
/// @file
/// Joint state–health EKF: the simplified model's state augmented with the effectivenesses of
/// the four failable actuators (in the spirit of Qi et al. 2012, the chapter's reference [2]).
///
/// Augmented state (18):  z = [x (14, simplified_model.h) | λ_L λ_R λ_B λ_T]   [x units | 1]
/// Process model:         x(k) = f(x(k−1), Λ(k−1) v(k−1)),  Λ = diag(λ_L, λ_R, λ_B, λ_T, 1)
///                        λ(k) = λ(k−1) + w_λ,  w_λ ~ N(0, q_λ I)   (random walk, per step)
///   v = the commands of the last period clipped to ±1; u_applied = Λ v is the plant's fault
///   model c = λ v + (1 − λ) ū with ū = 0 (no bias state: see "observability" below).
/// Measurement model:     y = [H 0] z  (the 12 measured states; λ is not measured).
/// Jacobian:              F_z = [ F   G₄ diag(v₁..v₄) ]      F = ∂f/∂x, G = ∂f/∂u at (x̂, Λ̂ v)
///                              [ 0   I₄              ]      from SimplifiedModel's Ceres Jets;
///   the λ columns follow from the chain rule ∂f(x, Λv)/∂λ_i = G(:, i) v_i exactly.
/// Predict/update: the EKF of ekf.h (Cholesky solve for K, Joseph form, symmetrised) on z.
/// Bound: the recursion keeps λ unconstrained; the reported λ̂ = effectiveness() is its
///   projection onto [0, 1] by clamping (estimate projection applied to the output only). The
///   fault-free truth λ = 1 lies on the bound: clamping inside the recursion would make the error
///   one-sided and bias λ̂ below 1. state() and covariance() are the unconstrained posterior.
///
/// Why an EKF and not the UKF of [2]: the model is smooth at hover and its exact Jacobian
/// comes for free from the existing autodiff (one Jet evaluation with 16 directions), whereas
/// an 18-state UKF needs 37 model evaluations per step; the Jacobian oracle of the chapter's EKF
/// then applies unchanged. [2]'s adaptive Q is not implemented: q_λ is fixed (JointEkfOptions).
///
/// Observability (docs/fdd.md §10): λ_i enters only through λ_i v_i; in steady hover v ≈ v*
/// and a change of λ_i is indistinguishable from a bias on servo i (λ v* + (1 − λ) ū gives one
/// number for two unknowns). This filter then reports the effective gain λ' = c/v* at the trim.
///
/// A non-finite measurement, S not positive definite or a non-finite result latches
/// `diverged()` (the estimate is held); never throws after construction.
/// No heap allocation; not thread-safe (one filter per flight).

#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

inline constexpr int kJointStates = kStates + kFailable;
inline constexpr Slice kJointModelStates{0, kStates};
inline constexpr Slice kJointEffectiveness{kStates, kFailable};

using JointState = Vector<kJointStates>;
using JointMatrix = Matrix<kJointStates, kJointStates>;
using Effectiveness = Vector<kFailable>;

struct JointEkfOptions {
  State process_noise = State::Constant(1e-10);        ///< diag Q on x per step
  double effectiveness_process_noise = 1e-6;           ///< q_λ per step [1/step]
  MeasurementVector measurement_noise = MeasurementVector::Constant(2.5e-5);
  State initial_covariance = State::Constant(1e-4);    ///< diag P0 on x
  double initial_effectiveness_variance = 1e-3;        ///< P0 on each λ
};

/// Q on x = DefaultProcessNoise(), R from the sensors, P0 as DefaultEkfOptions, and the
/// λ tuning of docs/fdd.md §10 (q_λ = 2e-5 per step, P0_λ = (0.05)²).
JointEkfOptions DefaultJointEkfOptions(const model::HeliParameters& params);

/// One step of the augmented model with its Jacobian (F_z above) and the applied input Λ v.
struct JointLinearisation {
  JointState next;
  JointMatrix F;
};
JointLinearisation JointStepWithJacobian(const SimplifiedModel& model, const JointState& z, const Input& v);
/// The augmented step alone (for differences): [f(x, Λ v); λ].
JointState JointStep(const SimplifiedModel& model, const JointState& z, const Input& v);
/// u_applied = Λ v (λ of z, ωr unchanged).
Input AppliedInput(const JointState& z, const Input& v);

struct JointEkfStep {
  MeasurementVector innovation = MeasurementVector::Zero();
  double nis = 0.0;
  bool ok = true;  ///< false once diverged
};

class JointEkf {
 public:
  JointEkf(const SimplifiedModel& model, const JointEkfOptions& options);

  /// Restarts from x0 and λ = 1 with P = P0.
  void Reset(const State& x0);
  /// Predict with the commands v of the last period, then update with y.
  JointEkfStep Step(const Input& v, const MeasurementVector& y);

  const JointState& state() const { return z_; }
  const JointMatrix& covariance() const { return P_; }
  State model_state() const { return z_.segment<kStates>(kJointModelStates.start); }
  /// λ̂: the filter's λ projected onto [0, 1].
  Effectiveness effectiveness() const;
  /// Posterior standard deviations of λ̂.
  Effectiveness effectiveness_sigma() const;
  bool diverged() const { return diverged_; }

 private:
  bool Predict(const Input& v);
  bool Update(const MeasurementVector& y, JointEkfStep& out);

  SimplifiedModel model_;
  JointEkfOptions options_;
  JointState q_diagonal_;
  JointState z_;
  JointMatrix P_;
  bool diverged_ = false;
};

}  // namespace shc::fdd
