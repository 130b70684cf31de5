#include "engine/fdd/fdd_flight.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "engine/common/check.h"
#include "engine/common/random.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"

namespace shc::fdd {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

model::TrimResult CheckedTrim(const model::HeliParameters& params) {
  model::TrimResult trim = model::Trim(params, 0.0);
  SHC_CHECK(trim.converged) << "hover trim did not converge, residual " << trim.residual_max;
  return trim;
}
}  // namespace

const char* ToString(FddFlightOutcome outcome) {
  switch (outcome) {
    case FddFlightOutcome::kCompleted: return "completed";
    case FddFlightOutcome::kLostControl: return "lost_control";
    case FddFlightOutcome::kFilterDiverged: return "filter_diverged";
  }
  return "?";
}

FddFlightSetup MakeFddFlightSetup(const model::HeliParameters& params,
                                  const Matrix<kInputs, kStates>& gain) {
  const model::TrimResult trim = CheckedTrim(params);
  return FddFlightSetup{params, trim, SimplifiedModel(params, trim), gain};
}

FddFlightResult FlyFddFlight(const FddFlightSetup& setup, const FddFlightSpec& spec,
                             const LnnWeights& weights, std::vector<FddTraceRow>* trace) {
  const double ts = setup.params.integration.control_period_s;
  const long steps = std::lround(spec.duration_s / ts);
  model::Plant plant(setup.params, setup.trim.state, setup.trim.servos);
  plant.SetFault(spec.fault);
  model::SensorModel sensors(setup.params.sensors, RandomStream(spec.seed, spec.index, StreamId("sensors")));
  FaultDiagnoser fdd(setup.model, weights, spec.fdd);
  const State& x_trim = setup.model.trim_state();
  const Input& u_trim = setup.model.trim_input();
  fdd.Reset(x_trim);

  FddFlightResult result;
  result.t_fault = spec.fault.active() ? spec.fault.onset_s : kNaN;
  double lambda_sum = 0.0;
  long lambda_count = 0;
  if (trace != nullptr) trace->reserve(trace->size() + static_cast<std::size_t>(steps));

  for (long k = 1; k <= steps; ++k) {
    const State x_true_prev = DesignStateOf(plant.state());
    const State& x_fb = spec.feedback_from_estimate ? fdd.ekf().state() : x_true_prev;
    Input v = u_trim + setup.gain * (x_fb - x_trim);
    const int isolated = fdd.bank().isolated();
    if (spec.dither_amplitude > 0.0 && isolated >= 0) {
      const double phase = 2.0 * std::numbers::pi * spec.dither_frequency_hz *
                           (plant.time() - fdd.bank().isolate_time());
      v(isolated) += spec.dither_amplitude * std::sin(phase);
    }
    v = v.cwiseMax(-1.0).cwiseMin(1.0);
    plant.Step(v);
    const double t = plant.time();
    result.t_end = t;
    if (!plant.finite()) {
      result.outcome = FddFlightOutcome::kLostControl;
      break;
    }
    const State x_true = DesignStateOf(plant.state());
    const model::Measurement y = sensors.Measure(plant.state());
    const DiagnoserStep step = fdd.Step(t, v, y);
    if (!step.ok) {
      result.outcome = FddFlightOutcome::kFilterDiverged;
      break;
    }
    double nees = 0.0;
    if (t >= spec.nees_start_s - 1e-9) {
      nees = Nees(x_true, fdd.ekf().state(), fdd.ekf().covariance());
      result.nees_sum += nees;
      ++result.nees_count;
    }
    if (step.ahc.valid && t <= fdd.bank().isolate_time() + spec.lambda_mean_window_s + 1e-9) {
      lambda_sum += step.ahc.effectiveness;
      ++lambda_count;
    }
    if (trace != nullptr) {
      FddTraceRow row;
      row.t = t;
      row.wssr = step.detection.wssr;
      row.isolation_residual = step.isolation.mean_residual;
      row.lnn_input = step.isolation.lnn_input;
      row.isolated = step.isolation.isolated;
      row.lambda_hat = step.ahc.valid ? step.ahc.effectiveness : 1.0;
      row.bias_hat = step.ahc.bias;
      row.nees = nees;
      row.command = v;
      row.manipulated = plant.actuator_command();
      row.truth = x_true;
      row.estimate = fdd.ekf().state();
      row.variance = fdd.ekf().covariance().diagonal();
      trace->push_back(row);
    }
    if (std::abs(x_true(6)) > spec.lost_attitude_rad || std::abs(x_true(7)) > spec.lost_attitude_rad ||
        x_true.head<3>().norm() > spec.lost_position_m) {
      result.outcome = FddFlightOutcome::kLostControl;
      break;
    }
  }
  const WssrDetector& detector = fdd.detector();
  result.detected = detector.detected();
  result.t_alarm = detector.alarm_time();
  result.t_detect = detector.detect_time();
  result.t_first_exceedance = detector.first_exceedance_time();
  result.max_wssr = detector.max_wssr();
  result.max_persistent_wssr = detector.max_persistent_wssr();
  result.isolated_actuator = fdd.bank().isolated();
  result.t_isolate = fdd.bank().isolate_time();
  result.isolation_switches = fdd.bank().switches();
  const AhcEstimate& ahc = fdd.ahc();
  result.lambda_hat = ahc.valid ? ahc.effectiveness : 1.0;
  result.bias_identified = ahc.bias_identified;
  result.bias_hat = ahc.bias;
  result.lambda_hat_mean = lambda_count > 0 ? lambda_sum / static_cast<double>(lambda_count) : result.lambda_hat;
  return result;
}

}  // namespace shc::fdd
