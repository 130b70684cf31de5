#include "engine/control/helicopter_synthesis.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "engine/control/dare.h"
#include "tests/support/shared_fixtures.h"

namespace shc::control {
namespace {

// The acceptance test: 10^5 boundary points, one saturated step, stay in S.
constexpr int kBoundarySamples = 100000;
// V(x+) <= 1 + this: the decrease LMI is imposed with a 1e-6 margin (half re-verified), so a
// genuine design has slack far above round-off.
constexpr double kInvarianceTolerance = 1e-7;
// Allowed excess of the inclusion |(K-G)_i x| <= u0_i on S (the solver's feasibility level).
constexpr double kInclusionTolerance = 1e-6;
// The hover trim servos of the X-Cell 60 (docs/model.md), to 1e-3.
constexpr double kTrimServoTolerance = 1e-3;

class HelicopterSynthesisTest : public ::testing::Test {
 protected:
  static const HelicopterDesignBasis& basis() { return test::DefaultHoverDesignBasis(); }
};

// Re-checks a design with our own code, independently of anti_windup.cc's checks.
void ExpectCertified(const HelicopterSynthesis& s, std::uint64_t seed) {
  const AntiWindupResult& r = s.result;
  ASSERT_EQ(r.outcome, AntiWindupOutcome::kSuccess) << r.message;
  const int N = s.system.num_states();
  ASSERT_EQ(r.K.rows(), 5);
  ASSERT_EQ(r.K.cols(), 18);
  // P > 0 and P = W^-1.
  const Eigen::LLT<MatrixXd> llt(r.P);
  ASSERT_EQ(llt.info(), Eigen::Success);
  EXPECT_LT((r.P * r.W - MatrixXd::Identity(N, N)).cwiseAbs().maxCoeff(), 1e-6);
  // Every LMI block re-evaluated by the backend is non-negative (up to the verified margin).
  for (std::size_t b = 0; b < r.certificate.block_margins.size(); ++b) {
    EXPECT_GT(r.certificate.block_margins[b], -1e-9) << r.certificate.block_names[b];
  }
  // rho(A + BK) < 1 by our own eigenvalues.
  const Eigen::EigenSolver<MatrixXd> eig(s.system.A + s.system.B * r.K, false);
  EXPECT_LT(eig.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  // S inside the region where the sector condition holds: max over S of |(K-G)_i x| =
  // sqrt((K-G)_i W (K-G)_i').
  for (int i = 0; i < 5; ++i) {
    const Eigen::RowVectorXd d = r.K.row(i) - r.G.row(i);
    EXPECT_LE(std::sqrt(d * r.W * d.transpose()), s.saturation_levels(i) * (1 + kInclusionTolerance));
  }
  // Reference set inside S: N Wr N' <= W with N the output embedding.
  MatrixXd gap = r.W;
  gap.topLeftCorner(3, 3) -= r.Wr.topLeftCorner(3, 3);
  gap.block(0, 8, 3, 1) -= r.Wr.block(0, 3, 3, 1);
  gap.block(8, 0, 1, 3) -= r.Wr.block(3, 0, 1, 3);
  gap(8, 8) -= r.Wr(3, 3);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> gap_eig(gap, Eigen::EigenvaluesOnly);
  EXPECT_GT(gap_eig.eigenvalues().minCoeff(), -1e-9);
  // 10^5 boundary points, one step of the saturated loop (a seed of our own).
  RandomStream rng(seed, 1, StreamId("helicopter_test"));
  const SampledCheck check = CheckSampledInvariance(s.system, ChapterWeights(), r.K, r.Ec, r.P,
                                                    s.saturation_levels, kBoundarySamples,
                                                    kInvarianceTolerance, rng);
  EXPECT_EQ(check.num_violations, 0);
  EXPECT_LE(check.max_next_value, 1.0 + kInvarianceTolerance);
  EXPECT_LE(check.max_decrease_excess, kInvarianceTolerance);
  std::printf("  eta %.6g lambda %.6g, CSDP code %d, rho %.6f, max inclusion %.4f, "
              "saturating share %.4f, max V(x+) %.6f\n",
              r.eta, r.lambda, r.solver_code, r.certificate.spectral_radius,
              r.certificate.max_inclusion, check.saturating_share, check.max_next_value);
}

double LargestSemiAxis(const MatrixXd& shape_inverse) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(shape_inverse, Eigen::EigenvaluesOnly);
  return std::sqrt(eig.eigenvalues().maxCoeff());
}

TEST_F(HelicopterSynthesisTest, HeadroomFollowsTheTrimServos) {
  ASSERT_TRUE(basis().trim_converged);
  VectorXd expected(5);
  expected << 0.364, 0.352, 0.358, 0.208, 0.0;
  EXPECT_LT((basis().trim_servos.cwiseAbs() - expected).cwiseAbs().maxCoeff(), kTrimServoTolerance);
  const Headroom healthy =
      SaturationHeadroom(basis().trim_servos, VectorXd::Ones(5), VectorXd::Zero(5));
  EXPECT_TRUE(healthy.holdable);
  EXPECT_LT((healthy.levels - (VectorXd::Ones(5) - basis().trim_servos.cwiseAbs()))
                .cwiseAbs().maxCoeff(), 1e-15);
  // Left at λ = 0.6, ū = 0: v_eq = s / 0.6.
  VectorXd lambda = VectorXd::Ones(5);
  lambda(0) = 0.6;
  const Headroom faulty = SaturationHeadroom(basis().trim_servos, lambda, VectorXd::Zero(5));
  EXPECT_NEAR(faulty.levels(0), 1.0 - basis().trim_servos(0) / 0.6, 1e-15);
  // The grid cell [0.6, 0.65] x [0, 0.05] is worst at λ = 0.6, ū = 0 (s > 0 decreases with ū).
  const Headroom cell =
      SaturationHeadroom(basis().trim_servos, lambda, VectorXd::Zero(5), 0.05, 0.05);
  EXPECT_NEAR(cell.levels(0), faulty.levels(0), 1e-15);
  // Too little effectiveness: not holdable, not a throw.
  lambda(0) = 0.3;
  EXPECT_FALSE(SaturationHeadroom(basis().trim_servos, lambda, VectorXd::Zero(5)).holdable);
}

TEST_F(HelicopterSynthesisTest, Theorem2OnTheHelicopterIsVerified) {
  const HelicopterSynthesis healthy = SynthesizeHelicopter(basis(), HelicopterSynthesisRequest{});
  std::printf("fault-free Theorem 2:\n");
  ExpectCertified(healthy, 101);
  EXPECT_FALSE(healthy.theorem3);
  EXPECT_EQ(healthy.result.lqr_outcome, DareOutcome::kSuccess);
  EXPECT_EQ(healthy.result.lqr_K.rows(), 5);

  HelicopterSynthesisRequest post_fault;
  post_fault.effectiveness = VectorXd::Ones(5);
  post_fault.effectiveness(0) = 0.6;
  const HelicopterSynthesis faulty = SynthesizeHelicopter(basis(), post_fault);
  std::printf("post-fault (left, λ = 0.6) Theorem 2:\n");
  ExpectCertified(faulty, 202);
  // The post-fault model has less authority and less headroom: a smaller guaranteed reference
  // ball (larger η) and a smaller reachable set along its largest axis.
  EXPECT_GT(faulty.result.eta, healthy.result.eta);
  EXPECT_LT(faulty.saturation_levels(0), healthy.saturation_levels(0));
  EXPECT_LT(LargestSemiAxis(faulty.result.Wr.topLeftCorner(3, 3)),
            LargestSemiAxis(healthy.result.Wr.topLeftCorner(3, 3)));
  std::printf("reachable-set position semi-axis (max): %.4f m healthy, %.4f m post-fault\n",
              LargestSemiAxis(healthy.result.Wr.topLeftCorner(3, 3)),
              LargestSemiAxis(faulty.result.Wr.topLeftCorner(3, 3)));
}

TEST_F(HelicopterSynthesisTest, Theorem3KeepsThePositionProjectionInTheClearanceBall) {
  HelicopterSynthesisRequest request;
  request.obstacle_clearance_m = 1.0;
  const HelicopterSynthesis s = SynthesizeHelicopter(basis(), request);
  std::printf("Theorem 3, clearance 1 m:\n");
  ExpectCertified(s, 303);
  EXPECT_TRUE(s.theorem3);
  // Projection of S on the positions: shape inverse = W's position block.
  EXPECT_LE(LargestSemiAxis(s.result.W.topLeftCorner(3, 3)), 1.0 + 1e-6);
}

TEST_F(HelicopterSynthesisTest, ImpossibleRequestsAreOutcomesNotCrashes) {
  HelicopterSynthesisRequest zero;
  zero.obstacle_clearance_m = 0.0;
  EXPECT_EQ(SynthesizeHelicopter(basis(), zero).result.outcome,
            AntiWindupOutcome::kInfeasibleSynthesis);
  HelicopterSynthesisRequest weak;
  weak.effectiveness = VectorXd::Ones(5);
  weak.effectiveness(1) = 0.2;  // v_eq = 0.352 / 0.2 > 1: trim not holdable
  const HelicopterSynthesis s = SynthesizeHelicopter(basis(), weak);
  EXPECT_EQ(s.result.outcome, AntiWindupOutcome::kInfeasibleSynthesis);
  EXPECT_FALSE(s.result.message.empty());
}

}  // namespace
}  // namespace shc::control
