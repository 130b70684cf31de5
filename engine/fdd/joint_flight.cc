#include "engine/fdd/joint_flight.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "engine/fdd/ekf.h"
#include "engine/fdd/hover_loop.h"

namespace shc::fdd {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Effectiveness TrueEffectiveness(const model::ActuatorFault& fault, double t) {
  Effectiveness lambda = Effectiveness::Ones();
  if (fault.active()) lambda(fault.actuator) = model::HealthAt(fault, t, 0.0).effectiveness;
  return lambda;
}

void Finish(const JointDiagnoser& fdd, JointFlightResult& result) {
  const HealthBandDetector& band = fdd.band();
  RecordDetection(band, result);
  result.isolated_actuator = band.isolated();
  result.t_isolate = band.detect_time();
  result.lambda_hat = fdd.filter().effectiveness();
  result.max_persistent_deviation = band.max_persistent_deviation();
}
}  // namespace

double JointNees(const JointState& truth, const JointState& estimate, const JointMatrix& P) {
  const Eigen::LLT<JointMatrix> llt(P);
  if (llt.info() != Eigen::Success) return kNaN;
  const JointState e = truth - estimate;
  return e.dot(llt.solve(e));
}

JointFlightResult FlyJointFlight(const FddFlightSetup& setup, const JointFlightSpec& spec,
                                 std::vector<JointTraceRow>* trace) {
  JointDiagnoser fdd(setup.model, spec.fdd);
  const State& x_trim = setup.model.trim_state();
  fdd.Reset(x_trim);

  JointFlightResult result;
  result.t_settled = kNaN;
  if (trace != nullptr) trace->reserve(trace->size() + static_cast<std::size_t>(HoverSteps(setup, spec.duration_s)));
  const auto command = [&](const model::Plant&) {
    return Input((setup.model.trim_input() + setup.gain * (fdd.filter().model_state() - x_trim))
                     .cwiseMax(-1.0)
                     .cwiseMin(1.0));
  };
  const auto observe = [&](const model::Plant&, double t, const Input& v, const model::Measurement& y,
                           const State& x_true) {
    const JointDiagnoserStep step = fdd.Step(t, v, y);
    if (!step.ok) return false;
    JointState truth;
    truth << x_true, TrueEffectiveness(spec.fault, t);
    const Effectiveness lambda_error = truth.segment<kFailable>(kJointEffectiveness.start) - step.lambda_hat;
    const bool settled = (lambda_error.cwiseAbs().array() <= spec.settle_tolerance).all();
    if (!settled) result.t_settled = kNaN;
    else if (std::isnan(result.t_settled)) result.t_settled = t;
    double nees = 0.0;
    if (t >= spec.nees_start_s - 1e-9) {
      nees = JointNees(truth, fdd.filter().state(), fdd.filter().covariance());
      result.nees_sum += nees;
      result.nees_model_sum += Nees(x_true, fdd.filter().model_state(),
                                    fdd.filter().covariance().topLeftCorner<kStates, kStates>());
      result.nis_sum += step.nis;
      ++result.nees_count;
    }
    if (trace != nullptr) {
      trace->push_back({t, step.lambda_hat, truth.segment<kFailable>(kJointEffectiveness.start),
                        step.lambda_sigma, step.band.deviation, nees});
    }
    return true;
  };
  FlyHoverLoop(setup, spec, result, command, observe);
  Finish(fdd, result);
  return result;
}

}  // namespace shc::fdd
