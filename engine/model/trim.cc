#include "engine/model/trim.h"

#include <cmath>

#include <ceres/ceres.h>

namespace shc::model {
namespace {

constexpr int kUnknowns = 9;

struct TrimPoint {
  AirframeState state;
  RotorControls controls;
};

TrimPoint Assemble(const HeliParameters& params, double speed, const double* z) {
  TrimPoint t;
  t.controls.collective_rad = z[0];
  t.controls.longitudinal_rad = z[1];
  t.controls.lateral_rad = z[2];
  t.controls.tail_pitch_rad = z[3];
  t.controls.rotor_speed_command_rad_s = params.main_rotor.nominal_speed_rad_s;
  const double pitch = z[4], roll = z[5];
  AirframeState& x = t.state;
  x.setZero();
  x.segment<4>(kQuaternion.start) = QuaternionFromEuler(roll, pitch, 0.0);
  const Matrix3d r_nb = RotationFromQuaternion(x.segment<4>(kQuaternion.start));
  x.segment<3>(kVelocity.start) = r_nb.transpose() * Vector3d(speed, 0, 0);
  x(kFlapA) = z[6];
  x(kFlapB) = z[7];
  x(kRotorSpeedState) = params.main_rotor.nominal_speed_rad_s;
  x(kGovernorIntegral) = z[8];
  return t;
}

void Residuals(const HeliParameters& params, double speed, const double* z, double* out) {
  const TrimPoint t = Assemble(params, speed, z);
  const AirframeState dx = AirframeDerivative(params, t.state, t.controls);
  for (int i = 0; i < 3; ++i) out[i] = dx(kVelocity.start + i);
  for (int i = 0; i < 3; ++i) out[3 + i] = dx(kBodyRate.start + i);
  out[6] = dx(kFlapA);
  out[7] = dx(kFlapB);
  out[8] = dx(kRotorSpeedState);
}

struct TrimFunctor {
  const HeliParameters* params;
  double speed;
  bool operator()(const double* z, double* residual) const {
    Residuals(*params, speed, z, residual);
    return true;
  }
};

}  // namespace

TrimResult Trim(const HeliParameters& params, double speed_m_s) {
  // Starting point of docs/model.md §5.2: δcol ≈ 0.1, δr_cmd ≈ 0.07, ωi ≈ 26, the rest 0.
  double z[kUnknowns] = {0.1, 0.0, 0.0, 0.07 + params.tail_rotor.pitch_trim_offset_rad, 0.0, 0.0,
                         0.0, 0.0, 26.0};
  ceres::Problem problem;
  auto* cost = new ceres::NumericDiffCostFunction<TrimFunctor, ceres::RIDDERS, kUnknowns, kUnknowns>(
      new TrimFunctor{&params, speed_m_s});
  problem.AddResidualBlock(cost, nullptr, z);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-30;
  options.gradient_tolerance = 1e-30;
  options.parameter_tolerance = 1e-30;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  TrimResult r;
  r.speed_m_s = speed_m_s;
  r.iterations = static_cast<int>(summary.iterations.size());
  double res[kUnknowns];
  Residuals(params, speed_m_s, z, res);
  for (double v : res) r.residual_max = std::max(r.residual_max, std::abs(v));
  r.converged = std::isfinite(r.residual_max) && r.residual_max <= kTrimResidualTolerance;
  const TrimPoint t = Assemble(params, speed_m_s, z);
  r.state = t.state;
  r.controls = t.controls;
  r.servos = ServosFromControls(params.actuators, params.main_rotor, params.tail_rotor, t.controls,
                                /*apply_ring=*/false);
  AirframeDerivative(params, t.state, t.controls, {}, &r.outputs);
  r.pitch_rad = z[4];
  r.roll_rad = z[5];
  return r;
}

}  // namespace shc::model
