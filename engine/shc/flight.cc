#include "engine/shc/flight.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "engine/common/check.h"
#include "engine/common/random.h"
#include "engine/control/anti_windup.h"
#include "engine/control/dare.h"
#include "engine/model/canonical.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"
#include "engine/model/turbulence.h"
#include "engine/planning/ellipsoid.h"
#include "engine/planning/path.h"
#include "engine/shc/safety_monitor.h"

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

Vector<5> TrueEffectiveness(const model::ActuatorFault& f) {
  Vector<5> lambda = Vector<5>::Ones();
  if (!f.active()) return lambda;
  const bool zero = f.kind == model::FaultKind::kStuck || f.kind == model::FaultKind::kHardOver;
  lambda(f.actuator) = zero ? 0.0 : f.effectiveness;
  return lambda;
}

// ---- reference legs -------------------------------------------------------------------------

// One reference of the flight with the controller used while tracking it.
struct Leg {
  Vector3d centre = Vector3d::Zero();
  double path_parameter = 0.0;
  ControllerDesign design;
  Vector<kExt> equilibrium = Vector<kExt>::Zero();  // x̄ offset of the loop's equilibrium
};

ControllerDesign DesignFromEntry(const control::LibraryEntry& entry) {
  ControllerDesign d;
  d.ok = entry.ok();
  d.message = entry.result.message;
  d.key = entry.key;
  d.synthesis_ms = entry.loaded_from_store ? 0.0 : entry.synthesis_ms;
  if (!d.ok) return d;
  d.K = entry.result.K;
  d.Ec = entry.result.Ec;
  d.P = entry.result.P;
  d.Qr = entry.result.Qr;
  d.has_sets = true;
  return d;
}

// Equilibrium of the closed loop about a centre when a fault with effectiveness λ and bias
// ū (absolute) acts on `actuator`: x_eq = (I − A − B K)⁻¹ D1 (ū − s*) (anti_windup.h). Zero for
// the healthy loop.
Vector<kExt> Equilibrium(const control::LibraryEntry& entry, int actuator, double bias,
                         const Vector<5>& trim_servos) {
  Vector<kExt> x = Vector<kExt>::Zero();
  if (actuator < 0 || !entry.ok()) return x;
  VectorXd w = VectorXd::Zero(5);
  w(actuator) = bias - trim_servos(actuator);
  const MatrixXd a_cl = entry.system.A + entry.system.B * entry.result.K;
  const MatrixXd lhs = MatrixXd::Identity(kExt, kExt) - a_cl;
  x = lhs.partialPivLu().solve(entry.system.D1 * w);
  return x;
}

struct LegPlan {
  bool ok = false;
  std::string message;
  std::vector<Leg> legs;
  int solves = 0;
};

// ISBP (or a single design for a one-node path) through the library for one fault condition.
LegPlan PlanLegs(const FlightContext& context, const Scene& scene, const control::DesignRequest& request,
                 double start_parameter) {
  LegPlan plan;
  std::vector<planning::SphereObstacle> obstacles;
  for (const SphereObstacle& o : scene.obstacles) obstacles.push_back({o.center, o.radius_m});
  const Vector<5> trim_servos = context.trim.servos;
  if (scene.path.size() < 2) {
    control::DesignRequest r = request;
    r.clearance_m = planning::MinSurfaceDistance(scene.path.front(), obstacles) - context.isbp.design_margin_m;
    if (!std::isfinite(r.clearance_m)) r.clearance_m = std::numeric_limits<double>::infinity();
    const auto entry = context.library->Get(r);
    Leg leg;
    leg.centre = scene.path.front();
    leg.design = DesignFromEntry(*entry);
    leg.equilibrium = Equilibrium(*entry, request.actuator, request.bias, trim_servos);
    plan.ok = leg.design.ok;
    plan.message = leg.design.message;
    plan.legs.push_back(leg);
    return plan;
  }
  planning::IsbpOptions options = context.isbp;
  options.start_path_parameter = start_parameter;
  const planning::IsbpPlan isbp = planning::PlanIsbp(planning::Polyline(scene.path), obstacles, *context.library,
                                                     request, options);
  plan.ok = isbp.outcome == planning::IsbpOutcome::kReachedGoal;
  plan.message = std::string("ISBP: ") + planning::ToString(isbp.outcome) + (isbp.message.empty() ? "" : ": ") +
                 isbp.message;
  for (const planning::IsbpReference& ref : isbp.references) {
    Leg leg;
    leg.centre = ref.centre;
    leg.path_parameter = ref.path_parameter;
    if (ref.design) {
      leg.design = DesignFromEntry(*ref.design);
      leg.equilibrium = Equilibrium(*ref.design, request.actuator, request.bias, trim_servos);
    }
    if (leg.design.ok) plan.legs.push_back(leg);
  }
  if (plan.legs.empty()) plan.ok = false;
  return plan;
}

