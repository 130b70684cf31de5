#pragma once
/// @file
/// Anti-windup state feedback with guaranteed invariant and reference sets: Theorems 2 and 3
/// of the seed chapter (Qi et al. 2016, §4–§5), reconstructed in docs/lmi.md.
///
/// Extended system (chapter E112/(4)), x = [xh; e] (n plant + p integrator states), inputs
/// normalised so that the saturation level is 1 (or u0_i, see AntiWindupOptions):
///
///   e(k+1) = e(k) + Ts (ref - Ch xh(k)) - Ts Ec phi(v(k)),     phi(v) = v - sat(v),
///   x(k+1) = A x + B v + D1 ubar + D2 ref - (B + R Ec) phi(v),     v = K x,
///   A = [Ah 0; -Ts Ch I],  B = [Bh Lambda; 0],  R = [0; Ts I],  C = [Ch 0],
///   D1 = [Bh (I - Lambda); 0],  D2 = [0; Ts I].
///
/// The certificate is posed in deviation coordinates about the current equilibrium (ISBP
/// recentres at every reference node), where ref and ubar are constants absorbed by the
/// equilibrium: they enter the LMIs only through the reference-set inclusion and through the
/// saturation headroom u0_i (docs/lmi.md §3). Unknowns W = P^{-1}, X = K W, Y = G W, Z = Ec S,
/// S = T^{-1} (diagonal), Wr = Qr^{-1}, and eta (Theorem 2) or lambda (Theorem 3):
///
///   decrease   [ (1-d)W   Y'      (AW+BX)'   W Lq'   X' Lu' ]
///              [ Y        2S      (BS+RZ)'   0       0      ]
///              [ AW+BX    BS+RZ   W          0       0      ]  >= margin I
///              [ Lq W     0       0          I       0      ]
///              [ Lu X     0       0          0       I      ]     (Qx = Lq'Lq, Qu = Lu'Lu)
///   inclusion  [ u0_i^2  X_i - Y_i ; *  W ] >= 0,   i = 1..m        (S inside |(K-G)x| <= u0)
///   reference  W - N Wr N' >= 0       (reference set, embedded by N, inside S; chapter E125)
///   size       Thm 2: [eta I, I; I, Wr] >= 0, min eta;
///              Thm 3: [lambda Rs, I; I, Wr] >= 0, min lambda, plus [eta I, I; I, Wr] >= 0 for
///              the given eta (if > 0) and the obstacle bound W0 - L W L' >= 0 (chapter E127).
///
/// A design is returned as kSuccess only after our own re-verification (CSDP solution
/// re-checked by Cholesky per block, rho(A+BK) < 1, the inclusion, and a sampled one-step
/// invariance/decrease test with the true saturation); anything else is kInfeasibleSynthesis.
///
/// Thread-safety: pure functions; the SDP solve takes the process-wide CSDP lock.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/common/eigen_types.h"
#include "engine/common/names.h"
#include "engine/common/random.h"
#include "engine/control/csdp_backend.h"
#include "engine/control/dare.h"

