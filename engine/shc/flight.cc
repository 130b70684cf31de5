#include "engine/shc/flight.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/common/check.h"
#include "engine/common/random.h"
#include "engine/control/anti_windup.h"
#include "engine/control/dare.h"
#include "engine/model/canonical.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"

namespace shc {
namespace {

constexpr int kExt = 18;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Below this the rotor no longer supports flight: lost control.
constexpr double kMinRotorSpeedFraction = 0.6;

std::optional<double> Opt(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

// References every `spacing` metres along the polyline, ending exactly at the goal.
std::vector<Vector3d> ReferencesAlong(const std::vector<Vector3d>& path, double spacing) {
  std::vector<Vector3d> refs{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vector3d a = path[i - 1], b = path[i];
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / spacing)));
    for (int k = 1; k <= n; ++k) refs.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return refs;
}

// Distance from p to the polyline.
double DistanceToPath(const std::vector<Vector3d>& path, const Vector3d& p) {
  if (path.size() == 1) return (p - path.front()).norm();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vector3d a = path[i - 1], d = path[i] - a;
    const double len2 = d.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (a + s * d)).norm());
  }
  return best;
}

Vector<5> TrueEffectiveness(const model::ActuatorFault& f) {
  Vector<5> lambda = Vector<5>::Ones();
  if (!f.active()) return lambda;
  const bool zero = f.kind == model::FaultKind::kStuck || f.kind == model::FaultKind::kHardOver;
  lambda(f.actuator) = zero ? 0.0 : f.effectiveness;
  return lambda;
}

}  // namespace

const char* ArmName(Arm arm) {
  switch (arm) {
    case Arm::kShc: return "shc";
    case Arm::kReconfigOnly: return "reconfig_only";
    case Arm::kNoFtc: return "no_ftc";
    case Arm::kOracleFdd: return "oracle_fdd";
  }
  return "?";
}

bool ArmFromName(const std::string& name, Arm* arm) {
  for (int i = 0; i < kNumArms; ++i) {
    if (name == ArmName(static_cast<Arm>(i))) {
      *arm = static_cast<Arm>(i);
      return true;
    }
  }
  return false;
}

ControllerProvider MakeLqrProvider(const model::DesignModel& design, const ControllerWeights& weights) {
  return [design, weights](const Vector<5>& effectiveness) {
    ControllerDesign out;
    const control::ExtendedSystem sys =
        control::BuildExtendedSystem(design.Ad, design.Bd, design.C, design.Ts, effectiveness);
    const MatrixXd q = weights.state.asDiagonal();
    const MatrixXd r = weights.input.asDiagonal();
    const control::DareResult dare = control::SolveDare(sys.A, sys.B, q, r);
    if (dare.outcome != control::DareOutcome::kSuccess) {
      out.message = "LQR: " + dare.message;
      return out;
    }
    out.ok = true;
    out.K = dare.K;
    return out;
  };
}

FlightContext MakeFlightContext(const model::HeliParameters& params, const fdd::LnnWeights& lnn,
                                const ControllerWeights& weights) {
  FlightContext c;
  c.params = params;
  c.model_hash = model::ModelHash(params);
  c.trim = model::Trim(params, 0.0);
  c.lnn = lnn;
  if (!c.trim.converged) return c;
  c.design = model::ReduceToDesign(model::LinearizeFull(params, c.trim), params.integration.control_period_s);
  c.fdd_model = std::make_shared<fdd::SimplifiedModel>(params, c.trim);
  c.controllers = MakeLqrProvider(c.design, weights);
  return c;
}

