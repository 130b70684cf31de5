#include "engine/control/dare.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "engine/common/check.h"

// SLICOT 5.0 SB02OD (Fortran 77, gfortran calling convention: every argument by reference,
// CHARACTER lengths appended as hidden size_t arguments, LOGICAL is a 4-byte int).
extern "C" void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo,
                        const char* jobl, const char* sort, const int* n, const int* m,
                        const int* p, const double* a, const int* lda, const double* b,
                        const int* ldb, const double* q, const int* ldq, const double* r,
                        const int* ldr, const double* l, const int* ldl, double* rcond,
                        double* x, const int* ldx, double* alfar, double* alfai, double* beta,
                        double* s, const int* lds, double* t, const int* ldt, double* u,
                        const int* ldu, const double* tol, int* iwork, double* dwork,
                        const int* ldwork, int* bwork, int* info, std::size_t dico_len,
                        std::size_t jobb_len, std::size_t fact_len, std::size_t uplo_len,
                        std::size_t jobl_len, std::size_t sort_len);

namespace shc::control {
namespace {

// A solution is accepted only if its recomputed relative residual is below this: the two
// solvers reach ~1e-13 on well-conditioned problems; 1e-8 leaves room for ill-conditioning
// while rejecting a wrong branch (whose residual is O(1)).
constexpr double kAcceptResidual = 1e-8;
// Doubling stops when successive iterates agree to this relative accuracy (quadratic
// convergence: one more step after reaching it gains nothing).
constexpr double kDoublingTolerance = 1e-14;
constexpr int kDoublingMaxIterations = 100;

bool AllFinite(const Eigen::Ref<const MatrixXd>& M) { return M.allFinite(); }

void CheckInputs(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                 const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R) {
  const Eigen::Index n = A.rows();
  SHC_CHECK(n > 0 && A.cols() == n) << "A must be square and non-empty, got " << A.rows()
                                    << "x" << A.cols();
  SHC_CHECK(B.rows() == n && B.cols() > 0) << "B must be " << n << "xm, got " << B.rows() << "x"
                                           << B.cols();
  SHC_CHECK(Q.rows() == n && Q.cols() == n) << "Q must be " << n << "x" << n;
  SHC_CHECK(R.rows() == B.cols() && R.cols() == B.cols()) << "R must be " << B.cols() << "x"
                                                          << B.cols();
  SHC_CHECK(AllFinite(A) && AllFinite(B) && AllFinite(Q) && AllFinite(R))
      << "non-finite entry in A, B, Q or R";
  const double q_scale = std::max(1.0, Q.norm());
  const double r_scale = std::max(1.0, R.norm());
  SHC_CHECK((Q - Q.transpose()).norm() <= 1e-12 * q_scale) << "Q must be symmetric";
  SHC_CHECK((R - R.transpose()).norm() <= 1e-12 * r_scale) << "R must be symmetric";
  const Eigen::LLT<MatrixXd> llt(R);
  SHC_CHECK(llt.info() == Eigen::Success) << "R must be positive definite";
}

MatrixXd GainFromX(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                   const Eigen::Ref<const MatrixXd>& R, const Eigen::Ref<const MatrixXd>& X) {
  const MatrixXd BtX = B.transpose() * X;
  const MatrixXd S = R + BtX * B;
  return -S.ldlt().solve(BtX * A);
}

// Fills K, spectral radius and residual from X and classifies the outcome.
DareResult Finish(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                  const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R,
                  MatrixXd X, const char* solver) {
  DareResult result;
  X = 0.5 * (X + X.transpose()).eval();
  if (!X.allFinite()) {
    result.outcome = DareOutcome::kNumericalFailure;
    result.message = std::string(solver) + ": non-finite solution";
    return result;
  }
  result.X = X;
  result.K = GainFromX(A, B, R, X);
  result.spectral_radius = SpectralRadius(A + B * result.K);
  result.relative_residual = DareRelativeResidual(A, B, Q, R, X);
  if (!(result.spectral_radius < 1.0)) {
    result.outcome = DareOutcome::kNoStabilizingSolution;
    result.message = std::string(solver) + ": closed loop not stable, rho(A+BK) = " +
                     std::to_string(result.spectral_radius);
  } else if (!(result.relative_residual <= kAcceptResidual)) {
    result.outcome = DareOutcome::kNumericalFailure;
    result.message = std::string(solver) + ": relative residual " +
                     std::to_string(result.relative_residual) + " too large";
  } else {
    result.outcome = DareOutcome::kSuccess;
  }
  return result;
}

DareResult SolveSlicot(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                       const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R) {
  const int n = static_cast<int>(A.rows());
  const int m = static_cast<int>(B.cols());
  const int p = 0;  // not referenced for FACT = 'N'
  // Column-major copies (Eigen's default storage is column-major, as Fortran expects).
  const MatrixXd a = A, b = B, q = Q, r = R;
  const MatrixXd l = MatrixXd::Zero(n, m);  // JOBL = 'Z': not referenced
  MatrixXd x(n, n);
  std::vector<double> alfar(2 * n), alfai(2 * n), beta(2 * n);
  const int lds = 2 * n + m;
  const int ldt = 2 * n + m;
  const int ldu = 2 * n;
  std::vector<double> s(static_cast<std::size_t>(lds) * (2 * n + m));
  std::vector<double> t(static_cast<std::size_t>(ldt) * (2 * n));
  std::vector<double> u(static_cast<std::size_t>(ldu) * (2 * n));
  std::vector<int> iwork(std::max({1, m, 2 * n}));
  // The documented minimum is max(7(2n+1)+16, 16n, 2n+m, 3m); SLICOT's own notes say it can
  // be too small for DGGES with large n, so give generous room.
  const int ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) + 64 * (2 * n + m);
  std::vector<double> dwork(ldwork);
  std::vector<int> bwork(2 * n);
  const double tol = 0.0;  // default: machine epsilon
  double rcond = 0.0;
  int info = 0;
  const int lda = n, ldb = n, ldq = n, ldr = m, ldl = n, ldx = n;
  sb02od_("D", "B", "N", "U", "Z", "S", &n, &m, &p, a.data(), &lda, b.data(), &ldb, q.data(),
          &ldq, r.data(), &ldr, l.data(), &ldl, &rcond, x.data(), &ldx, alfar.data(),
          alfai.data(), beta.data(), s.data(), &lds, t.data(), &ldt, u.data(), &ldu, &tol,
          iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1, 1, 1, 1, 1, 1);
  if (info != 0) {
    DareResult result;
    // INFO = 5: the stable deflating subspace does not have dimension n (eigenvalues on or
    // near the unit circle, (A,B) not stabilisable or (Q,A) not detectable on the circle).
    result.outcome = info == 5 || info == 4 ? DareOutcome::kNoStabilizingSolution
                                            : DareOutcome::kNumericalFailure;
    result.message = "SB02OD INFO = " + std::to_string(info);
    return result;
  }
  return Finish(A, B, Q, R, std::move(x), "SB02OD");
}

// Structure-preserving doubling (SDA-1). With G = B R^{-1} B', H = Q:
//   W_k = I + G_k H_k,  A_{k+1} = A_k W_k^{-1} A_k,  G_{k+1} = G_k + A_k W_k^{-1} G_k A_k',
//   H_{k+1} = H_k + A_k' H_k W_k^{-1} A_k;   H_k -> X quadratically when X is stabilising.
DareResult SolveDoubling(const Eigen::Ref<const MatrixXd>& A,
                         const Eigen::Ref<const MatrixXd>& B,
                         const Eigen::Ref<const MatrixXd>& Q,
                         const Eigen::Ref<const MatrixXd>& R) {
  const Eigen::Index n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  MatrixXd Ak = A;
  MatrixXd Gk = B * R.llt().solve(B.transpose());
  Gk = 0.5 * (Gk + Gk.transpose()).eval();
  MatrixXd Hk = Q;
  for (int iteration = 0; iteration < kDoublingMaxIterations; ++iteration) {
    const Eigen::PartialPivLU<MatrixXd> lu(I + Gk * Hk);


    const MatrixXd WinvA = lu.solve(Ak);
    const MatrixXd WinvG = lu.solve(Gk);
    const MatrixXd Hnext = Hk + Ak.transpose() * (Hk * WinvA);
    const MatrixXd Gnext = Gk + Ak * WinvG * Ak.transpose();
    const MatrixXd Anext = Ak * WinvA;
    const double change = (Hnext - Hk).norm();
    Hk = 0.5 * (Hnext + Hnext.transpose());
    Gk = 0.5 * (Gnext + Gnext.transpose());
    Ak = Anext;
    if (!Hk.allFinite() || !Ak.allFinite()) break;
    if (change <= kDoublingTolerance * std::max(1.0, Hk.norm())) {
      return Finish(A, B, Q, R, Hk, "doubling");
    }
  }
  DareResult result;
  result.outcome = DareOutcome::kNoStabilizingSolution;
  result.message = "doubling did not converge (no stabilising solution or eigenvalues on the "
                   "unit circle)";
  return result;
}

}  // namespace

