#include "engine/fdd/identification.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "tests/fdd/fdd_test_support.h"

namespace shc::fdd {
namespace {

// Exact algebra on exact data: round-off only.
constexpr double kExact = 1e-12;

TEST(PerEquationEstimatesTest, RecoverTheManipulatedVariableFromEachInformativeRow) {
  const SimplifiedModel& model = test::DefaultSetup().model;
  const SimplifiedModel::Linearisation lin = model.StepWithJacobians(model.trim_state(), model.trim_input());
  const Input u0 = model.trim_input();
  for (int actuator = 0; actuator < kFailable; ++actuator) {
    const double delta = -0.13;  // u_i − u°_i
    const State residual = lin.G.col(actuator) * delta;
    const LnnInput p = PerEquationEstimates(actuator, residual, lin.G, u0);
    int informative = 0;
    for (int k = 0; k < kLnnInputs; ++k) {
      if (std::abs(lin.G(kLnnRows[k], actuator)) >= kDefaultGainFloor) {
        EXPECT_NEAR(p(k), u0(actuator) + delta, kExact) << actuator << " row " << kLnnRows[k];
        ++informative;
      } else {
        EXPECT_DOUBLE_EQ(p(k), u0(actuator));
      }
    }
    EXPECT_GE(informative, 2) << actuator;
    EXPECT_NEAR(LeastSquaresEstimate(actuator, residual, lin.G, u0), u0(actuator) + delta, kExact);
  }
}

TEST(AhcEstimatorTest, RatioWithoutExcitation) {
  AhcEstimator estimator(AhcOptions{});
  AhcEstimate e;
  for (int k = 0; k < 300; ++k) e = estimator.Add(0.4, 0.6 * 0.4);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.effectiveness, 0.6, kExact);
  EXPECT_FALSE(e.bias_identified);
}

TEST(AhcEstimatorTest, SmallCommandsAreGuarded) {
  AhcEstimator estimator(AhcOptions{});
  AhcEstimate e;
  for (int k = 0; k < 300; ++k) e = estimator.Add(0.01, 0.006);
  EXPECT_FALSE(e.valid);
  EXPECT_DOUBLE_EQ(e.effectiveness, 1.0);
}

TEST(AhcEstimatorTest, EffectivenessAndBiasWithExcitation) {
  AhcOptions options;
  options.estimate_bias = true;
  AhcEstimator estimator(options);
  AhcEstimate e;
  const double lambda = 0.6, bias = 0.2;
  for (int k = 0; k < 300; ++k) {
    const double v = 0.4 + 0.1 * std::sin(2 * std::numbers::pi * k / 50.0);
    e = estimator.Add(v, lambda * v + (1 - lambda) * bias);
  }
  ASSERT_TRUE(e.bias_identified);
  EXPECT_NEAR(e.effectiveness, lambda, kExact);
  EXPECT_NEAR(e.bias, bias, 1e-10);
}

}  // namespace
}  // namespace shc::fdd
