#include "engine/fdd/fdd_flight.h"

#include <cmath>
#include <numbers>

#include "engine/common/check.h"
#include "engine/fdd/hover_loop.h"

namespace shc::fdd {
namespace {
model::TrimResult CheckedTrim(const model::HeliParameters& params) {
  model::TrimResult trim = model::Trim(params, 0.0);
  SHC_CHECK(trim.converged) << "hover trim did not converge, residual " << trim.residual_max;
  return trim;
}
}  // namespace

const char* ToString(FddFlightOutcome outcome) { return NameIn(kFddFlightOutcomeNames, outcome); }

FddFlightSetup MakeFddFlightSetup(const model::HeliParameters& params,
                                  const Matrix<kInputs, kStates>& gain) {
  const model::TrimResult trim = CheckedTrim(params);
  return FddFlightSetup{params, trim, SimplifiedModel(params, trim), gain};
}

FddFlightResult FlyFddFlight(const FddFlightSetup& setup, const FddFlightSpec& spec,
                             const LnnWeights& weights, std::vector<FddTraceRow>* trace) {
  FaultDiagnoser fdd(setup.model, weights, spec.fdd);
  const State& x_trim = setup.model.trim_state();
  const Input& u_trim = setup.model.trim_input();
  fdd.Reset(x_trim);

  FddFlightResult result;
  double lambda_sum = 0.0;
  long lambda_count = 0;
  if (trace != nullptr) trace->reserve(trace->size() + static_cast<std::size_t>(HoverSteps(setup, spec.duration_s)));

  const auto command = [&](const model::Plant& plant) {
    const State x_true_prev = DesignStateOf(plant.state());
    const State& x_fb = spec.feedback_from_estimate ? fdd.ekf().state() : x_true_prev;
    Input v = u_trim + setup.gain * (x_fb - x_trim);
    const int isolated = fdd.bank().isolated();
    if (spec.dither_amplitude > 0.0 && isolated >= 0) {
      const double phase = 2.0 * std::numbers::pi * spec.dither_frequency_hz *
                           (plant.time() - fdd.bank().isolate_time());
      v(isolated) += spec.dither_amplitude * std::sin(phase);
    }
    return Input(v.cwiseMax(-1.0).cwiseMin(1.0));
  };
  const auto observe = [&](const model::Plant& plant, double t, const Input& v, const model::Measurement& y,
                           const State& x_true) {
    const DiagnoserStep step = fdd.Step(t, v, y);
    if (!step.ok) return false;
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
    return true;
  };
  FlyHoverLoop(setup, spec, result, command, observe);

  const WssrDetector& detector = fdd.detector();
  RecordDetection(detector, result);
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
