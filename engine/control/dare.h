#pragma once
/// @file
/// Discrete algebraic Riccati equation (DARE) for the LQR of x(k+1) = A x(k) + B u(k):
///
///     X = A'XA - A'XB (R + B'XB)^{-1} B'XA + Q,
///
/// whose stabilising solution X = X' >= 0 gives the gain of u = K x (shc's sign convention,
/// the feedback sign is inside K):
///
///     K = -(R + B'XB)^{-1} B'XA,     rho(A + BK) < 1,
///
/// minimising sum_k x'Qx + u'Ru. Two independent solvers: SLICOT SB02OD (generalised Schur
/// method on the extended symplectic pencil, van Dooren 1981) and a structure-preserving
/// doubling algorithm (SDA, Chu, Fan, Lin & Wang 2004) written here with Eigen.
///
/// Thread-safety: both solvers are reentrant (no shared state); SB02OD uses only its own
/// workspace arrays allocated per call.

#include <array>
#include <string>

#include "engine/common/eigen_types.h"
#include "engine/common/names.h"

namespace shc::control {

/// Which algorithm solves the DARE.
enum class DareMethod {
  kSlicot,    ///< SLICOT SB02OD (QZ on the (2n+m) pencil, compressed to 2n). Primary.
  kDoubling,  ///< Structure-preserving doubling on (A, B R^{-1} B', Q). Independent check.
};

/// Why a DARE solve ended.
enum class DareOutcome {
  kSuccess,                 ///< X stabilising, symmetric, residual small.
  kNoStabilizingSolution,   ///< (A,B) not stabilisable, eigenvalues on the unit circle, ...
  kNumericalFailure,        ///< the solver failed (QZ did not converge, singular pencil, ...).
};

/// The outcomes' printable names (common/names.h).
inline constexpr std::array<NamedValue<DareOutcome>, 3> kDareOutcomeNames{{
    {DareOutcome::kSuccess, "success"},
    {DareOutcome::kNoStabilizingSolution, "no_stabilizing_solution"},
    {DareOutcome::kNumericalFailure, "numerical_failure"},
}};
const char* ToString(DareOutcome outcome);

/// Result of SolveDare. X and K are meaningful only when outcome == kSuccess.
struct DareResult {
  DareOutcome outcome = DareOutcome::kNumericalFailure;
  MatrixXd X;                      ///< n x n stabilising solution, symmetrised.
  MatrixXd K;                      ///< m x n gain for u = K x.
  double spectral_radius = 0.0;    ///< rho(A + BK); < 1 on success.
  /// ||X - A'XA + A'XB(R+B'XB)^{-1}B'XA - Q||_F / max(1, ||X||_F), recomputed here from X.
  double relative_residual = 0.0;
  std::string message;             ///< Human-readable detail when outcome != kSuccess.
};

/// Solves the DARE and returns the stabilising solution and the LQR gain.
///
/// @param A  n x n state matrix.
/// @param B  n x m input matrix.
/// @param Q  n x n state weight, symmetric positive semidefinite.
/// @param R  m x m input weight, symmetric positive definite.
/// @param method  solver to use (see DareMethod).
/// @returns DareResult; "no stabilising solution" and solver failures are outcomes, not throws.
///   A result is kSuccess only if rho(A+BK) < 1 and relative_residual <= 1e-8 on our own check.
/// @throws std::logic_error on inconsistent dimensions, non-finite entries, R not positive
///   definite or Q/R not symmetric (programmer errors).
DareResult SolveDare(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                     const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R,
                     DareMethod method = DareMethod::kSlicot);

/// Relative residual of a candidate X (definition as in DareResult::relative_residual).
double DareRelativeResidual(const Eigen::Ref<const MatrixXd>& A,
                            const Eigen::Ref<const MatrixXd>& B,
                            const Eigen::Ref<const MatrixXd>& Q,
                            const Eigen::Ref<const MatrixXd>& R,
                            const Eigen::Ref<const MatrixXd>& X);

/// Spectral radius (largest eigenvalue modulus) of a square matrix.
double SpectralRadius(const Eigen::Ref<const MatrixXd>& M);

}  // namespace shc::control
