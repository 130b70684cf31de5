// EKF oracles: autodiff Jacobians against central differences, one predict/update step redone
// by hand with the textbook formulas, covariance stays symmetric positive definite, and the
// simplified model's equilibrium is the plant's trim.

#include "engine/fdd/ekf.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "engine/fdd/simplified_model.h"
#include "engine/model/linearize.h"
#include "engine/model/sensors.h"
#include "engine/model/airframe.h"
#include "tests/fdd/fdd_test_support.h"
#include "tests/support/compare.h"

namespace shc::fdd {
namespace {

using shc::test::CompareMatrices;
using shc::test::Tolerance;

// Issue 3 acceptance: Jacobians equal central differences to 1e-6 relative.
constexpr double kJacobianTolerance = 1e-6;
// Central-difference step: truncation ~h² ≈ 1e-12, round-off ~eps/h ≈ 1e-10 relative.
constexpr double kDifferenceStep = 1e-6;
// The hand computation uses an explicit inverse and the short covariance form; they agree with
// the Cholesky/Joseph implementation to round-off amplified by cond(S) ≲ 1e4.
constexpr double kHandStepTolerance = 1e-9;
// The simplified model is built so that the plant's trim is an equilibrium (to round-off).
constexpr double kEquilibriumTolerance = 1e-12;

State OffTrimState(const SimplifiedModel& model) {
  State x = model.trim_state();
  State delta;
  delta << 0.5, -0.3, 0.2, 1.0, -0.6, 0.4, 0.08, -0.05, 0.3, 0.2, -0.15, 0.1, 0.01, -0.008;
  return x + delta;
}

Input OffTrimInput(const SimplifiedModel& model) {
  Input u = model.trim_input();
  u += Input(0.05, -0.04, 0.03, -0.1, 0.2);
  return u;
}

TEST(SimplifiedModelTest, PlantTrimIsAnEquilibrium) {
  const SimplifiedModel& model = test::DefaultSetup().model;
  const State dx = model.Derivative(model.trim_state(), model.trim_input());
  EXPECT_LT(dx.cwiseAbs().maxCoeff(), kEquilibriumTolerance) << dx.transpose();
  EXPECT_TRUE(CompareMatrices(model.Step(model.trim_state(), model.trim_input()), model.trim_state(),
                              kEquilibriumTolerance));
}

TEST(SimplifiedModelTest, JacobiansEqualCentralDifferences) {
  const SimplifiedModel& model = test::DefaultSetup().model;
  const State x = OffTrimState(model);
  const Input u = OffTrimInput(model);
  const SimplifiedModel::Linearisation lin = model.StepWithJacobians(x, u);
  EXPECT_TRUE(CompareMatrices(lin.next, model.Step(x, u), 1e-14, Tolerance::kRelative));
  StateMatrix F;
  InputMatrix G;
  for (int j = 0; j < kStates; ++j) {
    State plus = x, minus = x;
    plus(j) += kDifferenceStep;
    minus(j) -= kDifferenceStep;
    F.col(j) = (model.Step(plus, u) - model.Step(minus, u)) / (2 * kDifferenceStep);
  }
  for (int j = 0; j < kInputs; ++j) {
    Input plus = u, minus = u;
    plus(j) += kDifferenceStep;
    minus(j) -= kDifferenceStep;
    G.col(j) = (model.Step(x, plus) - model.Step(x, minus)) / (2 * kDifferenceStep);
  }
  EXPECT_TRUE(CompareMatrices(lin.F, F, kJacobianTolerance, Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(lin.G, G, kJacobianTolerance, Tolerance::kRelative));
  // Not a vacuous comparison: the input couples into the dynamics.
  EXPECT_GT(lin.G.cwiseAbs().maxCoeff(), 0.05);
}

TEST(SimplifiedModelTest, ControlDerivativesCloseToThePlantsDesignModel) {
  // The simplified model keeps the dominant control paths of the plant: its continuous input
  // Jacobian at trim matches the residualised design model's B where B is large.
  // 5 %: simplifications (hover tail derivatives, no stabiliser, Ω held) change B by a few %.
  constexpr double kModelAgreement = 0.05;
  const FddFlightSetup& setup = test::DefaultSetup();
  const model::DesignModel design = model::ReduceToDesign(
      model::LinearizeFull(setup.params, setup.trim), setup.params.integration.control_period_s);
  const SimplifiedModel& model = setup.model;
  InputMatrix B;
  for (int j = 0; j < kInputs; ++j) {
    Input plus = model.trim_input(), minus = model.trim_input();
    plus(j) += kDifferenceStep;
    minus(j) -= kDifferenceStep;
    B.col(j) = (model.Derivative(model.trim_state(), plus) - model.Derivative(model.trim_state(), minus)) /
               (2 * kDifferenceStep);
  }
  for (int i = 0; i < kStates; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (std::abs(design.B(i, j)) < 1.0) continue;
      EXPECT_NEAR(B(i, j), design.B(i, j), kModelAgreement * std::abs(design.B(i, j))) << i << "," << j;
    }
  }
}

TEST(EkfTest, OnePredictUpdateStepEqualsHandComputation) {
  const FddFlightSetup& setup = test::DefaultSetup();
  const SimplifiedModel& model = setup.model;
  EkfOptions options = DefaultEkfOptions(setup.params);
  options.initial_covariance = State::Constant(4e-4);
  Ekf ekf(model, options);
  const State x0 = OffTrimState(model);
  ekf.Reset(x0);
  const Input u = OffTrimInput(model);
  MeasurementVector y = model.Step(x0, u).head<kMeasurements>();
  y += MeasurementVector::LinSpaced(-0.01, 0.012);

  ekf.Predict(u);
  const EkfUpdateResult update = ekf.Update(y);
  ASSERT_TRUE(update.ok);

  // By hand, dynamic sizes, explicit inverse, short form P = (I − KH) P⁻.
  const SimplifiedModel::Linearisation lin = model.StepWithJacobians(x0, u);
  const MatrixXd F = lin.F;
  const MatrixXd P0 = options.initial_covariance.asDiagonal();
  const MatrixXd Q = options.process_noise.asDiagonal();
  const MatrixXd R = options.measurement_noise.asDiagonal();
  const MatrixXd H = SimplifiedModel::MeasurementJacobian();
  const VectorXd x_prior = lin.next;
  const MatrixXd P_prior = F * P0 * F.transpose() + Q;
  const MatrixXd S = H * P_prior * H.transpose() + R;
  const MatrixXd K = P_prior * H.transpose() * S.inverse();
  const VectorXd innovation = VectorXd(y) - H * x_prior;
  const VectorXd x_post = x_prior + K * innovation;
  const MatrixXd P_post = (MatrixXd::Identity(kStates, kStates) - K * H) * P_prior;

  EXPECT_TRUE(CompareMatrices(update.innovation, innovation, kHandStepTolerance, Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(ekf.state(), x_post, kHandStepTolerance, Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(update.residual, x_post - x_prior, kHandStepTolerance, Tolerance::kRelative));
  EXPECT_TRUE(CompareMatrices(ekf.covariance() / P_prior.cwiseAbs().maxCoeff(),
                              P_post / P_prior.cwiseAbs().maxCoeff(), kHandStepTolerance));
  EXPECT_NEAR(update.nis, innovation.dot(S.inverse() * innovation), kHandStepTolerance * update.nis);
  const MatrixXd KSKt = K * S * K.transpose();
  EXPECT_TRUE(CompareMatrices(update.residual_variance, KSKt.diagonal(), kHandStepTolerance,
                              Tolerance::kRelative));
}

TEST(EkfTest, CovarianceStaysSymmetricPositiveDefinite) {
  const FddFlightSetup& setup = test::DefaultSetup();
  FddFlightSpec spec;
  spec.duration_s = 10.0;
  spec.fdd = DefaultDiagnoserOptions(setup.params);
  spec.fault.actuator = 0;
  spec.fault.kind = model::FaultKind::kAbrupt;
  spec.fault.onset_s = 5.0;
  spec.fault.effectiveness = 0.6;
  std::vector<FddTraceRow> trace;
  const FddFlightResult result = FlyFddFlight(setup, spec, LnnWeights{}, &trace);
  ASSERT_EQ(result.outcome, FddFlightOutcome::kCompleted);
  // A separate filter over the flight's true states plus sensor-like noise, checked every step,
  // through the fault and the switch to the fault-tracking Q.
  Ekf ekf(setup.model, spec.fdd.ekf);
  RandomStream noise(3, 0, StreamId("ekf_test"));
  const model::Measurement sigma = model::MeasurementSigma(setup.params.sensors);
  for (const FddTraceRow& row : trace) {
    if (row.t > 5.1) ekf.SetProcessNoise(FaultTrackingProcessNoise());
    ekf.Predict(row.command);
    MeasurementVector y = row.truth.head<kMeasurements>();
    for (int i = 0; i < kMeasurements; ++i) y(i) += sigma(i) * noise.Normal();
    const EkfUpdateResult update = ekf.Update(y);
    ASSERT_TRUE(update.ok) << row.t;
    const StateMatrix& P = ekf.covariance();
    ASSERT_EQ((P - P.transpose()).cwiseAbs().maxCoeff(), 0.0) << row.t;
    ASSERT_EQ(Eigen::LLT<StateMatrix>(P).info(), Eigen::Success) << row.t;
  }
}

TEST(EkfTest, NeesOfAKnownError) {
  StateMatrix P = StateMatrix::Identity() * 4.0;
  State e = State::Zero();
  e(0) = 2.0;
  e(5) = 4.0;
  // (4 + 16)/4 = 5.
  EXPECT_DOUBLE_EQ(Nees(e, State::Zero(), P), 5.0);
}

}  // namespace
}  // namespace shc::fdd