// Legs every `spacing` metres with one provider design (no library).
LegPlan FixedLegs(const Scene& scene, const ControllerDesign& design) {
  LegPlan plan;
  plan.ok = design.ok;
  plan.message = design.message;
  double s = 0.0;
  Vector3d previous = scene.path.front();
  for (const Vector3d& c : ReferencesAlong(scene.path, scene.reference_spacing_m)) {
    s += (c - previous).norm();
    previous = c;
    Leg leg;
    leg.centre = c;
    leg.path_parameter = s;
    leg.design = design;
    plan.legs.push_back(leg);
  }
  return plan;
}

// Integrator value that keeps the command v − u* = K [xh; e] continuous when the gain changes
// from K_old (with e_old) to K_new: least squares in e (5 equations, 4 unknowns).
Vector<4> BumplessIntegrator(const Matrix<5, 18>& k_old, const Matrix<5, 18>& k_new, const Vector<14>& xh,
                             const Vector<4>& e_old) {
  Vector<18> x_old;
  x_old << xh, e_old;
  const Vector<5> target = k_old * x_old - k_new.leftCols<14>() * xh;
  const Matrix<5, 4> ke = k_new.rightCols<4>();
  return ke.colPivHouseholderQr().solve(target);
}

// Integrator value for which the first command u* + K [xh; e] is the plant's own trim s_w (least
// squares in e: 5 equations, 4 unknowns), so a flight in a world starts as if its loop had settled.
Vector<4> TrimmedIntegrator(const Matrix<5, 18>& k, const Vector<14>& xh, const Vector<5>& trim_offset) {
  const Vector<5> target = trim_offset - k.leftCols<14>() * xh;
  const Matrix<5, 4> ke = k.rightCols<4>();
  return ke.colPivHouseholderQr().solve(target);
}

// The flight's turbulence: the Dryden filter at the control period and its own normal stream.
class FlightTurbulence {
 public:
  FlightTurbulence(const FlightSpec& spec, const model::HeliParameters& plant_params, double ts)
      : stream_(spec.seed, static_cast<std::uint64_t>(spec.flight_index), StreamId("turbulence")),
        axes_(MeanWindAxes(spec.world)) {
    const model::EnvironmentParameters& env = plant_params.environment;
    steady_ = Vector3d(env.wind_north_m_s, env.wind_east_m_s, env.wind_down_m_s);
    on_ = spec.world.dryden && spec.world.w20_m_s > 0.0;
    if (!on_) return;
    const Vector3d ground = (spec.scene.path.back() - spec.scene.path.front()) / spec.duration_s;
    filter_.emplace(model::LowAltitudeScales(spec.world.w20_m_s, spec.world.altitude_m),
                    model::TurbulenceAirspeed((steady_ - ground).norm()), ts);
    filter_->Start(Normals());
  }
  /// The gust of this period (mean-wind axes) and the total wind in NED; advances the filter.
  void Next(Vector3d* gust_w, Vector3d* wind_n) {
    *gust_w = on_ ? filter_->velocity() : Vector3d::Zero();
    *wind_n = steady_ + axes_ * *gust_w;
    if (on_) filter_->Step(Normals());
  }
  bool on() const { return on_; }

 private:
  model::TurbulenceNormals Normals() {
    model::TurbulenceNormals n;
    for (int i = 0; i < model::kTurbulenceNormals; ++i) n(i) = stream_.Normal();
    return n;
  }
  RandomStream stream_;
  Matrix3d axes_;
  Vector3d steady_ = Vector3d::Zero();
  bool on_ = false;
  std::optional<model::DrydenTurbulence> filter_;
};

}  // namespace

