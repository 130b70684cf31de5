#pragma once
/// @file
/// Fault detection by the weighted sum of squared filter residuals (seed §3.3, Eqs. E106–E107):
///     r_k = x̂k|k − x̂k|k−1,     WSSR_k = r_kᵀ Σ r_k,     Σ = diag(1/σ1², …, 1/σn²)
/// The chapter prints Σ = diag(σi²); only the inverse makes WSSR dimensionless and lets one γ
/// serve states of different units (docs/fdd.md §3). σi² is the fault-free variance of r_k(i):
/// by default the filter's own diag(K S Kᵀ) (EkfUpdateResult::residual_variance), or fixed
/// calibrated values.
///
/// Decision: WSSR_k > γ is an exceedance. An alarm (t_alarm) is the first sample of a run of
/// exceedances; detection (t_detect) is when the run reaches `persistence` consecutive samples.
/// Detection latches. For threshold calibration the detector also tracks the flight's
/// "persistent maximum" max_k min(WSSR_{k−m+1}, …, WSSR_k), m = persistence: a fault-free flight
/// raises a false detection at threshold γ exactly when its persistent maximum exceeds γ.
///
/// No heap; not thread-safe (one per flight).

#include <array>
#include <span>

#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

inline constexpr int kMaxPersistence = 64;

struct DetectorOptions {
  double threshold = 80.0;      ///< γ (dimensionless); calibrate with CalibrateThreshold
  int persistence = 3;          ///< consecutive exceedances for a detection, 1..kMaxPersistence
  bool use_filter_variance = true;  ///< σ² = diag(K S Kᵀ); false: `residual_variance` below
  State residual_variance = State::Ones();  ///< fixed σ² when !use_filter_variance
  double variance_floor = 1e-24;    ///< lower bound on σ² (states with no filter gain)
};

struct DetectorStep {
  double wssr = 0.0;
  bool exceeded = false;   ///< WSSR_k > γ
  bool detected = false;   ///< detection has happened (latched)
};

class WssrDetector {
 public:
  explicit WssrDetector(const DetectorOptions& options);
  void Reset();

  /// One sample at time t [s]. `filter_variance` = diag(K S Kᵀ) of this step.
  DetectorStep Step(double t, const State& residual, const State& filter_variance);

  bool detected() const { return detected_; }
  /// Start of the exceedance run that led to detection (or of the current run); NaN if none.
  double alarm_time() const { return alarm_time_; }
  /// Time at which the persistence rule was satisfied; NaN if not detected.
  double detect_time() const { return detect_time_; }
  /// First exceedance of the flight, confirmed or not; NaN if none.
  double first_exceedance_time() const { return first_exceedance_time_; }
  double max_wssr() const { return max_wssr_; }
  double max_persistent_wssr() const { return max_persistent_; }
  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
  std::array<double, kMaxPersistence> recent_{};
  int count_ = 0;
  int run_ = 0;
  bool detected_ = false;
  double alarm_time_;
  double detect_time_;
  double first_exceedance_time_;
  double run_start_;
  double max_wssr_ = 0.0;
  double max_persistent_ = 0.0;
};

/// WSSR of one residual with weights 1/σ² (σ² floored at `floor`).
double Wssr(const State& residual, const State& variance, double floor);

/// Threshold for a target false-detection probability per flight from the persistent maxima of
/// fault-free calibration flights: the empirical (1 − p) quantile (the ⌈(1 − p)(N + 1)⌉-th order
/// statistic, capped at the largest) times `margin` ≥ 1. Requires a non-empty sample.
double CalibrateThreshold(std::span<const double> persistent_maxima, double false_alarm_probability,
                          double margin);

}  // namespace shc::fdd
