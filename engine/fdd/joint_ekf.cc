#include "engine/fdd/joint_ekf.h"

#include <Eigen/Cholesky>

#include "engine/common/check.h"
#include "engine/fdd/ekf.h"

namespace shc::fdd {
namespace {

// λ tuning (docs/fdd.md §10): the random-walk variance sets how fast λ̂ can follow an abrupt
// fault (§7.1 within 3 s) against how much it wanders fault-free (the width of the band).
constexpr double kEffectivenessProcessNoise = 2e-5;
constexpr double kInitialEffectivenessVariance = 0.05 * 0.05;

constexpr int kLambda = kJointEffectiveness.start;

}  // namespace

JointEkfOptions DefaultJointEkfOptions(const model::HeliParameters& params) {
  const EkfOptions ekf = DefaultEkfOptions(params);
  JointEkfOptions o;
  o.process_noise = ekf.process_noise;
  o.measurement_noise = ekf.measurement_noise;
  o.initial_covariance = ekf.initial_covariance;
  o.effectiveness_process_noise = kEffectivenessProcessNoise;
  o.initial_effectiveness_variance = kInitialEffectivenessVariance;
  return o;
}

Input AppliedInput(const JointState& z, const Input& v) {
  Input u = v;
  u.head<kFailable>() = v.head<kFailable>().cwiseProduct(z.segment<kFailable>(kLambda));
  return u;
}

JointState JointStep(const SimplifiedModel& model, const JointState& z, const Input& v) {
  JointState next;
  next.segment<kStates>(0) = model.Step(z.segment<kStates>(0), AppliedInput(z, v));
  next.segment<kFailable>(kLambda) = z.segment<kFailable>(kLambda);
  return next;
}

JointLinearisation JointStepWithJacobian(const SimplifiedModel& model, const JointState& z, const Input& v) {
  const SimplifiedModel::Linearisation lin = model.StepWithJacobians(z.segment<kStates>(0), AppliedInput(z, v));
  JointLinearisation out;
  out.next.segment<kStates>(0) = lin.next;
  out.next.segment<kFailable>(kLambda) = z.segment<kFailable>(kLambda);
  out.F.setZero();
  out.F.topLeftCorner<kStates, kStates>() = lin.F;
  // ∂f(x, Λv)/∂λ_i = G(:, i) v_i.
  out.F.block<kStates, kFailable>(0, kLambda) = lin.G.leftCols<kFailable>() * v.head<kFailable>().asDiagonal();
  out.F.bottomRightCorner<kFailable, kFailable>().setIdentity();
  return out;
}

JointEkf::JointEkf(const SimplifiedModel& model, const JointEkfOptions& options)
    : model_(model), options_(options) {
  SHC_CHECK((options.process_noise.array() >= 0.0).all()) << options.process_noise.transpose();
  SHC_CHECK(options.effectiveness_process_noise >= 0.0) << options.effectiveness_process_noise;
  SHC_CHECK((options.measurement_noise.array() > 0.0).all()) << options.measurement_noise.transpose();
  SHC_CHECK((options.initial_covariance.array() > 0.0).all()) << options.initial_covariance.transpose();
  SHC_CHECK(options.initial_effectiveness_variance > 0.0) << options.initial_effectiveness_variance;
  q_diagonal_.segment<kStates>(0) = options.process_noise;
  q_diagonal_.segment<kFailable>(kLambda).setConstant(options.effectiveness_process_noise);
  Reset(model.trim_state());
}

void JointEkf::Reset(const State& x0) {
  z_.segment<kStates>(0) = x0;
  z_.segment<kFailable>(kLambda).setOnes();
  JointState p0;
  p0.segment<kStates>(0) = options_.initial_covariance;
  p0.segment<kFailable>(kLambda).setConstant(options_.initial_effectiveness_variance);
  P_ = p0.asDiagonal();
  diverged_ = false;
}

Effectiveness JointEkf::effectiveness() const {
  return z_.segment<kFailable>(kLambda).cwiseMax(0.0).cwiseMin(1.0);
}

Effectiveness JointEkf::effectiveness_sigma() const {
  return P_.diagonal().segment<kFailable>(kLambda).cwiseSqrt();
}

bool JointEkf::Predict(const Input& v) {
  const JointLinearisation lin = JointStepWithJacobian(model_, z_, v);
  if (!lin.next.allFinite() || !lin.F.allFinite()) return false;
  z_ = lin.next;
  P_ = lin.F * P_ * lin.F.transpose();
  P_.diagonal() += q_diagonal_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  return true;
}

bool JointEkf::Update(const MeasurementVector& y, JointEkfStep& out) {
  // H = [I₁₂ 0] is a selection: H P Hᵀ and P Hᵀ are blocks of P, K H = [K 0].
  const Matrix<kMeasurements, kMeasurements> S =
      P_.topLeftCorner<kMeasurements, kMeasurements>() + Matrix<kMeasurements, kMeasurements>(
                                                             options_.measurement_noise.asDiagonal());
  const Eigen::LLT<Matrix<kMeasurements, kMeasurements>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const Matrix<kJointStates, kMeasurements> K = llt.solve(P_.leftCols<kMeasurements>().transpose()).transpose();
  out.innovation = y - z_.head<kMeasurements>();
  out.nis = out.innovation.dot(llt.solve(out.innovation));
  JointMatrix I_KH = JointMatrix::Identity();
  I_KH.leftCols<kMeasurements>() -= K;
  const Matrix<kJointStates, kMeasurements> KR = K * options_.measurement_noise.asDiagonal();
  JointMatrix P = I_KH * P_ * I_KH.transpose() + KR * K.transpose();
  P = 0.5 * (P + P.transpose()).eval();
  const JointState z = z_ + K * out.innovation;
  if (!z.allFinite() || !P.allFinite()) return false;
  z_ = z;
  P_ = P;
  return true;
}

JointEkfStep JointEkf::Step(const Input& v, const MeasurementVector& y) {
  JointEkfStep out;
  if (!diverged_ && y.allFinite() && Predict(v) && Update(y, out)) return out;
  diverged_ = true;
  out.ok = false;
  return out;
}

}  // namespace shc::fdd
