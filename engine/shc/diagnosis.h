#pragma once
/// @file
/// The diagnosis component of an arm (docs/components.md): per control period, the commands of
/// the last period and the measurements in; the state estimate the controller feeds back and
/// the fault diagnosis out — detection, isolation, identification, with their times.
///
/// Contract:
///  * Step(input) is called once per period k, t = k Ts, from k = 0, with the modelled servo
///    positions v_{k−1} (the commands slewed at the healthy rate limits) and y_k.
///  * DiagnosisStep::estimate is x̂k|k in the design layout (model/state.h, 14 states); the
///    tracking controller feeds it back whatever the diagnosis does.
///  * DiagnosisStep::condition is set from the period on which the component declares the fault
///    known enough to redesign for (the arm reconfigures once, on the first such period).
///  * Summary() at the end gives the times and estimates the record stores (NaN = absent).
///  * Truth (DiagnosisInput::fault, servo_position) is for oracle components only; a method
///    that reads it is not a diagnosis method.
///  * Deterministic, no I/O, no clock, no threads; one instance per flight.

#include <array>
#include <limits>
#include <memory>
#include <optional>

#include "engine/common/eigen_types.h"
#include "engine/fdd/simplified_model.h"
#include "engine/model/actuators.h"
#include "engine/model/sensors.h"
#include "engine/shc/arm.h"

namespace shc {

struct FlightContext;
struct FlightSpec;

inline constexpr double kAbsent = std::numeric_limits<double>::quiet_NaN();

/// A diagnosed actuator condition: actuator i with effectiveness λ and, if known, bias ū.
struct FaultCondition {
  int actuator = -1;                ///< 0..3 (left right back tail)
  double effectiveness = 1.0;       ///< λ in [0, 1]
  std::optional<double> bias;       ///< ū (absolute, normalised servo units), if identified
  /// true: the condition is the truth (oracle); false: an estimate, which the reconfiguration
  /// rounds down to its grid (a conservative design).
  bool known = false;
};

struct DiagnosisInput {
  double t = 0.0;                          ///< [s]
  const fdd::Input& command;               ///< v_{k−1} as the healthy servos make it
  const model::Measurement& measurement;   ///< y_k
  // ---- the truth: oracle components only ----
  const model::ActuatorFault& fault;
  const Vector<5>& servo_position;         ///< the plant's servo positions now
};

struct DiagnosisStep {
  fdd::State estimate = fdd::State::Zero();  ///< x̂k|k (design layout)
  std::optional<FaultCondition> condition;   ///< set once the fault is known enough to redesign
  // ---- for the record and the trace ----
  double statistic = kAbsent;                ///< detection statistic (WSSR for ekf_lnn)
  std::array<double, 4> isolation_residual{};
  int isolated = -1;                         ///< currently isolated actuator
  double lambda_hat = 1.0;                   ///< λ̂ of the isolated actuator (1 before)
};

struct DiagnosisSummary {
  bool detected = false;          ///< a detection was declared
  double t_alarm = kAbsent;       ///< first exceedance [s]
  double t_detect = kAbsent;      ///< detection [s]
  int isolated = -1;              ///< isolated actuator at the end
  std::optional<double> lambda_hat, bias_hat;
  std::optional<double> max_statistic, max_persistent_statistic;  ///< WSSR maxima (calibration)
};

class Diagnosis {
 public:
  virtual ~Diagnosis() = default;
  virtual DiagnosisStep Step(const DiagnosisInput& input) = 0;
  virtual DiagnosisSummary Summary() const = 0;
};

/// What a diagnosis factory gets besides its parameters: the shared context, the flight, and
/// the filter's initial state (design layout).
struct DiagnosisSetup {
  const FlightContext& context;
  const FlightSpec& spec;
  const fdd::State& start;
};

/// The shipped diagnoses (registered in components.cc):
///  ekf_lnn     the chapter's FDD (fdd/diagnoser.h: EKF, WSSR, isolation bank, LNN); the condition
///              once an actuator is isolated and λ̂ is valid, identification_delay_s after the first
///              isolation. Parameters: identification_delay_s [s] (default: the spec's [fdd]).
///  joint_ekf   the joint state–health EKF with the healthy-band rule (fdd/joint_diagnoser.h);
///              the condition λ̂ of the isolated actuator, identification_delay_s after isolation.
///              Parameters: identification_delay_s [s] (default: the spec's [fdd]).
///  oracle      the true fault, known delay_s after onset (λ = 0 for stuck and hard-over faults,
///              whose bias is the position held); the state estimate and the record's FDD
///              fields from the chapter's FDD, which runs beside it. Parameters: delay_s [s] ≥ 0
///              (default 0: the oracle_fdd arm).
///  none        no diagnosis: the chapter's EKF for the state estimate, no detection, isolation
///              or identification reported.
std::unique_ptr<Diagnosis> MakeEkfLnnDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup);
std::unique_ptr<Diagnosis> MakeJointEkfDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup);
std::unique_ptr<Diagnosis> MakeOracleDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup);
std::unique_ptr<Diagnosis> MakeNoDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup);

}  // namespace shc