namespace shc::control {

/// The extended design model (sizes: N = n + p states, m inputs, p outputs).
struct ExtendedSystem {
  MatrixXd A;   ///< N x N.
  MatrixXd B;   ///< N x m, columns scaled by the effectiveness Lambda.
  MatrixXd R;   ///< N x p, compensator input [0; Ts I].
  MatrixXd C;   ///< p x N, [Ch 0].
  MatrixXd D1;  ///< N x m, bias channel [Bh (I - Lambda); 0].
  MatrixXd D2;  ///< N x p, reference channel [0; Ts I].
  double sample_time = 0.0;  ///< Ts [s].
  int num_plant_states = 0;  ///< n.
  int num_states() const { return static_cast<int>(A.rows()); }
  int num_inputs() const { return static_cast<int>(B.cols()); }
  int num_outputs() const { return static_cast<int>(C.rows()); }
  /// One step of the saturated closed loop x+ = A x + B sat(v) - R Ec phi(v) + D1 ubar + D2 ref.
  VectorXd Step(const VectorXd& x, const VectorXd& v, const VectorXd& u0, const MatrixXd& Ec,
                const VectorXd& ubar, const VectorXd& ref) const;
};

/// Builds the extended system from the discrete plant (Ah n x n, Bh n x m, Ch p x n), the
/// sample time Ts > 0 and the actuator effectiveness lambda (m, entries in [0, 1]; empty
/// means all 1). @throws std::logic_error on inconsistent sizes.
ExtendedSystem BuildExtendedSystem(const Eigen::Ref<const MatrixXd>& Ah,
                                   const Eigen::Ref<const MatrixXd>& Bh,
                                   const Eigen::Ref<const MatrixXd>& Ch, double sample_time,
                                   const VectorXd& effectiveness = VectorXd());

/// LQR weights of the guaranteed-cost rows: Qx (N x N, symmetric PSD), Qu (m x m, SPD).
struct LqrWeights {
  MatrixXd Qx;
  MatrixXd Qu;
};

/// Options shared by both theorems.
struct AntiWindupOptions {
  VectorXd saturation_levels;   ///< u0 (m, > 0); empty = all 1 (normalised inputs).
  double decrease_margin = 1e-6;  ///< strictness of the decrease block (inputs normalised).
  double decay = 0.0;           ///< d in [0, 1): V(x+) <= (1 - d) V(x) - cost.
  /// N x p embedding of a reference into the state space (x = N ref); empty = C'(CC')^{-1}
  /// (output coordinates set to ref, all others 0, as the chapter's [I_p 0]').
  MatrixXd reference_embedding;
  bool diagonal_reference_set = false;  ///< Wr diagonal (chapter) or full symmetric.
  int num_samples = 100000;     ///< boundary points for the sampled check.
  std::uint64_t sample_seed = 0x5eedULL;  ///< RandomStream(seed, 0, StreamId("aw_check")).
  double sample_tolerance = 1e-7;  ///< allowed V(x+) - 1 and decrease excess on samples.
  double inclusion_tolerance = 1e-6;  ///< allowed relative excess of |(K-G)_i x| over u0_i.
  SdpOptions sdp;
};

/// Theorem 3 data: obstacle bound and reference-set shape.
struct Theorem3Request {
  double eta = 0.0;           ///< required reference ball [eta I, I; I, Wr] >= 0; <= 0: none.
  MatrixXd reference_shape;   ///< Rs (p x p, SPD); empty = I.
  /// L (q x N) and W0 (q x q, SPD): L W L' <= W0. Chapter: L = I, W0 = Q0^{-1} = dmin^2 I.
  /// For a sphere obstacle, L selects the position states and W0 = c^2 I with c the clearance
  /// (centre distance - radius - margin): the projection of S on positions stays in that ball.
  MatrixXd obstacle_selection;
  MatrixXd obstacle_W0;
};

/// Result of the sampled one-step check (also usable on its own, e.g. with a flipped Ec).
struct SampledCheck {
  int num_samples = 0;
  double saturating_share = 0.0;   ///< share of boundary points with some |v_i| > u0_i.
  double max_next_value = 0.0;     ///< max V(x+) over boundary points (V(x) = 1); <= 1 wanted.
  double max_decrease_excess = 0.0;  ///< max V(x+) - V(x) + x'Qx x + v'Qu v; <= 0 wanted.
  int num_violations = 0;          ///< points with V(x+) > 1 + tolerance.
};

/// Samples `num_samples` points on {x'Px = 1} (x = L z/|z|, W = LL', z ~ N(0, I) from rng) and
/// applies one step of the saturated closed loop with ubar = 0, ref = 0.
SampledCheck CheckSampledInvariance(const ExtendedSystem& system, const LqrWeights& weights,
                                    const MatrixXd& K, const MatrixXd& Ec, const MatrixXd& P,
                                    const VectorXd& u0, int num_samples, double tolerance,
                                    RandomStream& rng);

enum class AntiWindupOutcome {
  kSuccess,              ///< design verified (see Certificate).
  kInfeasibleSynthesis,  ///< LMI infeasible, solver failure or failed re-verification.
};
/// The outcomes' printable names (common/names.h).
inline constexpr std::array<NamedValue<AntiWindupOutcome>, 2> kAntiWindupOutcomeNames{{
    {AntiWindupOutcome::kSuccess, "success"},
    {AntiWindupOutcome::kInfeasibleSynthesis, "infeasible_synthesis"},
}};
const char* ToString(AntiWindupOutcome outcome);

/// Everything re-checked outside the solver.
struct Certificate {
  std::vector<std::string> block_names;
  std::vector<double> block_margins;  ///< lambda_min(F_b(y)) - margin_b per block.
  double spectral_radius = 0.0;       ///< rho(A + BK).
  double max_inclusion = 0.0;         ///< max_i sqrt((K-G)_i W (K-G)_i') / u0_i; <= 1 wanted.
  double max_reference_excess = 0.0;  ///< lambda_max(P^{1/2} N Wr N' P^{1/2}) - 1; <= 0 wanted.
  SampledCheck sampled;
};

/// A verified design (matrices empty unless outcome == kSuccess, except lqr_K).
struct AntiWindupResult {
  AntiWindupOutcome outcome = AntiWindupOutcome::kInfeasibleSynthesis;
  std::string message;
  MatrixXd K;    ///< m x N, v = K x.
  MatrixXd G;    ///< m x N, sector-condition matrix.
  MatrixXd Ec;   ///< p x m, saturation compensator.
  MatrixXd P;    ///< N x N, safety region S = {x'Px <= 1}.
  MatrixXd Qr;   ///< p x p, reference set {ref'Qr ref <= 1}.
  MatrixXd W, Wr;
  VectorXd S;    ///< diagonal of S = T^{-1}.
  double eta = 0.0;     ///< Theorem 2 objective (or the given eta for Theorem 3).
  double lambda = 0.0;  ///< Theorem 3 objective.
  double objective = 0.0;
  SdpStatus sdp_status = SdpStatus::kInvalidProblem;
  /// False when CSDP stalled (codes 4-7) at an iterate that passed every check: the design is
  /// certified, but the objective may be suboptimal.
  bool solver_converged = false;
  int solver_code = -1;
  Certificate certificate;
  MatrixXd lqr_K;       ///< plain DARE gain of (A, B, Qx, Qu), for comparison.
  DareOutcome lqr_outcome = DareOutcome::kNumericalFailure;
};

/// Theorem 2: min eta (largest reference ball in Sr, with Sr inside S).
/// @throws std::logic_error on inconsistent sizes / non-SPD Qu (programmer errors only).
AntiWindupResult SynthesizeTheorem2(const ExtendedSystem& system, const LqrWeights& weights,
                                    const AntiWindupOptions& options = {});

/// Theorem 3: min lambda with the obstacle bound and the given eta.
AntiWindupResult SynthesizeTheorem3(const ExtendedSystem& system, const LqrWeights& weights,
                                    const Theorem3Request& request,
                                    const AntiWindupOptions& options = {});

}  // namespace shc::control
