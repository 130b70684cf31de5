#include "engine/fdd/lnn_training.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "tests/fdd/fdd_test_support.h"

namespace shc::fdd {
namespace {

// Issue 3 acceptance: the Ceres fit equals the closed-form least-squares solution to 1e-9.
constexpr double kFitAgreement = 1e-9;
// Validation RMSE bound [normalised servo units]: well below the ±0.1 λ budget times v ≈ 0.4.
constexpr double kMaxValidationRmse = 0.02;

std::vector<LnnSample> FlightSamples(int actuator, double lambda, std::uint64_t index) {
  const FddFlightSetup& setup = test::DefaultSetup();
  const LnnTrainingOptions options = test::TestTrainingOptions();
  FddFlightSpec spec;
  spec.index = index;
  spec.duration_s = options.duration_s;
  spec.fdd = DefaultDiagnoserOptions(setup.params);
  spec.fault.actuator = actuator;
  spec.fault.kind = model::FaultKind::kAbrupt;
  spec.fault.onset_s = options.fault_time_s;
  spec.fault.effectiveness = lambda;
  std::vector<FddTraceRow> trace;
  FlyFddFlight(setup, spec, LnnWeights{}, &trace);
  return SamplesFromTrace(trace, actuator, options);
}

TEST(LnnTrainingTest, CeresFitEqualsClosedForm) {
  for (int actuator = 0; actuator < kFailable; ++actuator) {
    const std::vector<LnnSample> samples = FlightSamples(actuator, 0.5, 100 + actuator);
    ASSERT_GT(samples.size(), 500u);
    const ClosedFormFit exact = FitNeuronClosedForm(samples);
    ASSERT_FALSE(exact.rank_deficient) << actuator;
    const NeuronFit fit = FitNeuronCeres(samples, /*robust=*/false, 0.05, 100);
    EXPECT_TRUE(fit.converged) << actuator;
    const double scale = std::max(exact.neuron.W.cwiseAbs().maxCoeff(), std::abs(exact.neuron.b));
    EXPECT_LE((fit.neuron.W - exact.neuron.W).cwiseAbs().maxCoeff(), kFitAgreement * scale)
        << actuator << "\nceres " << fit.neuron.W.transpose() << " " << fit.neuron.b << "\nexact "
        << exact.neuron.W.transpose() << " " << exact.neuron.b;
    EXPECT_LE(std::abs(fit.neuron.b - exact.neuron.b), kFitAgreement * scale) << actuator;
    // The fit is not trivial: it beats the plain average of the per-equation estimates.
    EXPECT_LT(Rmse(fit.neuron, samples), Rmse(LinearNeuron{}, samples)) << actuator;
  }
}

TEST(LnnTrainingTest, RobustLossFitIsCloseToLeastSquaresOnCleanData) {
  const std::vector<LnnSample> samples = FlightSamples(0, 0.5, 200);
  const NeuronFit plain = FitNeuronCeres(samples, false, 0.05, 100);
  const NeuronFit robust = FitNeuronCeres(samples, true, 0.05, 100);
  EXPECT_TRUE(robust.converged);
  // Residuals are ~0.005, far inside the Huber scale 0.05: the loss is quadratic there.
  EXPECT_NEAR(Rmse(robust.neuron, samples), Rmse(plain.neuron, samples), 1e-4);
}

TEST(LnnTrainingTest, ReportsSamplesAndErrorsAndIsDeterministic) {
  const LnnTrainingResult& trained = test::TrainedLnn();
  EXPECT_EQ(trained.flights, 2 * 4 * static_cast<int>(test::TestTrainingOptions().effectiveness.size()));
  for (int a = 0; a < kFailable; ++a) {
    const LnnActuatorReport& r = trained.report[a];
    EXPECT_GT(r.train_samples, 1000) << a;
    EXPECT_GT(r.validation_samples, 1000) << a;
    EXPECT_TRUE(r.converged) << a;
    EXPECT_LT(r.validation_rmse, kMaxValidationRmse) << a;
  }
  const LnnTrainingResult again = TrainLnn(test::DefaultSetup(), test::TestTrainingOptions());
  for (int a = 0; a < kFailable; ++a) {
    EXPECT_EQ(again.weights.neuron[a].W, trained.weights.neuron[a].W);
    EXPECT_EQ(again.weights.neuron[a].b, trained.weights.neuron[a].b);
  }
}

}  // namespace
}  // namespace shc::fdd
