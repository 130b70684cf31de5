// Rigid-body properties with the aerodynamics off, and the linear model against the nonlinear plant.

#include <cmath>

#include <gtest/gtest.h>

#include "engine/model/airframe.h"
#include "engine/model/linearize.h"
#include "engine/model/plant.h"
#include "engine/model/trim.h"

namespace shc::model {
namespace {

// RK4 at h = 5 ms on motions of ~1 rad/s over 10 s: the global error is O(h⁴) ≈ 1e-10; the
// conserved quantities drift by less than this relative amount.
constexpr double kRk4Conservation = 1e-9;
// Issue 2: the linear model predicts a small servo step within 5 % over 0.5 s.
constexpr double kLinearPrediction = 0.05;

AirframeState Rest() {
  AirframeState x = AirframeState::Zero();
  x.segment<4>(kQuaternion.start) = QuaternionFromEuler(0.3, -0.2, 1.0);
  x(kRotorSpeedState) = 167.0;
  return x;
}

TEST(RigidBodyTest, TorqueFreeRotationConservesEnergyAndAngularMomentum) {
  HeliParameters p;
  AirframeState x = Rest();
  x.segment<3>(kBodyRate.start) = Vector3d(1.0, -0.5, 0.8);  // tumbling about all three axes
  Plant plant(p, x, ServoVector::Zero(), DynamicsOptions{.aerodynamics = false, .gravity = false});
  const double e0 = KineticEnergy(p, x);
  const Vector3d h0 = AngularMomentumNed(p, x);
  for (int k = 0; k < 500; ++k) plant.Step(ServoVector::Zero());
  EXPECT_NEAR(KineticEnergy(p, plant.state()) / e0, 1.0, kRk4Conservation);
  EXPECT_LT((AngularMomentumNed(p, plant.state()) - h0).norm() / h0.norm(), kRk4Conservation);
  // The motion is non-trivial: the body rates changed (intermediate-axis coupling).
  EXPECT_GT((plant.state().segment<3>(kBodyRate.start) - x.segment<3>(kBodyRate.start)).norm(), 0.1);
}

TEST(RigidBodyTest, FreeFallConservesEnergy) {
  HeliParameters p;
  AirframeState x = Rest();
  x.segment<3>(kVelocity.start) = Vector3d(3.0, -1.0, -2.0);
  x.segment<3>(kBodyRate.start) = Vector3d(0.2, 0.1, -0.3);
  Plant plant(p, x, ServoVector::Zero(), DynamicsOptions{.aerodynamics = false, .gravity = true});
  const double g = p.environment.gravity_m_s2, m = p.body.mass_kg;
  auto energy = [&](const AirframeState& s) { return KineticEnergy(p, s) - m * g * s(kPosition.start + 2); };
  const double e0 = energy(x);
  for (int k = 0; k < 100; ++k) plant.Step(ServoVector::Zero());
  EXPECT_NEAR(energy(plant.state()) / e0, 1.0, kRk4Conservation);
  // Down position follows w0 t + g t²/2 in NED (velocity in NED is constant but for gravity).
  const Vector3d v_n = RotationFromQuaternion(x.segment<4>(kQuaternion.start)) * x.segment<3>(kVelocity.start);
  const double t = plant.time();
  EXPECT_NEAR(plant.state()(kPosition.start + 2), v_n(2) * t + 0.5 * g * t * t, 1e-9);
}

TEST(StepPredictionTest, LinearModelPredictsTheNonlinearResponseToEachServo) {
  const HeliParameters p;
  const TrimResult trim = Trim(p, 0.0);
  ASSERT_TRUE(trim.converged);
  const FullLinearModel lin = LinearizeFull(p, trim);
  MatrixXd ad, bd;
  DiscretizeZoh(lin.A, lin.B, p.integration.control_period_s, &ad, &bd);

  constexpr double kStep = 0.02;  // normalised travel (≈ 5.6 mrad of blade pitch on a swash servo)
  const int steps = static_cast<int>(std::lround(0.5 / p.integration.control_period_s));
  MatrixXd nonlinear[kNumActuators], linear[kNumActuators];
  VectorXd scale = VectorXd::Zero(kEulerStates);
  for (int servo = 0; servo < kNumActuators; ++servo) {
    ServoVector command = trim.servos;
    command(servo) += kStep;
    ServoVector du = ServoVector::Zero();
    du(servo) = kStep;
    Plant plant(p, trim.state, trim.servos);
    const EulerState x0 = ToEuler(trim.state);
    VectorXd dx = VectorXd::Zero(kEulerStates);
    nonlinear[servo].resize(kEulerStates, steps);
    linear[servo].resize(kEulerStates, steps);
    for (int k = 0; k < steps; ++k) {
      plant.Step(command);
      dx = ad * dx + bd * du;
      nonlinear[servo].col(k) = ToEuler(plant.state()) - x0;
      linear[servo].col(k) = dx;
    }
    for (int i = 0; i < kEulerStates; ++i) {
      scale(i) = std::max(scale(i), nonlinear[servo].row(i).cwiseAbs().maxCoeff());
    }
  }
  // States in different units are made comparable by scaling each by its largest excursion over
  // the five experiments; the whole scaled response of each servo step must then be predicted
  // within 5 % (Frobenius norm over states and time). Second-order terms (the |u|·w stabiliser
  // lift, the tail-rotor derivative curves in |w_tr|) are what is left.
  ASSERT_TRUE((scale.array() > 0).all());
  for (int servo = 0; servo < kNumActuators; ++servo) {
    const MatrixXd a = scale.cwiseInverse().asDiagonal() * nonlinear[servo];
    const MatrixXd b = scale.cwiseInverse().asDiagonal() * linear[servo];
    const double relative = (a - b).norm() / a.norm();
    EXPECT_LT(relative, kLinearPrediction) << ActuatorName(static_cast<Actuator>(servo));
    RecordProperty(std::string("relative_error_") + ActuatorName(static_cast<Actuator>(servo)),
                   std::to_string(relative));
  }
}

}  // namespace
}  // namespace shc::model
