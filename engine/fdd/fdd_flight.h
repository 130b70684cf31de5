#pragma once
/// @file
/// A closed-loop hover flight for FDD work: nonlinear plant + actuator fault + sensors + a fixed
/// state-feedback law about hover trim + the FaultDiagnoser, at the control period Ts (50 Hz).
///
/// Why it exists beside the SHC flight (shc/flight.h, which flies the same FDD as its ekf_lnn
/// diagnosis): it is the FDD's test bench, below the shc module. It needs what the SHC flight does
/// not give and must not depend on: feedback of the true state (isolating the estimator from the
/// loop), dither on the isolated servo, a fixed gain independent of any controller design, and the
/// truth per step for NEES and the LNN's training data (fdd/lnn_training.h, `shc fdd calibrate`
/// benchmarks). The fdd module cannot call the shc module (module graph), and the SHC flight's
/// record carries outcomes, not filter consistency; the two share the plant, sensors and FDD code.
/// This flight and joint_flight.h share one step loop (hover_loop.h).
///
/// Per step k (t_k = k Ts):  v = clip(u* + K (x_fb − x*) [+ dither], ±1), x_fb = x̂k−1|k−1 (the
/// EKF estimate, default) or the true design state; plant.Step(v); y = sensors(x_k);
/// diagnoser.Step(t_k, v, y). K (5×14) is supplied by the caller (e.g. an LQR on the design model).
///
/// Deterministic: a pure function of its arguments (sensor noise from RandomStream(seed, index,
/// StreamId("sensors"))). No I/O, no clock, no threads. The optional trace allocates; the
/// FDD itself does not.

#include <array>
#include <cstdint>
#include <vector>

#include "engine/common/names.h"
#include "engine/fdd/diagnoser.h"
#include "engine/model/actuators.h"
#include "engine/model/parameters.h"
#include "engine/model/trim.h"

namespace shc::fdd {

/// Built once, shared by many flights (read-only).
struct FddFlightSetup {
  model::HeliParameters params;
  model::TrimResult trim;
  SimplifiedModel model;
  Matrix<kInputs, kStates> gain;  ///< K of v = u* + K (x − x*)
};

/// Trims `params` at hover and builds the simplified model. Requires a converged trim.
FddFlightSetup MakeFddFlightSetup(const model::HeliParameters& params,
                                  const Matrix<kInputs, kStates>& gain);

/// What both FDD-only hover flights (this one and joint_flight.h) are given: the seeds, the
/// fault and the envelope of their common step loop (hover_loop.h).
struct HoverFlightConditions {
  std::uint64_t seed = 1;
  std::uint64_t index = 0;
  double duration_s = 60.0;
  model::ActuatorFault fault;          ///< inactive: fault-free flight
  double nees_start_s = 2.0;           ///< NEES accumulated from this time (after the transient)
  double lost_attitude_rad = 1.0;      ///< |φ| or |θ| beyond this: lost control
  double lost_position_m = 50.0;
};

struct FddFlightSpec : HoverFlightConditions {
  bool feedback_from_estimate = true;  ///< false: feed back the true state
  DiagnoserOptions fdd;
  double dither_amplitude = 0.0;       ///< added to the isolated servo after isolation [norm.]
  double dither_frequency_hz = 1.0;
  double lambda_mean_window_s = 5.0;   ///< mean λ̂ over this long after isolation
};

enum class FddFlightOutcome { kCompleted, kLostControl, kFilterDiverged };
/// The outcomes' printable names (common/names.h).
inline constexpr std::array<NamedValue<FddFlightOutcome>, 3> kFddFlightOutcomeNames{{
    {FddFlightOutcome::kCompleted, "completed"},
    {FddFlightOutcome::kLostControl, "lost_control"},
    {FddFlightOutcome::kFilterDiverged, "filter_diverged"},
}};
const char* ToString(FddFlightOutcome outcome);

struct FddTraceRow {
  double t = 0.0;
  double wssr = 0.0;
  std::array<double, kFailable> isolation_residual{};  ///< window-averaged res_i
  std::array<LnnInput, kFailable> lnn_input{};         ///< p_i
  int isolated = -1;
  double lambda_hat = 1.0;
  double bias_hat = 0.0;
  double nees = 0.0;
  Input command = Input::Zero();          ///< v
  Input manipulated = Input::Zero();      ///< true u: the faulted, clipped command of the plant
  State truth = State::Zero();            ///< design-layout true state
  State estimate = State::Zero();         ///< x̂k|k
  State variance = State::Zero();         ///< diag(Pk|k)
};

/// What both FDD-only hover flights report: how the loop ended, when the fault came and was
/// detected and isolated, and the NEES of the state estimate.
struct HoverFlightResult {
  FddFlightOutcome outcome = FddFlightOutcome::kCompleted;
  double t_end = 0.0;
  double t_fault = 0.0;                  ///< NaN for a fault-free flight
  bool detected = false;
  double t_alarm = 0.0, t_detect = 0.0, t_first_exceedance = 0.0;  ///< NaN when absent
  int isolated_actuator = -1;            ///< at the end of the flight
  double t_isolate = 0.0;                ///< first isolation; NaN if none
  double nees_sum = 0.0;                 ///< Σ NEES from nees_start_s
  long nees_count = 0;                   ///< samples of nees_sum
  double NeesMean() const { return nees_count > 0 ? nees_sum / static_cast<double>(nees_count) : 0.0; }
};

struct FddFlightResult : HoverFlightResult {
  double max_wssr = 0.0;
  double max_persistent_wssr = 0.0;      ///< calibration statistic (detector.h)
  int isolation_switches = 0;
  double lambda_hat = 1.0;               ///< last λ̂ (window estimate)
  double lambda_hat_mean = 1.0;          ///< mean λ̂ over lambda_mean_window_s after isolation
  bool bias_identified = false;
  double bias_hat = 0.0;
};

FddFlightResult FlyFddFlight(const FddFlightSetup& setup, const FddFlightSpec& spec,
                             const LnnWeights& weights, std::vector<FddTraceRow>* trace = nullptr);

}  // namespace shc::fdd
