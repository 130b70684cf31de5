#include "engine/control/anti_windup.h"

#include <cmath>
#include <cstdint>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include "engine/common/random.h"
#include "engine/control/dare.h"
#include "tests/support/random_matrix.h"

namespace shc::control {
namespace {

using test::RandomMatrix;

// Boundary points sampled by the acceptance test.
constexpr int kBoundarySamples = 100000;
// A boundary point "stays in S" if V(x+) <= 1 + this: the LMI was imposed with a 1e-6
// margin and verified at half of it, so genuine designs have slack far above round-off.
constexpr double kInvarianceTolerance = 1e-7;
// A flipped compensator must push clearly out of S, not by round-off.
constexpr double kClearViolation = 1e-4;
// "Sizeable share" of S's boundary in the saturated region.
constexpr double kSizeableSaturatingShare = 0.15;

struct Plant {
  MatrixXd Ah, Bh, Ch;
};

constexpr double kTs = 0.02;  // sample time of the test plants [s]

// 4 states, 2 inputs, 2 outputs: two coupled second-order modes with stiffnesses a21 and a43
// (unstable for a > 0), Euler-discretised at kTs.
Plant CoupledPlant(double a21, double a43) {
  MatrixXd Ac(4, 4), Bc(4, 2), Ch(2, 4);
  Ac << 0, 1, 0, 0,
        a21, -0.2, 0.3, 0,
        0, 0, 0, 1,
        0.2, 0, a43, -0.3;
  Bc << 0, 0,
        1.0, 0.2,
        0, 0,
        0.1, 1.0;
  Ch << 1, 0, 0, 0,
        0, 0, 1, 0;
  return {MatrixXd::Identity(4, 4) + kTs * Ac, kTs * Bc, Ch};
}

// Open-loop eigenvalues outside the unit circle.
Plant SmallPlant() { return CoupledPlant(1.5, 2.0); }

ExtendedSystem SmallSystem() {
  const Plant plant = SmallPlant();
  return BuildExtendedSystem(plant.Ah, plant.Bh, plant.Ch, 0.02);
}

LqrWeights Weights(int N, int m, double qx, double qu) {
  return {qx * MatrixXd::Identity(N, N), qu * MatrixXd::Identity(m, m)};
}

void ExpectVerified(const AntiWindupResult& r) {
  ASSERT_EQ(r.outcome, AntiWindupOutcome::kSuccess) << r.message;
  const Certificate& c = r.certificate;
  for (std::size_t b = 0; b < c.block_margins.size(); ++b)
    EXPECT_GT(c.block_margins[b], -1e-8) << c.block_names[b];
  EXPECT_LT(c.spectral_radius, 1.0);
  EXPECT_LE(c.max_inclusion, 1.0 + 1e-6);
  EXPECT_LE(c.max_reference_excess, 1e-6);
  EXPECT_EQ(c.sampled.num_violations, 0);
  EXPECT_LE(c.sampled.max_next_value, 1.0 + kInvarianceTolerance);
  EXPECT_LE(c.sampled.max_decrease_excess, kInvarianceTolerance);
}

void Report(const char* name, const AntiWindupResult& r) {
  std::printf("%s: %s eta=%.6g lambda=%.6g rho=%.4f max_incl=%.6f sat_share=%.3f "
              "maxV+=%.6f max_dec=%.3e CSDP=%d |Ec|=%.3g\n",
              name, ToString(r.outcome), r.eta, r.lambda, r.certificate.spectral_radius,
              r.certificate.max_inclusion, r.certificate.sampled.saturating_share,
              r.certificate.sampled.max_next_value, r.certificate.sampled.max_decrease_excess,
              r.solver_code, r.Ec.norm());
}

// Theorem 2 on kBoundarySamples boundary points, reported under `name`.
AntiWindupResult Theorem2(const ExtendedSystem& sys, const LqrWeights& weights, const char* name) {
  AntiWindupOptions options;
  options.num_samples = kBoundarySamples;
  AntiWindupResult r = SynthesizeTheorem2(sys, weights, options);
  Report(name, r);
  return r;
}

// The sampled invariance check of r's design with the compensator's sign flipped (−Ec), on
// kBoundarySamples points drawn from RandomStream(seed, 0, "flip").
SampledCheck FlippedCompensatorCheck(const ExtendedSystem& sys, const LqrWeights& weights,
                                     const AntiWindupResult& r, std::uint64_t seed) {
  RandomStream rng(seed, 0, StreamId("flip"));
  return CheckSampledInvariance(sys, weights, r.K, -r.Ec, r.P, VectorXd::Ones(2), kBoundarySamples,
                                kInvarianceTolerance, rng);
}

TEST(AntiWindupTest, ExtendedSystemSigns) {
  const ExtendedSystem sys = SmallSystem();
  EXPECT_EQ(sys.num_states(), 6);
  // e+ = e + Ts(ref - Ch xh) - Ts Ec phi: check one step by hand.
  VectorXd x = VectorXd::Zero(6);
  x(0) = 0.5;  // px
  x(4) = 0.1;  // e1
  MatrixXd Ec = MatrixXd::Zero(2, 2);
  Ec(0, 0) = 3.0;
  VectorXd v(2);
  v << 1.5, 0.0;  // saturates input 1 by 0.5
  const VectorXd ref = (VectorXd(2) << 0.2, -0.1).finished();
  const VectorXd next = sys.Step(x, v, VectorXd::Ones(2), Ec, VectorXd::Zero(2), ref);
  EXPECT_NEAR(next(4), 0.1 + 0.02 * (0.2 - 0.5) - 0.02 * 3.0 * 0.5, 1e-15);
  EXPECT_NEAR(next(5), 0.02 * (-0.1 - 0.0), 1e-15);
}

TEST(AntiWindupTest, Theorem2SmallPlantCertificate) {
  const ExtendedSystem sys = SmallSystem();
  const AntiWindupResult r = Theorem2(sys, Weights(6, 2, 0.1, 0.1), "thm2 small");
  ExpectVerified(r);
  EXPECT_EQ(r.certificate.sampled.num_samples, kBoundarySamples);
  EXPECT_EQ(r.lqr_outcome, DareOutcome::kSuccess);
  EXPECT_EQ(r.lqr_K.rows(), 2);
}

// Weakly unstable variant (open-loop poles at s = +0.04): the region where saturation is
// tolerable is then large compared with the linear region, so with small weights much of S
// lies beyond the saturation limits and the compensator is what keeps S invariant.
ExtendedSystem WeaklyUnstableSystem() {
  const Plant p = CoupledPlant(0.01, 0.01);
  return BuildExtendedSystem(p.Ah, p.Bh, p.Ch, kTs);
}

TEST(AntiWindupTest, SaturatingBoundaryInvariantAndEcSignMatters) {
  const ExtendedSystem sys = WeaklyUnstableSystem();
  ASSERT_GT(SpectralRadius(sys.A.topLeftCorner(4, 4)), 1.0);
  const LqrWeights weights = Weights(6, 2, 1e-4, 1e-4);  // weights scaled down
  const AntiWindupResult r = Theorem2(sys, weights, "thm2 weakly unstable, weights 1e-4");
  ExpectVerified(r);
  std::printf("saturating share of S's boundary: %.1f %% of %d points; all stay in S\n",
              100.0 * r.certificate.sampled.saturating_share, kBoundarySamples);
  EXPECT_GT(r.certificate.sampled.saturating_share, kSizeableSaturatingShare);

  const SampledCheck flipped = FlippedCompensatorCheck(sys, weights, r, 1);
  std::printf("Ec sign flipped: %d/%d boundary points leave S, max V(x+) = %.4f\n",
              flipped.num_violations, flipped.num_samples, flipped.max_next_value);
  EXPECT_GT(flipped.num_violations, 0);
  EXPECT_GT(flipped.max_next_value, 1.0 + kClearViolation);
  EXPECT_GT(flipped.max_decrease_excess, kClearViolation);
}

TEST(AntiWindupTest, HighGainSaturatingDesignNeedsItsCompensator) {
  // Larger state weight and input authority: over a third of S's boundary saturates. The
  // cost rows leave slack in V(x+) <= 1, so a flipped Ec shows up in the certified decrease
  // V(x+) - V(x) + x'Qx x + v'Qu v <= 0 rather than in the exit from S.
  Plant plant = SmallPlant();
  MatrixXd Ac = (plant.Ah - MatrixXd::Identity(4, 4)) / 0.02;
  Ac(1, 0) = 0.5;
  Ac(3, 2) = 0.5;
  const ExtendedSystem sys = BuildExtendedSystem(MatrixXd::Identity(4, 4) + 0.02 * Ac,
                                                 3.0 * plant.Bh, plant.Ch, 0.02);
  const LqrWeights weights = Weights(6, 2, 1.0, 1e-4);
  const AntiWindupResult r = Theorem2(sys, weights, "thm2 high gain");
  ExpectVerified(r);
  std::printf("saturating share of S's boundary: %.1f %%\n",
              100.0 * r.certificate.sampled.saturating_share);
  EXPECT_GT(r.certificate.sampled.saturating_share, kSizeableSaturatingShare);
  const SampledCheck flipped = FlippedCompensatorCheck(sys, weights, r, 2);
  std::printf("Ec sign flipped: max decrease excess %.3e (certified <= 0)\n",
              flipped.max_decrease_excess);
  EXPECT_GT(flipped.max_decrease_excess, kClearViolation);
}

TEST(AntiWindupTest, Theorem3ObstacleBoundAndReferenceSet) {
  const ExtendedSystem sys = SmallSystem();
  AntiWindupOptions options;
  options.num_samples = 20000;
  const LqrWeights weights = Weights(6, 2, 0.1, 0.1);
  const AntiWindupResult free_design = SynthesizeTheorem2(sys, weights, options);
  ASSERT_EQ(free_design.outcome, AntiWindupOutcome::kSuccess) << free_design.message;
  // Obstacle: the projection of S on the two output (position) states must stay inside a
  // ball of radius c, half of the unconstrained design's extent.
  const MatrixXd L = sys.C;
  const double extent = std::sqrt((L * free_design.W * L.transpose()).eigenvalues().real().maxCoeff());
  const double clearance = 0.5 * extent;
  Theorem3Request request;
  request.obstacle_selection = L;
  request.obstacle_W0 = clearance * clearance * MatrixXd::Identity(2, 2);
  request.reference_shape = MatrixXd::Identity(2, 2);
  const AntiWindupResult r = SynthesizeTheorem3(sys, weights, request, options);
  Report("thm3 obstacle", r);
  ExpectVerified(r);
  const MatrixXd projected = L * r.W * L.transpose();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(request.obstacle_W0 - projected);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-8);
  EXPECT_GT(r.lambda, 0.0);
  // Qr = Wr^{-1}, and the ball {|ref| <= 1/sqrt(lambda)} lies in the reference set.
  EXPECT_LT((r.Qr * r.Wr - MatrixXd::Identity(2, 2)).norm(), 1e-8);
  const Eigen::SelfAdjointEigenSolver<MatrixXd> q(r.Qr);
  EXPECT_LE(q.eigenvalues().maxCoeff(), r.lambda * (1.0 + 1e-6));
}

TEST(AntiWindupTest, ImpossibleRequestIsInfeasibleSynthesis) {
  const ExtendedSystem sys = SmallSystem();
  AntiWindupOptions options;
  options.num_samples = 1000;
  Theorem3Request request;
  request.eta = 1.0;  // reference ball of radius 1 required ...
  request.obstacle_selection = sys.C;  // ... inside a position ball of radius 0.1
  request.obstacle_W0 = 0.01 * MatrixXd::Identity(2, 2);
  const AntiWindupResult r = SynthesizeTheorem3(sys, Weights(6, 2, 0.1, 0.1), request, options);
  EXPECT_EQ(r.outcome, AntiWindupOutcome::kInfeasibleSynthesis);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.K.size(), 0);
  std::printf("impossible request: %s (%s)\n", ToString(r.outcome), r.message.c_str());
  // The caller goes on: the plain LQR of the same system is still reported.
  EXPECT_EQ(r.lqr_outcome, DareOutcome::kSuccess);
}

