#include "engine/fdd/joint_diagnoser.h"

namespace shc::fdd {

JointDiagnoserOptions DefaultJointDiagnoserOptions(const model::HeliParameters& params) {
  JointDiagnoserOptions o;
  o.filter = DefaultJointEkfOptions(params);
  return o;
}

JointDiagnoser::JointDiagnoser(const SimplifiedModel& model, const JointDiagnoserOptions& options)
    : filter_(model, options.filter), band_(options.band) {}

void JointDiagnoser::Reset(const State& x0) {
  filter_.Reset(x0);
  band_.Reset();
}

JointDiagnoserStep JointDiagnoser::Step(double t, const Input& command, const MeasurementVector& y) {
  JointDiagnoserStep step;
  const Input v = command.cwiseMax(-1.0).cwiseMin(1.0);
  const JointEkfStep filtered = filter_.Step(v, y);
  step.ok = filtered.ok;
  step.nis = filtered.nis;
  step.lambda_hat = filter_.effectiveness();
  step.lambda_sigma = filter_.effectiveness_sigma();
  step.band = band_.Step(t, step.lambda_hat, step.lambda_sigma);
  if (step.band.isolated >= 0) step.isolated_effectiveness = step.lambda_hat(step.band.isolated);
  return step;
}

}  // namespace shc::fdd
