#pragma once
/// @file
/// Solves an LmiProblem (lmi.h) with CSDP 6.2 (libsdp, Borchers), posed in CSDP's dual form
///
///     min a'y   s.t.   sum_i y_i A_i - C = Z >= 0,     with  a = c,  A_i = F_i,
///                                                      C = margin I - F_0,
///
/// so the LMI unknowns are CSDP's free dual variables (docs/lmi.md §8.1). The returned y
/// is accepted only after our own check: for every block, a Cholesky factorisation of
/// F_b(y) - verify_fraction * margin_b * I (blocks with margin 0: F_b(y) + tol * scale_b * I)
/// must succeed, with F_b re-evaluated by the block's own Eigen code.
///
/// CSDP is called through sdp() with our own paramstruc (printlevel 0, perturbobj 0), not
/// through easy_sdp(): easy_sdp() reads its parameters from ./param.csdp, and changing the
/// working directory would be process-wide. No file is read or written, nothing is printed.
///
/// Thread-safety: CSDP keeps static state (lib/op_o.c) and is not reentrant. Every call into
/// CSDP in this process is serialised by one process-wide mutex, the only global state of
/// shc::control. Calls may come from any thread; they run one at a time. For parallel
/// synthesis use worker processes.
///
/// Robustness: CSDP calls exit() on malformed input. Every problem is validated before the
/// call (m > 0, every unknown used, entries upper-triangular, in range, no duplicates, finite,
/// F_i linearly independent) and an invalid one returns kInvalidProblem without calling CSDP.
/// Out-of-memory inside CSDP still ends the process (CSDP exits); keep problems small.

#include <array>
#include <string>
#include <vector>

#include "engine/common/eigen_types.h"
#include "engine/common/names.h"
#include "engine/control/lmi.h"

namespace shc::control {

/// How an SDP solve ended.
enum class SdpStatus {
  kOptimal,           ///< CSDP converged (code 0, or 3 = reduced accuracy) and y passed our check.
  kInfeasible,        ///< CSDP certified the LMI infeasible (its "dual infeasible", code 2).
  kUnbounded,         ///< objective unbounded below on the LMI (CSDP "primal infeasible", 1).
  kNumericalFailure,  ///< CSDP failed (codes >= 4: iteration limit, stuck, singular Schur...).
  kUnverified,        ///< CSDP reported success but y failed our own Cholesky check.
  kInvalidProblem,    ///< rejected before calling CSDP (see message).
};

/// The statuses' printable names (common/names.h).
inline constexpr std::array<NamedValue<SdpStatus>, 6> kSdpStatusNames{{
    {SdpStatus::kOptimal, "optimal"},
    {SdpStatus::kInfeasible, "infeasible"},
    {SdpStatus::kUnbounded, "unbounded"},
    {SdpStatus::kNumericalFailure, "numerical_failure"},
    {SdpStatus::kUnverified, "unverified"},
    {SdpStatus::kInvalidProblem, "invalid_problem"},
}};
const char* ToString(SdpStatus status);

/// Solver options (defaults suit the anti-windup LMIs with inputs normalised to 1).
struct SdpOptions {
  /// Our check factors F_b(y) - verify_fraction * margin_b I: slightly weaker than what was
  /// imposed, to absorb the solver's 1e-9-level infeasibility.
  double verify_fraction = 0.5;
  /// Blocks declared with margin 0 pass if F_b(y) + tolerance * scale_b I is positive
  /// definite, scale_b = max(1, max |F_b(y)|).
  double nonstrict_tolerance = 1e-9;
  /// Reject problems whose F_i have a relative Gram eigenvalue below this (linear dependence
  /// makes CSDP's Schur complement singular).
  double independence_tolerance = 1e-12;
  bool check_linear_independence = true;
  int max_iterations = 100;  ///< CSDP maxiter.
};

/// Result of SolveLmi.
struct SdpResult {
  SdpStatus status = SdpStatus::kInvalidProblem;
  double objective = 0.0;            ///< c'y + objective(0) at the returned y.
  VectorXd y;                        ///< unknowns (empty for kInvalidProblem).
  /// Per block: lambda_min(F_b(y)) - margin_b (>= -small when the constraint holds).
  std::vector<double> margins;
  std::vector<std::string> block_names;
  int solver_code = -1;              ///< CSDP's return code (-1: CSDP not called).
  bool reduced_accuracy = false;     ///< CSDP code 3.
  /// y passed our own Cholesky check. Can be true with kNumericalFailure: CSDP stalled
  /// (codes 4-7) at an iterate that satisfies every LMI but may not be optimal.
  bool verified = false;
  double primal_objective = 0.0;     ///< CSDP's pobj / dobj (gap diagnostics).
  double dual_objective = 0.0;
  std::string message;
};

/// Validates a vectorised problem against CSDP's input rules.
/// @returns "" if valid, else a message naming the first broken rule.
std::string ValidateForCsdp(const VectorizedLmi& problem, const SdpOptions& options = {});

/// Vectorises, validates, solves and verifies. Never throws for numerical outcomes; throws
/// std::logic_error only for programming errors detected by LmiProblem::Vectorize.
SdpResult SolveLmi(const LmiProblem& problem, const SdpOptions& options = {});

/// Same for already vectorised data (verification then uses the vectorised data).
SdpResult SolveVectorizedLmi(const VectorizedLmi& problem, const SdpOptions& options = {});

}  // namespace shc::control