const char* ToString(DareOutcome outcome) { return NameIn(kDareOutcomeNames, outcome); }

double SpectralRadius(const Eigen::Ref<const MatrixXd>& M) {
  SHC_CHECK(M.rows() == M.cols()) << "SpectralRadius needs a square matrix";
  if (M.rows() == 0) return 0.0;
  const Eigen::EigenSolver<MatrixXd> solver(M, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

double DareRelativeResidual(const Eigen::Ref<const MatrixXd>& A,
                            const Eigen::Ref<const MatrixXd>& B,
                            const Eigen::Ref<const MatrixXd>& Q,
                            const Eigen::Ref<const MatrixXd>& R,
                            const Eigen::Ref<const MatrixXd>& X) {
  const MatrixXd AtXB = A.transpose() * X * B;
  const MatrixXd S = R + B.transpose() * X * B;
  const MatrixXd residual =
      A.transpose() * X * A - X - AtXB * S.ldlt().solve(AtXB.transpose()) + Q;
  return residual.norm() / std::max(1.0, X.norm());
}

DareResult SolveDare(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                     const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R,
                     DareMethod method) {
  CheckInputs(A, B, Q, R);
  switch (method) {
    case DareMethod::kSlicot:
      return SolveSlicot(A, B, Q, R);
    case DareMethod::kDoubling:
      return SolveDoubling(A, B, Q, R);
  }
  SHC_CHECK(false) << "unknown DareMethod";
  return {};
}

}  // namespace shc::control
