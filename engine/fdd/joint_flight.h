#pragma once
/// @file
/// The closed-loop hover flight of fdd_flight.h with the joint state–health diagnoser in place of
/// the chapter's FDD (tests, calibration and benchmarks of docs/fdd.md §10). It exists for the
/// reason fdd_flight.h gives: the per-step truth (NEES of the 18-state estimate, settling of λ̂
/// against the true AHC) that the SHC flight, where the same diagnoser is the joint_ekf component
/// (shc/diagnosis.h), does not record.
///
/// Per step k (t_k = k Ts):  v = clip(u* + K (x̂ − x*), ±1), x̂ = the joint filter's model-state
/// estimate x̂k−1|k−1; plant.Step(v); y = sensors(x_k); diagnoser.Step(t_k, v, y).
/// Same plant, fault, sensors (RandomStream(seed, index, "sensors")) and gain as FlyFddFlight.
///
/// Figures per flight: the detection/isolation times, λ̂ (projected) at the end, the NEES of the
/// unconstrained 18-state estimate and of its 14-state model block and the NIS (from
/// nees_start_s), the calibration statistic of the band rule, and the settling time of λ̂: the
/// first time after which every
/// |λ̂_i − λ_i(t)| ≤ settle_tolerance until the end of the flight (λ_i(t) the true AHC).
/// Deterministic; no I/O, clock or threads; the optional trace allocates, the flight does not.

#include <vector>

#include "engine/fdd/fdd_flight.h"
#include "engine/fdd/joint_diagnoser.h"

namespace shc::fdd {

struct JointFlightSpec : HoverFlightConditions {
  JointDiagnoserOptions fdd;
  double settle_tolerance = 0.05;
};

struct JointTraceRow {
  double t = 0.0;
  Effectiveness lambda_hat = Effectiveness::Ones();
  Effectiveness lambda_true = Effectiveness::Ones();
  Effectiveness lambda_sigma = Effectiveness::Zero();
  Effectiveness deviation = Effectiveness::Zero();
  double nees = 0.0;
};

/// The joint flight's figures beyond HoverFlightResult. There, t_isolate = t_detect (the band
/// rule isolates as it detects), nees_sum is the NEES of the 18-state estimate, and nees_count
/// counts the samples of all three sums.
struct JointFlightResult : HoverFlightResult {
  Effectiveness lambda_hat = Effectiveness::Ones();  ///< at the end of the flight
  double max_persistent_deviation = 0.0;             ///< band-rule calibration statistic
  /// First time from which every |λ̂_i − λ_i| ≤ settle_tolerance to the end; NaN if never.
  double t_settled = 0.0;
  double nees_model_sum = 0.0;  ///< Σ NEES of the 14-state model block
  double nis_sum = 0.0;         ///< Σ NIS νᵀ S⁻¹ ν (12 measurements)
  double NisMean() const { return nees_count > 0 ? nis_sum / static_cast<double>(nees_count) : 0.0; }
  double NeesModelMean() const {
    return nees_count > 0 ? nees_model_sum / static_cast<double>(nees_count) : 0.0;
  }
};

JointFlightResult FlyJointFlight(const FddFlightSetup& setup, const JointFlightSpec& spec,
                                 std::vector<JointTraceRow>* trace = nullptr);

/// NEES of the 18-state joint estimate against (x, λ); NaN if P is not positive definite.
double JointNees(const JointState& truth, const JointState& estimate, const JointMatrix& P);

}  // namespace shc::fdd
