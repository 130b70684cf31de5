#include "engine/control/lmi.h"

#include <thread>

#include <Eigen/LU>

#include <gtest/gtest.h>

#include "engine/control/csdp_backend.h"
#include "engine/control/dare.h"
#include "engine/common/random.h"
#include "tests/support/random_matrix.h"

#include <unsupported/Eigen/KroneckerProduct>

namespace shc::control {
namespace {

using test::RandomMatrix;

// CSDP stops at a relative duality gap of ~1e-8; the optimiser P is then accurate to about the
// square root of the gap in the worst direction for degenerate faces, but these problems have
// a unique, well-conditioned optimum: 1e-6 relative is the acceptance level.
constexpr double kValueAgreement = 1e-6;
// The gain K = X W^{-1} lies along the flattest direction of max tr W (the objective is
// insensitive to K at first order), so it is only as accurate as ~sqrt(gap): 1e-3 relative.
constexpr double kGainAgreement = 1e-3;

TEST(LmiTest, VectorizeMatchesBlockFunction) {
  LmiProblem problem;
  const SymVar P = problem.AddSymmetric("P", 3);
  const FullVar X = problem.AddFull("X", 2, 3);
  const DiagVar S = problem.AddDiagonal("S", 2);
  const ScalarVar t = problem.AddScalar("t");
  EXPECT_EQ(problem.num_unknowns(), 6 + 6 + 2 + 1);
  problem.AddLmi("block", 6, [=](const LmiValues& v) {
    MatrixXd F = MatrixXd::Zero(6, 6);
    F.block(0, 0, 3, 3) = v(P);
    F.block(0, 3, 3, 2) = v(X).transpose();
    F.block(3, 0, 2, 3) = v(X);
    F.block(3, 3, 2, 2) = v(S);
    F(5, 5) = v(t);
    return F;
  });
  problem.SetObjective([=](const LmiValues& v) { return v(P).trace() + 2.0 * v(t) + 1.0; });
  const VectorizedLmi vec = problem.Vectorize();
  EXPECT_EQ(vec.objective_constant, 1.0);
  EXPECT_EQ(vec.objective(P.offset), 1.0);   // P(0,0)
  EXPECT_EQ(vec.objective(P.offset + 1), 0.0);  // P(0,1)
  EXPECT_EQ(vec.objective(t.offset), 2.0);
  for (const VectorizedBlock::Entry& e : vec.blocks[0].entries) EXPECT_LE(e.row, e.col);
  EXPECT_EQ(ValidateForCsdp(vec), "");
}

TEST(LmiTest, NonAffineBlockIsAProgrammingError) {
  LmiProblem problem;
  const ScalarVar t = problem.AddScalar("t");
  problem.AddLmi("square", 1, [=](const LmiValues& v) {
    return MatrixXd::Constant(1, 1, v(t) * v(t));
  });
  EXPECT_THROW(problem.Vectorize(), std::logic_error);
}

TEST(LmiTest, LyapunovMatchesSteinEquation) {
  // min tr P  s.t.  P - A'PA - I >= 0,  P >= 1e-6 I.  Optimum: P = A'PA + I (Stein equation).
  RandomStream rng(7, 0, StreamId("lmi_test"));
  const int n = 4;
  MatrixXd A = RandomMatrix(rng, n, n);
  A *= 0.9 / SpectralRadius(A);
  // Stein solution by the Kronecker form vec(P) = (I - A'(x)A')^{-1} vec(I).
  const MatrixXd K = MatrixXd::Identity(n * n, n * n) -
                     Eigen::kroneckerProduct(A.transpose(), A.transpose()).eval();
  const VectorXd vec_p = K.lu().solve(Eigen::Map<const VectorXd>(
      MatrixXd::Identity(n, n).eval().data(), n * n));
  const MatrixXd P_exact = Eigen::Map<const MatrixXd>(vec_p.data(), n, n);

  LmiProblem problem;
  const SymVar P = problem.AddSymmetric("P", n);
  problem.AddLmi("stein", n, [=](const LmiValues& v) {
    return MatrixXd(v(P) - A.transpose() * v(P) * A - MatrixXd::Identity(n, n));
  });
  problem.AddLmi("positive", n, [=](const LmiValues& v) { return v(P); }, 1e-6);
  problem.SetObjective([=](const LmiValues& v) { return v(P).trace(); });
  const SdpResult result = SolveLmi(problem);
  ASSERT_EQ(result.status, SdpStatus::kOptimal) << result.message;
  const MatrixXd P_lmi = LmiValues(result.y)(P);
  EXPECT_LT((P_lmi - P_exact).norm() / P_exact.norm(), kValueAgreement);
  EXPECT_NEAR(result.objective, P_exact.trace(), kValueAgreement * P_exact.trace());
  ASSERT_EQ(result.margins.size(), 2u);
  EXPECT_GT(result.margins[1], 0.0);
}

// Discrete LQR as an LMI: max tr W  s.t.
//   [ W        (AW+BX)'  W Qh'   X' Rh' ]
//   [ AW+BX    W         0       0      ]  >= 0,    Q = Qh'Qh, R = Rh'Rh,
//   [ Qh W     0         I       0      ]
//   [ Rh X     0         0       I      ]
// Every feasible W = P^{-1} has P >= X_dare, so the optimum is W = X_dare^{-1}, K = X W^{-1}.
void CheckLqrLmi(int n, int m, std::uint64_t seed, bool print) {
  RandomStream rng(seed, 0, StreamId("lmi_lqr"));
  MatrixXd A = RandomMatrix(rng, n, n);
  A *= 1.1 / SpectralRadius(A);
  const MatrixXd B = RandomMatrix(rng, n, m);
  const MatrixXd Q = MatrixXd::Identity(n, n);
  const MatrixXd R = MatrixXd::Identity(m, m);
  const DareResult dare = SolveDare(A, B, Q, R);
  ASSERT_EQ(dare.outcome, DareOutcome::kSuccess);

  LmiProblem problem;
  const SymVar W = problem.AddSymmetric("W", n);
  const FullVar X = problem.AddFull("X", m, n);
  const int size = n + n + n + m;
  problem.AddLmi("lqr", size, [=](const LmiValues& v) {
    const MatrixXd w = v(W), x = v(X);
    const MatrixXd next = A * w + B * x;
    MatrixXd F = MatrixXd::Zero(size, size);
    F.block(0, 0, n, n) = w;
    F.block(n, 0, n, n) = next;
    F.block(2 * n, 0, n, n) = w;  // Qh = I
    F.block(3 * n, 0, m, n) = x;  // Rh = I
    F.block(n, n, n, n) = w;
    F.block(2 * n, 2 * n, n, n).setIdentity();
    F.block(3 * n, 3 * n, m, m).setIdentity();
    return MatrixXd(F.selfadjointView<Eigen::Lower>());
  });
  problem.SetObjective([=](const LmiValues& v) { return -v(W).trace(); });
  const SdpResult result = SolveLmi(problem);
  ASSERT_EQ(result.status, SdpStatus::kOptimal) << result.message;
  const LmiValues values(result.y);
  const MatrixXd w = values(W);
  const MatrixXd P = w.inverse();
  const MatrixXd K = values(X) * P;
  const double p_error = (P - dare.X).norm() / dare.X.norm();
  const double k_error = (K - dare.K).norm() / dare.K.norm();
  EXPECT_LT(p_error, kValueAgreement);
  EXPECT_LT(k_error, kGainAgreement);
  if (print) {
    std::printf("LQR as LMI, n=%d m=%d (%d unknowns): relErr P %.2e, relErr K %.2e, CSDP %d\n",
                n, m, problem.num_unknowns(), p_error, k_error, result.solver_code);
  }
}

TEST(LmiTest, DiscreteLqrMatchesDare) { CheckLqrLmi(6, 2, 11, true); }
TEST(LmiTest, DiscreteLqrMatchesDare18States) { CheckLqrLmi(18, 5, 12, true); }

TEST(LmiTest, InfeasibleLmiIsInfeasible) {
  // P >= I and P - A'PA >= I with rho(A) = 1.5: no Lyapunov matrix exists.
  MatrixXd A(2, 2);
  A << 1.5, 0.3, 0.0, 0.5;
  LmiProblem problem;
  const SymVar P = problem.AddSymmetric("P", 2);
  problem.AddLmi("lower", 2, [=](const LmiValues& v) {
    return MatrixXd(v(P) - MatrixXd::Identity(2, 2));
  });
  problem.AddLmi("decrease", 2, [=](const LmiValues& v) {
    return MatrixXd(v(P) - A.transpose() * v(P) * A - MatrixXd::Identity(2, 2));
  });
  const SdpResult result = SolveLmi(problem);
  EXPECT_EQ(result.status, SdpStatus::kInfeasible) << ToString(result.status) << ": "
                                                   << result.message;
}

TEST(LmiTest, MalformedProblemsAreRejectedAndTheProcessSurvives) {
  {  // An unknown that appears in no block: CSDP would exit(206).
    LmiProblem problem;
    const ScalarVar t = problem.AddScalar("t");
    problem.AddScalar("unused");
    problem.AddLmi("t", 1, [=](const LmiValues& v) { return MatrixXd::Constant(1, 1, v(t)); });
    const SdpResult result = SolveLmi(problem);
    EXPECT_EQ(result.status, SdpStatus::kInvalidProblem);
    EXPECT_NE(result.message.find("unused"), std::string::npos) << result.message;
    EXPECT_EQ(result.solver_code, -1);
  }
  {  // No unknowns at all (m = 0).
    LmiProblem problem;
    problem.AddLmi("const", 1, [](const LmiValues&) { return MatrixXd::Identity(1, 1); });
    EXPECT_EQ(SolveLmi(problem).status, SdpStatus::kInvalidProblem);
  }
  {  // Linearly dependent unknowns (only a + b appears).
    LmiProblem problem;
    const ScalarVar a = problem.AddScalar("a");
    const ScalarVar b = problem.AddScalar("b");
    problem.AddLmi("sum", 1, [=](const LmiValues& v) {
      return MatrixXd::Constant(1, 1, v(a) + v(b) - 1.0);
    });
    problem.SetObjective([=](const LmiValues& v) { return v(a) + v(b); });
    const SdpResult result = SolveLmi(problem);
    EXPECT_EQ(result.status, SdpStatus::kInvalidProblem);
    EXPECT_NE(result.message.find("linearly dependent"), std::string::npos) << result.message;
  }
  // Hand-made vectorised data with the errors CSDP exits on.
  VectorizedLmi base;
  base.num_unknowns = 1;
  base.objective = VectorXd::Ones(1);
  base.unknown_names = {"x"};
  VectorizedBlock block;
  block.name = "b";
  block.size = 2;
  block.constant = -MatrixXd::Identity(2, 2);
  block.entries = {{0, 0, 0, 1.0}, {0, 1, 1, 1.0}};
  base.blocks = {block};
  ASSERT_EQ(ValidateForCsdp(base), "");
  {
    VectorizedLmi bad = base;
    bad.blocks[0].entries.push_back({0, 1, 1, 2.0});
    EXPECT_EQ(SolveVectorizedLmi(bad).status, SdpStatus::kInvalidProblem);
    EXPECT_NE(ValidateForCsdp(bad).find("duplicate"), std::string::npos);
  }
  {
    VectorizedLmi bad = base;
    bad.blocks[0].entries.push_back({0, 1, 0, 2.0});  // lower triangle
    EXPECT_EQ(SolveVectorizedLmi(bad).status, SdpStatus::kInvalidProblem);
  }
  {
    VectorizedLmi bad = base;
    bad.blocks[0].constant(0, 1) = 0.5;  // C not symmetric
    EXPECT_EQ(SolveVectorizedLmi(bad).status, SdpStatus::kInvalidProblem);
  }
  // ... and the process is still here and can solve the valid one: min x s.t. x I >= I.
  const SdpResult ok = SolveVectorizedLmi(base);
  ASSERT_EQ(ok.status, SdpStatus::kOptimal) << ok.message;
  EXPECT_NEAR(ok.y(0), 1.0, kValueAgreement);
}

TEST(LmiTest, SilentAndSerialisedAcrossThreads) {
  auto solve = [](double scale, double* out) {
    LmiProblem problem;
    const SymVar P = problem.AddSymmetric("P", 3);
    MatrixXd A = MatrixXd::Identity(3, 3) * 0.5;
    A(0, 1) = scale;
    problem.AddLmi("stein", 3, [=](const LmiValues& v) {
      return MatrixXd(v(P) - A.transpose() * v(P) * A - MatrixXd::Identity(3, 3));
    });
    problem.SetObjective([=](const LmiValues& v) { return v(P).trace(); });
    for (int i = 0; i < 5; ++i) *out = SolveLmi(problem).objective;
  };
  double serial = 0.0, a = 0.0, b = 0.0;
  testing::internal::CaptureStdout();
  solve(0.3, &serial);
  std::thread t1(solve, 0.3, &a);
  std::thread t2(solve, 0.7, &b);
  t1.join();
  t2.join();
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(printed, "");
  EXPECT_EQ(a, serial);  // bit-identical under the mutex
  EXPECT_GT(b, 0.0);
}

}  // namespace
}  // namespace shc::control