void UseControllerLibrary(FlightContext* context, std::shared_ptr<control::ControllerLibrary> library) {
  context->library = std::move(library);
}

const char* ArmName(Arm arm) { return NameIn(kArmNames, arm); }

std::optional<Arm> ArmFromName(std::string_view name) { return FromNameIn(kArmNames, name); }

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

FlightResult Fly(const FlightContext& context, const FlightSpec& spec, Arm arm, WssrMaxima* wssr_maxima) {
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

  // ---- the world: plant parameters, trim in the plant's wind (world.h) ----
  const World& world = spec.world;
  const bool still = world.IsStill();
  result.plant_parameters = still ? params : PlantParameters(params, world);
  const model::HeliParameters& plant_params = result.plant_parameters;
  model::TrimResult world_trim;
  if (!still) {
    world_trim = model::Trim(plant_params, 0.0);
    if (!world_trim.converged) {
      r.outcome = FlightOutcome::kError;
      r.message = "no hover trim in this world (wind and plant parameters): max residual " +
                  std::to_string(world_trim.residual_max);
      return result;
    }
  }
  const model::TrimResult& start_trim = still ? context.trim : world_trim;

  // ---- initial state, plant, sensors, FDD ----
  model::AirframeState x0 = start_trim.state;
  x0.segment<3>(model::kPosition.start) += spec.scene.path.front() + spec.initial_position_offset_m;
  model::Plant plant(plant_params, x0, start_trim.servos);
  plant.SetFault(fault);
  model::SensorParameters sensor_params = params.sensors;
  auto scale = [&](SensorGroup g) { return world.noise_scale[static_cast<int>(g)].value_or(spec.sensor_noise_scale); };
  sensor_params.position_sigma_m *= scale(SensorGroup::kPosition);
  sensor_params.velocity_sigma_m_s *= scale(SensorGroup::kVelocity);
  sensor_params.attitude_sigma_rad *= scale(SensorGroup::kAttitude);
  sensor_params.rate_sigma_rad_s *= scale(SensorGroup::kRate);
  model::SensorModel sensors(sensor_params, RandomStream(spec.seed, static_cast<std::uint64_t>(spec.flight_index),
                                                         StreamId("sensors")));
  model::Measurement sensor_bias;
  for (int g = 0; g < kNumSensorGroups; ++g) sensor_bias.segment<3>(3 * g) = world.sensor_bias[g];
  FlightTurbulence turbulence(spec, plant_params, ts);
  fdd::FaultDiagnoser diagnoser(*context.fdd_model, context.lnn, spec.fdd);
  fdd::State start = context.fdd_model->trim_state();
  if (!still) start = model::ToEuler(start_trim.state).head<14>();  // the filter starts on the true trim
  start.segment<3>(0) += spec.scene.path.front();
  diagnoser.Reset(start);

  // ---- controller and reference legs ----
  const fdd::State x_trim = context.fdd_model->trim_state();
  const fdd::Input u_trim = context.fdd_model->trim_input();
  const bool library_mode = context.library != nullptr;
  LegPlan plan;
  if (library_mode) {
    plan = PlanLegs(context, spec.scene, control::DesignRequest{}, 0.0);
  } else {
    plan = FixedLegs(spec.scene, context.controllers(Vector<5>::Ones()));
  }
  std::set<std::string> designs_used;  // synthesis time counted once per distinct design
  auto count_synthesis = [&](const ControllerDesign& d) {
    if (d.key.empty() || designs_used.insert(d.key).second) r.synthesis_ms += d.synthesis_ms;
  };
  for (const Leg& leg : plan.legs) count_synthesis(leg.design);
  if (!plan.ok) {
    r.outcome = FlightOutcome::kInfeasibleSynthesis;
    r.message = plan.message;
    return result;
  }
  std::vector<Leg> legs = std::move(plan.legs);
  // The plans' sets of a traced flight (an 18×18 inverse per reference: not in campaign flights).
  auto record_sets = [&](int plan_number, double t_plan, std::size_t from) {
    if (spec.trace_every <= 0) return;
    for (std::size_t j = from; j < legs.size(); ++j) {
      const ControllerDesign& d = legs[j].design;
      if (!d.has_sets) continue;
      PlannedSet set;
      set.plan = plan_number;
      set.t_s = t_plan;
      set.index = static_cast<int>(j - from);
      set.centre = legs[j].centre;
      set.reachable_shape = planning::SlicedShape(MatrixXd(d.Qr));
      set.invariant_centre = legs[j].centre + legs[j].equilibrium.head<3>();
      set.invariant_shape = planning::ProjectedShape(MatrixXd(d.P));
      result.sets.push_back(set);
    }
  };
  record_sets(0, 0.0, 0);
  std::size_t leg = 0;
  const double switch_radius = 0.5 * spec.scene.reference_spacing_m;
  const Vector3d goal = spec.scene.path.back();
  // The path as a polyline (a one-node scene is a point: its distance is to the goal).
  const std::optional<planning::Polyline> path =
      spec.scene.path.size() >= 2 ? std::optional<planning::Polyline>(planning::Polyline(spec.scene.path))
                                  : std::nullopt;

  // Deviation of the estimate about a leg's centre: [xh − x_c; e] − equilibrium.
  auto deviation = [&](const fdd::State& estimate, const Leg& l, const Vector<4>& e) {
    Vector<kExt> x;
    x << estimate - x_trim, e;
    x.head<3>() -= l.centre;
    return Vector<kExt>(x - l.equilibrium);
  };

  Vector<4> integrator = Vector<4>::Zero();
  fdd::Input command = u_trim;
  // What healthy servos make of the commands: the FDD's input model includes the known rate
  // limits (a command step is slewed, not jumped), so manoeuvres are not mistaken for faults.
  fdd::Input servo_model = u_trim;
  const model::ActuatorParameters& act = params.actuators;
  const Vector<5> max_slew = ts * (Vector<5>() << act.swash_rate_limit_per_s, act.swash_rate_limit_per_s,
                                   act.swash_rate_limit_per_s, act.tail_rate_limit_per_s,
                                   act.rotor_speed_rate_limit_per_s).finished();
  if (!still) {
    servo_model = start_trim.servos;
    Vector<14> xh = start - x_trim;
    xh.head<3>() -= legs[0].centre;
    integrator = TrimmedIntegrator(legs[0].design.K, xh, start_trim.servos - u_trim);
  }
  bool reconfigured = false;
  double wssr_pre = kNaN, wssr_post = kNaN;
  double saturated_run_s = 0.0;
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_tracking = 0.0;
  if (spec.trace_every > 0) result.trace.reserve(static_cast<std::size_t>(periods / spec.trace_every + 2));

  FlightOutcome outcome = FlightOutcome::kTimeout;
  bool ended = false;
  SafetyMonitor safety(spec, params.main_rotor.nominal_speed_rad_s);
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
    const double path_deviation =
        path ? (path->PointAt(path->Project(position)) - position).norm() : (position - goal).norm();
    max_tracking = std::max(max_tracking, path_deviation);
    if (path_deviation > spec.max_path_deviation_m) {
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
    model::Measurement y = sensors.Measure(x);
    if (!still) y += sensor_bias;
    const fdd::DiagnoserStep fdd_step = diagnoser.Step(t, servo_model, y);
    if (fault.active() && t >= fault.onset_s) {
      wssr_post = std::isnan(wssr_post) ? fdd_step.detection.wssr : std::max(wssr_post, fdd_step.detection.wssr);
    } else {
      wssr_pre = std::isnan(wssr_pre) ? fdd_step.detection.wssr : std::max(wssr_pre, fdd_step.detection.wssr);
    }
    const int isolated = diagnoser.bank().isolated();
    if (isolated >= 0 && !r.t_isolate) r.t_isolate = t;
    const fdd::State& estimate = diagnoser.ekf().state();

    // ---- arm logic: reconfiguration, evaluation, re-planning ----
    if (!reconfigured && arm != Arm::kNoFtc) {
      control::DesignRequest request;
      bool redesign = false;
      if (arm == Arm::kOracleFdd && fault.active() && t >= fault.onset_s) {
        request.actuator = fault.actuator;
        request.effectiveness = TrueEffectiveness(fault)(fault.actuator);
        if (fault.kind == model::FaultKind::kStuck || fault.kind == model::FaultKind::kHardOver) {
          request.bias = fault.kind == model::FaultKind::kHardOver ? fault.hard_over_position
                                                                   : plant.servo_position()(fault.actuator);
        } else {
          request.bias = fault.bias;
        }
        redesign = true;
      } else if ((arm == Arm::kShc || arm == Arm::kReconfigOnly) && isolated >= 0 && diagnoser.ahc().valid &&
                 t >= *r.t_isolate + spec.identification_delay_s) {
        request.actuator = isolated;
        request.effectiveness = std::floor(std::clamp(diagnoser.ahc().effectiveness, 0.0, 1.0) / spec.lambda_grid +
                                           1e-9) * spec.lambda_grid;
        if (diagnoser.ahc().bias_identified) request.bias = std::clamp(diagnoser.ahc().bias, -1.0, 1.0);
        redesign = true;
      }
      if (redesign) {
        reconfigured = true;
        const Matrix<5, 18> k_before = legs[leg].design.K;
        const Vector<14> xh = estimate - x_trim;
        std::vector<Leg> replacement;
        if (!library_mode) {
          Vector<5> lambda = Vector<5>::Ones();
          lambda(request.actuator) = request.effectiveness;
          const ControllerDesign post = context.controllers(lambda);
          count_synthesis(post);
          if (post.ok) {
            for (std::size_t j = leg; j < legs.size(); ++j) legs[j].design = post;
          } else {
            r.message = "reconfiguration infeasible: " + post.message;
          }
        } else {
          // Post-fault designs for the remaining references (reconfig_only, and shc when the
          // reference stays reachable); shc re-plans when it does not.
          const double s_from = legs[leg > 0 ? leg - 1 : 0].path_parameter;
          bool replan = false;
          if (arm == Arm::kShc || arm == Arm::kOracleFdd) {
            const LegPlan here = PlanLegs(context, Scene{{legs[leg].centre}, spec.scene.obstacles,
                                                          spec.scene.goal_tolerance_m, spec.scene.reference_spacing_m},
                                          request, 0.0);
            if (!here.legs.empty()) count_synthesis(here.legs.front().design);
            if (here.ok) {
              const Leg& pf = here.legs.front();
              const Vector<kExt> xbar = deviation(estimate, pf, integrator);
              r.in_safety_region_at_detection = xbar.dot(pf.design.P * xbar) <= 1.0;
              const Vector3d from = legs[leg > 0 ? leg - 1 : 0].centre;
              const Vector4d step(legs[leg].centre(0) - from(0), legs[leg].centre(1) - from(1),
                                  legs[leg].centre(2) - from(2), 0.0);
              r.reference_reachable = step.dot(pf.design.Qr * step) <= 1.0;
              replan = !*r.reference_reachable;
            } else {
              r.message = "post-fault design infeasible: " + here.message;
            }
          }
          if (replan) {
            Scene rest = spec.scene;
            const LegPlan fresh = PlanLegs(context, rest, request, s_from);
            for (const Leg& l : fresh.legs) count_synthesis(l.design);
            if (fresh.ok) {
              replacement = fresh.legs;
              r.replanned = true;
              ++r.replans;
            } else {
              r.message = "re-planning failed: " + fresh.message;
            }
          }
          if (replacement.empty()) {
            // Same references, post-fault designs.
            for (std::size_t j = leg; j < legs.size(); ++j) {
              const LegPlan one = PlanLegs(context, Scene{{legs[j].centre}, spec.scene.obstacles,
                                                           spec.scene.goal_tolerance_m, spec.scene.reference_spacing_m},
                                           request, 0.0);
              if (!one.ok) continue;  // keep the nominal design for that reference
              count_synthesis(one.legs.front().design);
              legs[j].design = one.legs.front().design;
              legs[j].equilibrium = one.legs.front().equilibrium;
            }
          } else {
            legs.erase(legs.begin() + static_cast<std::ptrdiff_t>(leg), legs.end());
            legs.insert(legs.end(), replacement.begin(), replacement.end());
          }
        }
        record_sets(1, t, leg);
        integrator = BumplessIntegrator(k_before, legs[leg].design.K, xh - (Vector<14>() << legs[leg].centre,
                                        Vector<11>::Zero()).finished(), integrator);
      }
    }

    // ---- reference switching ----
    while (leg + 1 < legs.size()) {
      const Leg& next = legs[leg + 1];
      bool take = false;
      if (library_mode) {
        // Inside the projection of S(next) on the plant states: some integrator value puts the
        // extended state in S, min_e x̄ᵀPx̄ = x̄hᵀ(P_hh − P_he P_ee⁻¹ P_eh)x̄h ≤ 1. The integrator
        // itself is carried over (it holds the trim correction of the current condition, e.g.
        // an undiagnosed fault), so the switch needs no knowledge of the fault.
        const Vector<kExt> xbar = deviation(estimate, next, integrator);
        const Vector<14> xh = xbar.head<14>();
        const Matrix<4, 4> p_ee = next.design.P.bottomRightCorner<4, 4>();
        const Matrix<4, 14> p_eh = next.design.P.bottomLeftCorner<4, 14>();
        const Matrix<14, 14> schur =
            next.design.P.topLeftCorner<14, 14>() - p_eh.transpose() * p_ee.ldlt().solve(p_eh);
        take = xh.dot(schur * xh) <= 1.0;
      } else {
        take = (estimate.segment<3>(0) - legs[leg].centre).norm() < switch_radius;
      }
      if (!take) break;
      ++leg;
    }
    const Leg& current = legs[leg];

    // ---- control: v = u* + K [xh − x_c; e];  e ← e + Ts (ref − C xh) − Ts Ec φ(v) ----
    Vector<kExt> xe;
    xe << estimate - x_trim, integrator;
    xe.head<3>() -= current.centre;
    // The controller output is limited to the servo range, σ(v) of seed E110 (the synthesis'
    // headroom assumes it); the plant then applies the fault and clips again (a no-op unless
    // the faulty servo is driven past its travel).
    const fdd::Input unsaturated = u_trim + current.design.K * xe;
    command = unsaturated.cwiseMax(-1.0).cwiseMin(1.0);
    const fdd::Input phi = unsaturated - command;
    // ref − C xh about the centre: the reference is the centre itself (ψ_ref = 0).
    const Vector<4> output_error(-xe(0), -xe(1), -xe(2), -xe(8));
    integrator += ts * output_error - ts * (current.design.Ec * phi);

    Vector3d gust = Vector3d::Zero(), wind = Vector3d::Zero();
    if (turbulence.on()) {
      turbulence.Next(&gust, &wind);
      plant.SetWind(wind);
    } else if (spec.trace_every > 0) {
      turbulence.Next(&gust, &wind);  // the steady wind, for the trace
    }
    plant.Step(command);
    servo_model += (command - servo_model).cwiseMax(-max_slew).cwiseMin(max_slew);
    const bool any_clipped = (phi.head<4>().array() != 0.0).any() || plant.clipped().head<4>().any();
    if (any_clipped) {
      r.time_saturated_s += ts;
      saturated_run_s += ts;
    } else {
      saturated_run_s = 0.0;
    }
    safety.Step(t + ts, plant.state(), current.centre, any_clipped);
    if (spec.trace_every > 0 && k % spec.trace_every == 0) {
      TraceRow row;
      row.t = t;
      row.position = position;
      row.reference = current.centre;
      row.attitude = euler;
      row.command = command;
      row.actuator = plant.actuator_command();
      row.wssr = fdd_step.detection.wssr;
      row.isolation_residual = fdd_step.isolation.mean_residual;
      row.isolated = isolated;
      row.lambda_hat = diagnoser.ahc().valid ? diagnoser.ahc().effectiveness : 1.0;
      row.wind_ned = wind;
      row.turbulence = gust;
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
  safety.Fill(&r);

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
  if (wssr_maxima != nullptr) *wssr_maxima = WssrMaxima{detector.max_wssr(), detector.max_persistent_wssr()};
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
