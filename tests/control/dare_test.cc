#include "engine/control/dare.h"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "tests/support/random_matrix.h"

namespace shc::control {
namespace {

using test::RandomMatrix;

// Closed-form and well-conditioned cases are solved to round-off; 1e-10 leaves a margin of
// ~1e5 over machine epsilon for the QZ/doubling error growth.
constexpr double kClosedFormTolerance = 1e-10;
// Issue 4 acceptance: DARE residual below 1e-9.
constexpr double kResidualTolerance = 1e-9;
// Issue 4 acceptance: gain equal to an independent solution to 1e-8.
constexpr double kGainAgreement = 1e-8;

TEST(DareTest, ScalarClosedForm) {
  // x+ = a x + b u, cost q x^2 + r u^2:  X = a^2 X - a^2 b^2 X^2/(r + b^2 X) + q, i.e.
  // b^2 X^2 + (r - a^2 r - q b^2) X - q r = 0, positive root.
  const double a = 1.3, b = 0.7, q = 2.0, r = 0.5;
  const double c1 = b * b, c2 = r - a * a * r - q * b * b, c3 = -q * r;
  const double x = (-c2 + std::sqrt(c2 * c2 - 4 * c1 * c3)) / (2 * c1);
  const double k = -(b * x * a) / (r + b * b * x);
  for (DareMethod method : {DareMethod::kSlicot, DareMethod::kDoubling}) {
    const DareResult result = SolveDare(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b),
                                        MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, r),
                                        method);
    ASSERT_EQ(result.outcome, DareOutcome::kSuccess) << result.message;
    EXPECT_NEAR(result.X(0, 0), x, kClosedFormTolerance * x);
    EXPECT_NEAR(result.K(0, 0), k, kClosedFormTolerance * std::abs(k));
    EXPECT_NEAR(result.spectral_radius, std::abs(a + b * k), kClosedFormTolerance);
  }
}

TEST(DareTest, DoubleIntegrator) {
  const double h = 0.1;
  MatrixXd A(2, 2), B(2, 1);
  A << 1, h, 0, 1;
  B << h * h / 2, h;
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  const MatrixXd R = MatrixXd::Identity(1, 1);
  const DareResult slicot = SolveDare(A, B, Q, R, DareMethod::kSlicot);
  const DareResult doubling = SolveDare(A, B, Q, R, DareMethod::kDoubling);
  ASSERT_EQ(slicot.outcome, DareOutcome::kSuccess) << slicot.message;
  ASSERT_EQ(doubling.outcome, DareOutcome::kSuccess) << doubling.message;
  EXPECT_LT(slicot.relative_residual, kResidualTolerance);
  EXPECT_LT(slicot.spectral_radius, 1.0);
  EXPECT_LT((slicot.K - doubling.K).norm(), kGainAgreement * slicot.K.norm());
  // Sign convention u = K x: both gains push position and velocity back.
  EXPECT_LT(slicot.K(0, 0), 0.0);
  EXPECT_LT(slicot.K(0, 1), 0.0);
  // X is a Lyapunov matrix of the closed loop: X - (A+BK)'X(A+BK) = Q + K'RK.
  const MatrixXd Acl = A + B * slicot.K;
  const MatrixXd lyapunov = slicot.X - Acl.transpose() * slicot.X * Acl - Q -
                            slicot.K.transpose() * R * slicot.K;
  EXPECT_LT(lyapunov.norm(), kClosedFormTolerance * slicot.X.norm());
}

TEST(DareTest, RandomUnstable18States5Inputs) {
  RandomStream rng(20240601, 0, StreamId("dare_test"));
  const int n = 18, m = 5;
  MatrixXd A = RandomMatrix(rng, n, n);
  A *= 1.15 / SpectralRadius(A);  // open-loop unstable, rho = 1.15
  const MatrixXd B = RandomMatrix(rng, n, m);
  const MatrixXd Lq = RandomMatrix(rng, n, n);
  const MatrixXd Q = Lq * Lq.transpose() / n + 0.1 * MatrixXd::Identity(n, n);
  const MatrixXd R = MatrixXd::Identity(m, m);
  const DareResult slicot = SolveDare(A, B, Q, R, DareMethod::kSlicot);
  const DareResult doubling = SolveDare(A, B, Q, R, DareMethod::kDoubling);
  ASSERT_EQ(slicot.outcome, DareOutcome::kSuccess) << slicot.message;
  ASSERT_EQ(doubling.outcome, DareOutcome::kSuccess) << doubling.message;
  EXPECT_GT(SpectralRadius(A), 1.0);
  EXPECT_LT(slicot.relative_residual, kResidualTolerance);
  EXPECT_LT(doubling.relative_residual, kResidualTolerance);
  EXPECT_LT(slicot.spectral_radius, 1.0);
  const double gain_error = (slicot.K - doubling.K).norm() / slicot.K.norm();
  EXPECT_LT(gain_error, kGainAgreement);
  std::printf("18x5 DARE: residual SB02OD %.2e, doubling %.2e, relative gain difference %.2e\n",
              slicot.relative_residual, doubling.relative_residual, gain_error);
}

TEST(DareTest, UnstabilisableIsAnOutcome) {
  // Mode 2 is unstable (2.0) and not reachable from u.
  MatrixXd A(2, 2), B(2, 1);
  A << 0.5, 0, 0, 2.0;
  B << 1, 0;
  const MatrixXd Q = MatrixXd::Identity(2, 2);
  const MatrixXd R = MatrixXd::Identity(1, 1);
  for (DareMethod method : {DareMethod::kSlicot, DareMethod::kDoubling}) {
    const DareResult result = SolveDare(A, B, Q, R, method);
    EXPECT_NE(result.outcome, DareOutcome::kSuccess);
    EXPECT_FALSE(result.message.empty());
  }
}

TEST(DareTest, DimensionMismatchThrows) {
  EXPECT_THROW(SolveDare(MatrixXd::Identity(2, 2), MatrixXd::Ones(3, 1),
                         MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)),
               std::logic_error);
}

}  // namespace
}  // namespace shc::control
