#include "engine/fdd/ekf.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "engine/common/check.h"
#include "engine/model/sensors.h"

namespace shc::fdd {

// One scale on the whole diagonal: the knob the fault-free NEES test calibrates.
constexpr double kProcessNoiseScale = 0.75;

State DefaultProcessNoise() {
  // Per-step variances covering the simplified model's mismatch with the plant (rotor speed
  // held at Ωc, no governor, tail derivatives at hover, one RK4 step); tuned so that the
  // fault-free NEES sits in its chi-square band (tests/fdd/statistical_test.cc).
  State q;
  q << 5e-11, 5e-11, 5e-11,   // position [m²]
      5e-10, 5e-10, 1e-11,    // body velocity [(m/s)²]
      1e-12, 1e-12, 5e-11,    // attitude [rad²]
      1e-13, 1e-13, 5e-10,    // body rates [(rad/s)²]
      1e-15, 1e-15;           // flapping [rad²]
  q *= kProcessNoiseScale;
  return q;
}

State FaultTrackingProcessNoise() {
  State q;
  q << 1e-8, 1e-8, 1e-8,      // position [m²]
      1e-6, 1e-6, 1e-6,       // body velocity [(m/s)²]
      1e-8, 1e-8, 1e-8,       // attitude [rad²]
      1e-5, 1e-5, 1e-5,       // body rates [(rad/s)²]
      1e-6, 1e-6;             // flapping [rad²]
  return q;
}

MeasurementVector MeasurementNoiseOf(const model::HeliParameters& params) {
  const model::Measurement sigma = model::MeasurementSigma(params.sensors);
  return sigma.cwiseProduct(sigma);
}

EkfOptions DefaultEkfOptions(const model::HeliParameters& params) {
  EkfOptions o;
  o.process_noise = DefaultProcessNoise();
  o.measurement_noise = MeasurementNoiseOf(params);
  o.initial_covariance.head<kMeasurements>() = o.measurement_noise;
  o.initial_covariance.tail<2>().setConstant(1e-4);
  return o;
}

Ekf::Ekf(const SimplifiedModel& model, const EkfOptions& options)
    : model_(model), options_(options), H_(SimplifiedModel::MeasurementJacobian()) {
  SHC_CHECK((options.process_noise.array() >= 0.0).all()) << options.process_noise.transpose();
  SHC_CHECK((options.measurement_noise.array() > 0.0).all()) << options.measurement_noise.transpose();
  SHC_CHECK((options.initial_covariance.array() > 0.0).all()) << options.initial_covariance.transpose();
  Q_ = options.process_noise.asDiagonal();
  R_ = options.measurement_noise.asDiagonal();
  Reset(model.trim_state());
}

void Ekf::Reset(const State& x0) {
  x_ = x0;
  x_previous_ = x0;
  u_previous_ = model_.trim_input();
  P_ = options_.initial_covariance.asDiagonal();
  F_.setIdentity();
  G_.setZero();
  diverged_ = false;
}

void Ekf::SetProcessNoise(const State& process_noise) {
  SHC_CHECK((process_noise.array() >= 0.0).all()) << process_noise.transpose();
  Q_ = process_noise.asDiagonal();
}

EkfPredictResult Ekf::Predict(const Input& u) {
  EkfPredictResult result;
  if (diverged_) {
    result.prior = x_;
    result.ok = false;
    return result;
  }
  const SimplifiedModel::Linearisation lin = model_.StepWithJacobians(x_, u);
  if (!lin.next.allFinite() || !lin.F.allFinite()) {
    diverged_ = true;
    result.prior = x_;
    result.ok = false;
    return result;
  }
  x_previous_ = x_;
  u_previous_ = u;
  F_ = lin.F;
  G_ = lin.G;
  x_ = lin.next;
  P_ = F_ * P_ * F_.transpose() + Q_;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  result.prior = x_;
  return result;
}

EkfUpdateResult Ekf::Update(const MeasurementVector& y) {
  EkfUpdateResult result;
  if (diverged_ || !y.allFinite()) {
    result.ok = false;
    return result;
  }
  // With H a selection, H P Hᵀ and P Hᵀ are blocks of P.
  const Matrix<kMeasurements, kMeasurements> S = P_.topLeftCorner<kMeasurements, kMeasurements>() + R_;
  const Eigen::LLT<Matrix<kMeasurements, kMeasurements>> llt(S);
  if (llt.info() != Eigen::Success) {
    diverged_ = true;
    result.ok = false;
    return result;
  }
  const Matrix<kStates, kMeasurements> PHt = P_.leftCols<kMeasurements>();
  // K = P Hᵀ S⁻¹  ⇔  S Kᵀ = H P.
  const Matrix<kStates, kMeasurements> K = llt.solve(PHt.transpose()).transpose();
  result.innovation = y - x_.head<kMeasurements>();
  result.residual = K * result.innovation;
  result.nis = result.innovation.dot(llt.solve(result.innovation));
  const Matrix<kStates, kStates> KSKt = K * S * K.transpose();
  result.residual_variance = KSKt.diagonal();

  // H is the selection [I 0] and R is diagonal: K H = [K 0] and K R = K diag(R) exactly, without
  // the two general products (the same numbers: every other term of their sums is a zero).
  StateMatrix I_KH = StateMatrix::Identity();
  I_KH.leftCols<kMeasurements>() -= K;
  const Matrix<kStates, kMeasurements> KR = K * options_.measurement_noise.asDiagonal();
  StateMatrix P = I_KH * P_ * I_KH.transpose() + KR * K.transpose();
  P = 0.5 * (P + P.transpose()).eval();
  const State x = x_ + result.residual;
  if (!x.allFinite() || !P.allFinite()) {
    diverged_ = true;
    result.ok = false;
    return result;
  }
  x_ = x;
  P_ = P;
  return result;
}

double Nees(const State& truth, const State& estimate, const StateMatrix& P) {
  const Eigen::LLT<StateMatrix> llt(P);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  const State e = truth - estimate;
  return e.dot(llt.solve(e));
}

}  // namespace shc::fdd
