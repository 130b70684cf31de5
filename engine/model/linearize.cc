#include "engine/model/linearize.h"

#include <algorithm>
#include <cmath>

#include <unsupported/Eigen/MatrixFunctions>

#include "engine/model/airframe.h"
#include "engine/model/mixing.h"

namespace shc::model {
namespace {

// Central-difference step: truncation O(h²|f'''|) ≈ 1e-10 against round-off O(ε|f|/h) ≈ 1e-11.
constexpr double kStateStep = 1e-5;
constexpr double kServoStep = 1e-5;

EulerState Derivative(const HeliParameters& params, const EulerState& x, const ServoVector& s) {
  return EulerDerivative(params, x,
                         ControlsFromServos(params.actuators, params.main_rotor, params.tail_rotor, s));
}

DesignModel Finish(const Matrix<kDesignStates, kDesignStates>& a,
                   const Matrix<kDesignStates, kNumActuators>& b, double Ts) {
  DesignModel d;
  d.Ts = Ts;
  d.A = a;
  d.B = b;
  MatrixXd ad, bd;
  DiscretizeZoh(a, b, Ts, &ad, &bd);
  d.Ad = ad;
  d.Bd = bd;
  d.C.setZero();
  d.C(0, 0) = d.C(1, 1) = d.C(2, 2) = 1.0;
  d.C(3, 8) = 1.0;
  return d;
}

}  // namespace

FullLinearModel LinearizeFull(const HeliParameters& params, const TrimResult& trim) {
  const EulerState x0 = ToEuler(trim.state);
  const ServoVector s0 = trim.servos;
  FullLinearModel m;
  for (int j = 0; j < kEulerStates; ++j) {
    const double h = kStateStep * std::max(1.0, std::abs(x0(j)));
    EulerState xp = x0, xm = x0;
    xp(j) += h;
    xm(j) -= h;
    m.A.col(j) = (Derivative(params, xp, s0) - Derivative(params, xm, s0)) / (2 * h);
  }
  for (int j = 0; j < kNumActuators; ++j) {
    ServoVector sp = s0, sm = s0;
    sp(j) += kServoStep;
    sm(j) -= kServoStep;
    m.B.col(j) = (Derivative(params, x0, sp) - Derivative(params, x0, sm)) / (2 * kServoStep);
  }
  return m;
}

DesignModel ReduceToDesign(const FullLinearModel& full, double Ts) {
  constexpr int n = kDesignStates;
  constexpr int f = kEulerStates - kDesignStates;
  const Matrix<n, n> a_ss = full.A.topLeftCorner<n, n>();
  const Matrix<n, f> a_sf = full.A.topRightCorner<n, f>();
  const Matrix<f, n> a_fs = full.A.bottomLeftCorner<f, n>();
  const Matrix<f, f> a_ff = full.A.bottomRightCorner<f, f>();
  const Eigen::PartialPivLU<Matrix<f, f>> lu(a_ff);
  const Matrix<n, n> a = a_ss - a_sf * lu.solve(a_fs);
  const Matrix<n, kNumActuators> b =
      full.B.topRows<n>() - a_sf * lu.solve(Matrix<f, kNumActuators>(full.B.bottomRows<f>()));
  return Finish(a, b, Ts);
}

DesignModel TruncateToDesign(const FullLinearModel& full, double Ts) {
  return Finish(full.A.topLeftCorner<kDesignStates, kDesignStates>(),
                full.B.topRows<kDesignStates>(), Ts);
}

void DiscretizeZoh(const MatrixXd& A, const MatrixXd& B, double Ts, MatrixXd* Ad, MatrixXd* Bd) {
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  MatrixXd aug = MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = A * Ts;
  aug.topRightCorner(n, m) = B * Ts;
  const MatrixXd e = aug.exp();
  *Ad = e.topLeftCorner(n, n);
  *Bd = e.topRightCorner(n, m);
}

}  // namespace shc::model
