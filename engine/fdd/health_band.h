#pragma once
/// @file
/// Detection and isolation by an estimated effectiveness leaving its healthy band (the decision
/// rule of the joint state–health estimator, docs/fdd.md §10).
///
///   deviation  d_i(k) = (1 − λ̂_i(k)) / σ_i(k)     σ_i = posterior std of λ̂_i (JointEkf)
///   exceedance d_i(k) > κ, i.e. λ̂_i < 1 − δ_i with δ_i = κ σ_i     [κ dimensionless]
/// An actuator whose exceedances run `persistence` = m consecutive samples is detected and
/// isolated (the first to reach m; ties: the larger d_i). t_alarm = first sample of that run,
/// t_detect = t_isolate = the m-th. Detection and isolation latch for the flight.
///
/// Calibration statistic (as detector.h's WSSR persistent maximum): the flight's
///   max_k max_i min(d_i(k−m+1), …, d_i(k));
/// a fault-free flight raises a false detection at κ exactly when this exceeds κ, so
/// CalibrateThreshold (detector.h) turns fault-free maxima into κ.
///
/// No heap; not thread-safe (one per flight).

#include <array>

#include "engine/fdd/joint_ekf.h"

namespace shc::fdd {

inline constexpr int kMaxBandPersistence = 64;

struct HealthBandOptions {
  double band_sigmas = 3.0;  ///< κ; about twice the calibrated value (docs/fdd.md §10)
  int persistence = 5;       ///< m, 1..kMaxBandPersistence
};

struct HealthBandStep {
  Effectiveness deviation = Effectiveness::Zero();  ///< d_i(k)
  bool detected = false;                           ///< latched
  int isolated = -1;                               ///< latched; −1 before detection
};

class HealthBandDetector {
 public:
  explicit HealthBandDetector(const HealthBandOptions& options);
  void Reset();
  /// One sample at time t [s] with λ̂ and its posterior σ.
  HealthBandStep Step(double t, const Effectiveness& lambda_hat, const Effectiveness& sigma);

  bool detected() const { return isolated_ >= 0; }
  int isolated() const { return isolated_; }
  double alarm_time() const { return alarm_time_; }    ///< NaN if not detected
  double detect_time() const { return detect_time_; }  ///< = isolate time; NaN if not detected
  /// First sample with any d_i > κ, confirmed or not; NaN if none.
  double first_exceedance_time() const { return first_exceedance_time_; }
  double max_persistent_deviation() const { return max_persistent_; }
  const HealthBandOptions& options() const { return options_; }

 private:
  HealthBandOptions options_;
  std::array<std::array<double, kMaxBandPersistence>, kFailable> recent_{};
  std::array<int, kFailable> run_{};
  std::array<double, kFailable> run_start_{};
  int count_ = 0;
  int isolated_ = -1;
  double alarm_time_;
  double detect_time_;
  double first_exceedance_time_;
  double max_persistent_ = 0.0;
};

}  // namespace shc::fdd