FlightResult Fly(const FlightContext& context, const FlightSpec& spec, Arm arm) {
  FlightResult result;
  FlightRecord& r = result.record;
  r.flight_index = spec.flight_index;
  r.arm = ArmName(arm);
  r.seed = spec.seed;
  const model::ActuatorFault& fault = spec.fault;
  if (fault.active()) {
    r.fault_actuator = fault.actuator;
    r.fault_kind = model::FaultKindName(fault.kind);
    r.t_fault = fault.onset_s;
    r.fault_lambda = fault.effectiveness;
    r.fault_bias = fault.bias;
  }
  if (!context.trim.converged || !context.fdd_model || !context.controllers) {
    r.outcome = FlightOutcome::kError;
    r.message = "flight context not initialised (hover trim failed)";
    return result;
  }
  SHC_CHECK(!spec.scene.path.empty()) << "scene without path nodes";
  const model::HeliParameters& params = context.params;
  const double ts = params.integration.control_period_s;
  const int periods = static_cast<int>(std::lround(spec.duration_s / ts));

  // ---- initial state, plant, sensors, FDD ----
  model::AirframeState x0 = context.trim.state;
  x0.segment<3>(model::kPosition.start) += spec.scene.path.front() + spec.initial_position_offset_m;
  model::Plant plant(params, x0, context.trim.servos);
  plant.SetFault(fault);
  model::SensorParameters sensor_params = params.sensors;
  sensor_params.position_sigma_m *= spec.sensor_noise_scale;
  sensor_params.velocity_sigma_m_s *= spec.sensor_noise_scale;
  sensor_params.attitude_sigma_rad *= spec.sensor_noise_scale;
  sensor_params.rate_sigma_rad_s *= spec.sensor_noise_scale;
  model::SensorModel sensors(sensor_params, RandomStream(spec.seed, static_cast<std::uint64_t>(spec.flight_index),
                                                         StreamId("sensors")));
  fdd::FaultDiagnoser diagnoser(*context.fdd_model, context.lnn, spec.fdd);
  fdd::State start = context.fdd_model->trim_state();
  start.segment<3>(0) += spec.scene.path.front();
  diagnoser.Reset(start);

  // ---- controller and references ----
  ControllerDesign design = context.controllers(Vector<5>::Ones());
  r.synthesis_ms += design.synthesis_ms;
  if (!design.ok) {
    r.outcome = FlightOutcome::kInfeasibleSynthesis;
    r.message = design.message;
    return result;
  }
  const fdd::State x_trim = context.fdd_model->trim_state();
  const fdd::Input u_trim = context.fdd_model->trim_input();
  const std::vector<Vector3d> refs = ReferencesAlong(spec.scene.path, spec.scene.reference_spacing_m);
  std::size_t ref_index = std::min<std::size_t>(1, refs.size() - 1);
  const double switch_radius = 0.5 * spec.scene.reference_spacing_m;
  const Vector3d goal = spec.scene.path.back();

  Vector<4> integrator = Vector<4>::Zero();
  fdd::Input command = u_trim;
  bool reconfigured = false;
  double wssr_pre = kNaN, wssr_post = kNaN;
  double saturated_run_s = 0.0;
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_tracking = 0.0;
  if (spec.trace_every > 0) result.trace.reserve(static_cast<std::size_t>(periods / spec.trace_every + 2));

  FlightOutcome outcome = FlightOutcome::kTimeout;
  bool ended = false;
  for (int k = 0; k <= periods && !ended; ++k) {
    const double t = k * ts;
    const model::AirframeState& x = plant.state();

    // ---- envelope and geometry on the true state ----
    const Vector3d position = x.segment<3>(model::kPosition.start);
    const Vector3d euler = model::EulerFromQuaternion(x.segment<4>(model::kQuaternion.start));
    if (!plant.finite()) {
      outcome = FlightOutcome::kLostControl;
      r.message = "non-finite state";
      break;
    }
    if (std::abs(euler(0)) > spec.max_attitude_rad || std::abs(euler(1)) > spec.max_attitude_rad ||
        x(model::kRotorSpeedState) < kMinRotorSpeedFraction * params.main_rotor.nominal_speed_rad_s) {
      outcome = FlightOutcome::kLostControl;
      r.message = "attitude or rotor-speed envelope exceeded";
      break;
    }
    const double deviation = DistanceToPath(spec.scene.path, position);
    max_tracking = std::max(max_tracking, deviation);
    if (deviation > spec.max_path_deviation_m) {
      outcome = FlightOutcome::kLostControl;
      r.message = "left the path corridor";
      break;
    }
    for (const SphereObstacle& o : spec.scene.obstacles) {
      const double clearance = (position - o.center).norm() - o.radius_m;
      min_clearance = std::min(min_clearance, clearance);
      if (clearance < 0.0) {
        outcome = FlightOutcome::kCollision;
        ended = true;
      }
    }
    if (ended || k == periods) break;

    // ---- sensors and FDD ----
    const model::Measurement y = sensors.Measure(x);
    const fdd::DiagnoserStep fdd_step = diagnoser.Step(t, command, y);
    if (fault.active() && t >= fault.onset_s) {
      wssr_post = std::isnan(wssr_post) ? fdd_step.detection.wssr : std::max(wssr_post, fdd_step.detection.wssr);
    } else {
      wssr_pre = std::isnan(wssr_pre) ? fdd_step.detection.wssr : std::max(wssr_pre, fdd_step.detection.wssr);
    }
    const int isolated = diagnoser.bank().isolated();
    if (isolated >= 0 && !r.t_isolate) r.t_isolate = t;

    // ---- arm logic: reconfiguration ----
    if (!reconfigured) {
      Vector<5> lambda = Vector<5>::Ones();
      bool redesign = false;
      if (arm == Arm::kOracleFdd && fault.active() && t >= fault.onset_s) {
        lambda = TrueEffectiveness(fault);
        redesign = true;
      } else if ((arm == Arm::kShc || arm == Arm::kReconfigOnly) && isolated >= 0 && diagnoser.ahc().valid &&
                 t >= *r.t_isolate + spec.identification_delay_s) {
        const double lambda_hat = std::clamp(diagnoser.ahc().effectiveness, 0.0, 1.0);
        lambda(isolated) = std::floor(lambda_hat / spec.lambda_grid + 1e-9) * spec.lambda_grid;
        redesign = true;
      }
      if (redesign) {
        reconfigured = true;
        const ControllerDesign post = context.controllers(lambda);
        r.synthesis_ms += post.synthesis_ms;
        if (post.ok) {
          design = post;
          integrator.setZero();  // the integrator restarts with the new gain (bumpless enough at hover)
        } else {
          r.message = "reconfiguration infeasible: " + post.message;
        }
        if (arm == Arm::kShc && post.ok && post.has_sets) {
          // Evaluator (seed §6): state and reference against the post-fault sets.
          Vector<kExt> xe;
          xe << diagnoser.ekf().state() - x_trim, integrator;
          r.in_safety_region_at_detection = xe.dot(post.P * xe) <= 1.0;
        }
      }
    }

    // ---- reference sequence ----
    const fdd::State& estimate = diagnoser.ekf().state();
    const Vector3d estimated_position = estimate.segment<3>(0);
    while (ref_index + 1 < refs.size() && (estimated_position - refs[ref_index]).norm() < switch_radius) {
      ++ref_index;
    }
    const Vector3d ref = refs[ref_index];

    // ---- control: v = u* + K [xh; e];  e ← e + Ts (ref − C xh) − Ts Ec φ(v) ----
    Vector<kExt> xe;
    xe << estimate - x_trim, integrator;
    command = u_trim + design.K * xe;
    fdd::Input saturated = command.cwiseMax(-1.0).cwiseMin(1.0);
    const fdd::Input phi = command - saturated;
    const Vector<4> output(estimate(0) - x_trim(0), estimate(1) - x_trim(1), estimate(2) - x_trim(2),
                           estimate(8) - x_trim(8));
    const Vector<4> reference(ref(0), ref(1), ref(2), 0.0);
    integrator += ts * (reference - output) - ts * (design.Ec * phi);

    plant.Step(command);
    const bool any_clipped = plant.clipped().head<4>().any();
    if (any_clipped) {
      r.time_saturated_s += ts;
      saturated_run_s += ts;
    } else {
      saturated_run_s = 0.0;
    }
    if (spec.trace_every > 0 && k % spec.trace_every == 0) {
      TraceRow row;
      row.t = t;
      row.position = position;
      row.reference = ref;
      row.attitude = euler;
      row.command = command;
      row.actuator = plant.actuator_command();
      row.wssr = fdd_step.detection.wssr;
      row.isolation_residual = fdd_step.isolation.mean_residual;
      row.isolated = isolated;
      row.lambda_hat = diagnoser.ahc().valid ? diagnoser.ahc().effectiveness : 1.0;
      result.trace.push_back(row);
    }
  }

  // ---- outcome ----
  const Vector3d final_position = plant.state().segment<3>(model::kPosition.start);
  r.flight_time_s = plant.time();
  r.final_position_error_m = plant.finite() ? Opt((final_position - goal).norm()) : std::nullopt;
  r.max_tracking_error_m = max_tracking;
  if (!spec.scene.obstacles.empty() && std::isfinite(min_clearance)) r.min_clearance_m = min_clearance;
  if (outcome == FlightOutcome::kTimeout) {
    if (r.final_position_error_m && *r.final_position_error_m <= spec.scene.goal_tolerance_m) {
      outcome = FlightOutcome::kReachedGoal;
    } else if (saturated_run_s >= spec.saturation_window_s) {
      outcome = FlightOutcome::kSaturatedUnrecovered;
    }
  }
  r.outcome = outcome;

  // ---- FDD record ----
  const fdd::WssrDetector& detector = diagnoser.detector();
  r.t_alarm = Opt(detector.alarm_time());
  r.t_detect = Opt(detector.detect_time());
  if (detector.detected()) {
    const bool before_onset = !fault.active() || detector.detect_time() < fault.onset_s;
    r.false_alarm = before_onset;
    r.false_alarm_count = before_onset ? 1 : 0;
    r.detected = fault.active() && !before_onset;
    if (r.detected) r.detection_delay_s = detector.detect_time() - fault.onset_s;
  }
  r.wssr_max_pre_onset = Opt(wssr_pre);
  r.wssr_max_post_onset = Opt(wssr_post);
  r.isolated_actuator = diagnoser.bank().isolated();
  if (diagnoser.ahc().valid) {
    r.lambda_hat = diagnoser.ahc().effectiveness;
    if (diagnoser.ahc().bias_identified) r.bias_hat = diagnoser.ahc().bias;
  }
  return result;
}

}  // namespace shc