TEST(AntiWindupTest, RealisticSize14Plus4StatesFiveInputs) {
  // Random but seeded: 14 plant states, 5 inputs, outputs = states {0, 1, 2, 8} (as px, py,
  // pz, psi), with the chapter's weights (seed §7.2, Eq. E131).
  RandomStream rng(4, 0, StreamId("aw_realistic"));
  const int n = 14, m = 5;
  const double ts = 0.02;
  MatrixXd Ac = 0.6 * RandomMatrix(rng, n, n) / std::sqrt(n) - 0.3 * MatrixXd::Identity(n, n);
  for (int i : {0, 1, 2, 8}) {  // pure integrators of a "velocity" state, as positions
    Ac.row(i).setZero();
    Ac(i, (i + 3) % n) = 1.0;
  }
  const MatrixXd Bc = RandomMatrix(rng, n, m);
  MatrixXd Ch = MatrixXd::Zero(4, n);
  Ch(0, 0) = Ch(1, 1) = Ch(2, 2) = Ch(3, 8) = 1.0;
  const MatrixXd Ah = MatrixXd::Identity(n, n) + ts * Ac;
  const ExtendedSystem sys = BuildExtendedSystem(Ah, ts * Bc, Ch, ts);
  ASSERT_EQ(sys.num_states(), 18);
  ASSERT_GT(SpectralRadius(Ah), 1.0);  // open-loop unstable
  VectorXd qx(18), qu(5);
  qx << 0, 0, 0, 0.01, 0.01, 0.01, 3, 1, 0.02, 0, 0, 0, 0.1, 0.1, 0.001, 0.001, 0.003, 0.01;
  qu << 1, 1, 1, 0.5, 0.1;
  const LqrWeights weights{qx.asDiagonal(), qu.asDiagonal()};
  const AntiWindupResult r = Theorem2(sys, weights, "thm2 14+4 states, 5 inputs");
  std::printf("solver converged: %s (%s)\n", r.solver_converged ? "yes" : "no", r.message.c_str());
  ExpectVerified(r);
  EXPECT_EQ(r.K.rows(), 5);
  EXPECT_EQ(r.K.cols(), 18);
  EXPECT_EQ(r.Ec.rows(), 4);
  EXPECT_EQ(r.Ec.cols(), 5);
  ASSERT_EQ(r.lqr_outcome, DareOutcome::kSuccess);
  std::printf("lqr_K vs LMI K: relative difference %.3f\n",
              (r.lqr_K - r.K).norm() / r.lqr_K.norm());
}

}  // namespace
}  // namespace shc::control
