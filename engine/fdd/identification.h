#pragma once
/// @file
/// Fault identification (seed §3.1): the faulty actuator's manipulated variable from Eq. (3),
/// combined by its LNN, and the AHC (λ, ū) of Eq. (E103) from it.
///
/// Eq. (3), x̂k|k = M(x̂k−1|k−1) u + N(x̂k−1|k−1), is the EKF step linearised in the input at the
/// filter's own input u° (the command v before isolation): M = G = ∂f/∂u, N = f(x̂k−1|k−1, u°) − G u°
/// = x̂k|k−1 − G u°. With every actuator but i at its filter input, row j alone gives
///     û_i^(j) = u°_i + r_k(j) / G(j, i),      r_k = x̂k|k − x̂k|k−1,
/// and the LNN input is p = [û_i^(j)] over the rows j = u v w p q r (kLnnRows). A row whose
/// |G(j, i)| < `gain_floor` carries no information about actuator i; its entry is u°_i.
///
/// AHC from the combined estimates over a sliding window of N samples (docs/fdd.md §5):
///   effective ratio   λ̂ = Σ û v / Σ v²             (u = λ v, ū = 0), if Σ v² ≥ N v_min²
///   with excitation   (estimate_bias) [λ̂, c] = least squares of û = λ v + c,  ū = c / (1 − λ̂), if the window's
///                     std(v) ≥ `excitation_min` and 1 − λ̂ ≥ `bias_guard`.
/// In steady hover v is nearly constant and only the ratio of actual to commanded position is
/// identified; the bias is then reported as not identified.

#include <array>

#include "engine/fdd/lnn.h"
#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

/// Smallest |∂x(j)/∂u_i| per step [state unit per normalised servo] for row j to be used.
inline constexpr double kDefaultGainFloor = 1e-4;

/// p for actuator `actuator` (0..3) from the residual, G and the filter's input u°.
LnnInput PerEquationEstimates(int actuator, const State& residual, const InputMatrix& G,
                              const Input& filter_input, double gain_floor = kDefaultGainFloor);

/// Least-squares solution of the overdetermined rows for u_i alone (the untrained baseline):
/// û_i = u°_i + Σ_j G(j,i) r(j) / Σ_j G(j,i)² over all 14 rows.
double LeastSquaresEstimate(int actuator, const State& residual, const InputMatrix& G,
                            const Input& filter_input);

inline constexpr int kMaxAhcWindow = 1024;

struct AhcOptions {
  int window = 250;             ///< N samples (5 s at 50 Hz), 2..kMaxAhcWindow
  double command_min = 0.05;    ///< v_min: the ratio needs Σ v² ≥ N v_min²
  bool estimate_bias = false;   ///< regress û = λ v + c; only with deliberate excitation
                                ///< (dither): natural transients bias the slope by the lag of û
  double excitation_min = 0.02; ///< std(v) over the window for (λ, ū) separately
  double bias_guard = 0.05;     ///< 1 − λ̂ below this: ū not identifiable
};

struct AhcEstimate {
  bool valid = false;           ///< enough samples and command magnitude for λ̂
  double effectiveness = 1.0;   ///< λ̂
  bool bias_identified = false; ///< true only with excitation
  double bias = 0.0;            ///< ū̂ (0 when not identified)
  int samples = 0;
};

/// Sliding-window estimator of (λ, ū) from pairs (v_k, û_k). Fixed storage; no heap.
class AhcEstimator {
 public:
  explicit AhcEstimator(const AhcOptions& options);
  void Reset();
  /// Adds (v, û) and returns the estimate over the current window.
  AhcEstimate Add(double command, double estimate);
  const AhcEstimate& estimate() const { return estimate_; }

 private:
  AhcOptions options_;
  std::array<double, kMaxAhcWindow> v_{};
  std::array<double, kMaxAhcWindow> u_{};
  int count_ = 0;
  AhcEstimate estimate_;
};

}  // namespace shc::fdd
