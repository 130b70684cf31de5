#include "engine/shc/flight.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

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
#include "engine/shc/components.h"
#include "engine/shc/legs.h"
#include "engine/shc/safety_monitor.h"

namespace shc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Below this the rotor no longer supports flight: lost control.
constexpr double kMinRotorSpeedFraction = 0.6;

std::optional<double> Opt(double v) { return std::isfinite(v) ? std::optional<double>(v) : std::nullopt; }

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


// The sensors of the flight: the model's σ scaled per group by the world (or the spec's scale).
model::SensorModel FlightSensors(const model::HeliParameters& params, const FlightSpec& spec) {
  const World& world = spec.world;
  model::SensorParameters sensor_params = params.sensors;
  auto scale = [&](SensorGroup g) { return world.noise_scale[static_cast<int>(g)].value_or(spec.sensor_noise_scale); };
  sensor_params.position_sigma_m *= scale(SensorGroup::kPosition);
  sensor_params.velocity_sigma_m_s *= scale(SensorGroup::kVelocity);
  sensor_params.attitude_sigma_rad *= scale(SensorGroup::kAttitude);
  sensor_params.rate_sigma_rad_s *= scale(SensorGroup::kRate);
  return model::SensorModel(sensor_params, RandomStream(spec.seed, static_cast<std::uint64_t>(spec.flight_index),
                                                        StreamId("sensors")));
}

model::Measurement SensorBias(const World& world) {
  model::Measurement bias;
  for (int g = 0; g < kNumSensorGroups; ++g) bias.segment<3>(3 * g) = world.sensor_bias[g];
  return bias;
}

model::AirframeState InitialState(const FlightSpec& spec, const model::TrimResult& start_trim) {
  model::AirframeState x0 = start_trim.state;
  x0.segment<model::kPosition.size>(model::kPosition.start) +=
      spec.scene.path.front() + spec.initial_position_offset_m;
  return x0;
}

// What healthy servos can do in one period: the rate limits times Ts.
Vector<5> MaxSlew(const model::ActuatorParameters& act, double ts) {
  return ts * (Vector<5>() << act.swash_rate_limit_per_s, act.swash_rate_limit_per_s, act.swash_rate_limit_per_s,
               act.tail_rate_limit_per_s, act.rotor_speed_rate_limit_per_s)
                  .finished();
}

// The filter starts on the trim (the true trim in a world) at the path's first node.
DesignState FilterStart(const FlightContext& context, const FlightSpec& spec, const model::TrimResult& start_trim) {
  DesignState start = context.fdd_model->trim_state();
  if (!spec.world.IsStill()) start = model::ToEuler(start_trim.state).head<model::kDesignStates>();
  start.segment<kExtPosition.size>(kExtPosition.start) += spec.scene.path.front();
  return start;
}

// The true state of one period, for the envelope and the recording.
struct Truth {
  Vector3d position = Vector3d::Zero();
  Vector3d euler = Vector3d::Zero();
};

// The control law's output of one period.
struct ControlStep {
  fdd::Input command = fdd::Input::Zero();  // σ(v): the command sent to the plant
  fdd::Input phi = fdd::Input::Zero();      // φ(v) = v − σ(v), the saturation excess
};

// Everything the recording step sees of one period.
struct PeriodSample {
  int k = 0;
  double t = 0.0;
  Truth truth;
  const DiagnosisStep* diagnosis = nullptr;
  ControlStep control;
  Vector3d gust = Vector3d::Zero();
  Vector3d wind = Vector3d::Zero();
};

// One flight in progress: the plant side, the FDD, the legs and the loop's state. Fly() runs its
// steps in order; each period runs envelope check, sensing and FDD, the arm's decision,
// reconfiguration, reference switching, control and recording.
class FlightRun {
 public:
  FlightRun(const FlightContext& context, const FlightSpec& spec, const ArmDefinition& arm,
            const model::TrimResult& start_trim, FlightResult* result)
      : context_(context),
        spec_(spec),
        start_trim_(start_trim),
        result_(*result),
        r_(result->record),
        ts_(context.params.integration.control_period_s),
        periods_(static_cast<int>(std::lround(spec.duration_s / ts_))),
        still_(spec.world.IsStill()),
        library_mode_(context.library != nullptr),
        plant_(result->plant_parameters, InitialState(spec, start_trim), start_trim.servos),
        sensors_(FlightSensors(context.params, spec)),
        sensor_bias_(SensorBias(spec.world)),
        turbulence_(spec, result->plant_parameters, ts_),
        start_(FilterStart(context, spec, start_trim)),
        log_(&result->record.synthesis_ms),
        x_trim_(context.fdd_model->trim_state()),
        u_trim_(context.fdd_model->trim_input()),
        max_slew_(MaxSlew(context.params.actuators, ts_)),
        goal_(spec.scene.path.back()),
        switch_radius_(0.5 * spec.scene.reference_spacing_m),
        safety_(spec, context.params.main_rotor.nominal_speed_rad_s) {
    plant_.SetFault(spec.fault);
    const ComponentRegistry& registry = context.components ? *context.components : ShippedComponents();
    diagnosis_ = registry.diagnosis.Make(arm.diagnosis, DiagnosisSetup{context, spec, start_});
    reconfiguration_ = registry.reconfiguration.Make(arm.reconfiguration, ReconfigurationSetup{context, spec});
    planner_ = registry.planning.Make(arm.planning, PlanningSetup{context, spec});
    estimate_ = start_;
    // The path as a polyline (a one-node scene is a point: its distance is to the goal).
    if (spec.scene.path.size() >= 2) path_.emplace(spec.scene.path);
  }

  bool TakeOff();
  void FlyPeriods();
  void Finish(WssrMaxima* wssr_maxima);

 private:
  bool EnvelopeExceeded(Truth* truth);
  DiagnosisStep SenseAndDiagnose(double t);
  std::optional<control::DesignRequest> Decide(const DiagnosisStep& diagnosis) const;
  void Reconfigure(double t, const control::DesignRequest& request);
  void SwitchReference();
  ControlStep Control();
  void Actuate(const ControlStep& control, PeriodSample* sample);
  void RecordPeriod(const PeriodSample& sample);
  void RecordSets(int plan_number, double t_plan, std::size_t from);
  const DesignState& Estimate() const { return estimate_; }

  const FlightContext& context_;
  const FlightSpec& spec_;
  const model::TrimResult& start_trim_;
  FlightResult& result_;
  FlightRecord& r_;
  const double ts_;
  const int periods_;
  const bool still_;
  const bool library_mode_;
  model::Plant plant_;
  model::SensorModel sensors_;
  const model::Measurement sensor_bias_;
  FlightTurbulence turbulence_;
  DesignState start_;  // the filter's initial state
  DesignLog log_;
  std::unique_ptr<Diagnosis> diagnosis_;
  std::unique_ptr<Reconfiguration> reconfiguration_;
  std::unique_ptr<Planner> planner_;
  DesignState estimate_;  // x̂k|k of the diagnosis, fed back
  const DesignState x_trim_;
  const fdd::Input u_trim_;
  const Vector<5> max_slew_;
  const Vector3d goal_;
  const double switch_radius_;
  std::optional<planning::Polyline> path_;
  // The loop's state.
  std::vector<Leg> legs_;
  std::size_t leg_ = 0;
  Integrator integrator_ = Integrator::Zero();
  // What healthy servos make of the commands: the FDD's input model includes the known rate
  // limits (a command step is slewed, not jumped), so manoeuvres are not mistaken for faults.
  fdd::Input servo_model_ = fdd::Input::Zero();
  bool reconfigured_ = false;
  double wssr_pre_ = kNaN, wssr_post_ = kNaN;
  double saturated_run_s_ = 0.0;
  double min_clearance_ = std::numeric_limits<double>::infinity();
  double max_tracking_ = 0.0;
  FlightOutcome outcome_ = FlightOutcome::kTimeout;
  SafetyMonitor safety_;  // survived, mission_complete, recovered (safety_monitor.h)
};

// The take-off plan (ISBP through the library, or fixed legs with the provider's design), its
// sets, and the loop's initial command model and integrator. False: infeasible (recorded).
bool FlightRun::TakeOff() {
  LegPlan plan = planner_->TakeOff(context_, spec_.scene, &log_);
  if (!plan.ok) {
    r_.outcome = FlightOutcome::kInfeasibleSynthesis;
    r_.message = plan.message;
    safety_.Fill(&r_);  // no sample: not survived, "outcome infeasible_synthesis" at t = 0
    return false;
  }
  legs_ = std::move(plan.legs);
  RecordSets(0, 0.0, 0);
  servo_model_ = u_trim_;
  if (!still_) {
    servo_model_ = start_trim_.servos;
    DesignState xh = start_ - x_trim_;
    xh.segment<kExtPosition.size>(kExtPosition.start) -= legs_[0].centre;
    integrator_ = TrimmedIntegrator(legs_[0].design.K, xh, start_trim_.servos - u_trim_);
  }
  if (spec_.trace_every > 0) result_.trace.reserve(static_cast<std::size_t>(periods_ / spec_.trace_every + 2));
  return true;
}

// The plans' sets of a traced flight (an 18×18 inverse per reference: not in campaign flights).
void FlightRun::RecordSets(int plan_number, double t_plan, std::size_t from) {
  if (spec_.trace_every <= 0) return;
  for (std::size_t j = from; j < legs_.size(); ++j) {
    const ControllerDesign& d = legs_[j].design;
    if (!d.has_sets) continue;
    PlannedSet set;
    set.plan = plan_number;
    set.t_s = t_plan;
    set.index = static_cast<int>(j - from);
    set.centre = legs_[j].centre;
    set.reachable_shape = planning::SlicedShape(MatrixXd(d.Qr));
    set.invariant_centre = legs_[j].centre + legs_[j].equilibrium.segment<kExtPosition.size>(kExtPosition.start);
    set.invariant_shape = planning::ProjectedShape(MatrixXd(d.P));
    result_.sets.push_back(set);
  }
}

// The periods: envelope check, sensing and diagnosis, the arm's decision, reconfiguration,
// reference switching, control (and the plant's step), recording.
void FlightRun::FlyPeriods() {
  for (int k = 0; k <= periods_; ++k) {
    PeriodSample sample;
    sample.k = k;
    sample.t = k * ts_;
    if (EnvelopeExceeded(&sample.truth) || k == periods_) break;
    const DiagnosisStep diagnosis = SenseAndDiagnose(sample.t);
    sample.diagnosis = &diagnosis;
    if (const std::optional<control::DesignRequest> request = Decide(diagnosis)) Reconfigure(sample.t, *request);
    SwitchReference();
    sample.control = Control();
    Actuate(sample.control, &sample);
    RecordPeriod(sample);
  }
}

// Envelope and geometry on the true state: true when the flight ends here (outcome recorded).
bool FlightRun::EnvelopeExceeded(Truth* truth) {
  const model::AirframeState& x = plant_.state();
  truth->position = x.segment<model::kPosition.size>(model::kPosition.start);
  truth->euler = model::EulerFromQuaternion(x.segment<model::kQuaternion.size>(model::kQuaternion.start));
  const Vector3d& position = truth->position;
  if (!plant_.finite()) {
    outcome_ = FlightOutcome::kLostControl;
    r_.message = "non-finite state";
    return true;
  }
  if (std::abs(truth->euler(0)) > spec_.max_attitude_rad || std::abs(truth->euler(1)) > spec_.max_attitude_rad ||
      x(model::kRotorSpeedState) < kMinRotorSpeedFraction * context_.params.main_rotor.nominal_speed_rad_s) {
    outcome_ = FlightOutcome::kLostControl;
    r_.message = "attitude or rotor-speed envelope exceeded";
    return true;
  }
  const double path_deviation =
      path_ ? (path_->PointAt(path_->Project(position)) - position).norm() : (position - goal_).norm();
  max_tracking_ = std::max(max_tracking_, path_deviation);
  if (path_deviation > spec_.max_path_deviation_m) {
    outcome_ = FlightOutcome::kLostControl;
    r_.message = "left the path corridor";
    return true;
  }
  bool collided = false;
  for (const SphereObstacle& o : spec_.scene.obstacles) {
    const double clearance = (position - o.center).norm() - o.radius_m;
    min_clearance_ = std::min(min_clearance_, clearance);
    if (clearance < 0.0) {
      outcome_ = FlightOutcome::kCollision;
      collided = true;
    }
  }
  return collided;
}

// Sensing and FDD: y = sensors(plant) (+ the world's biases), one diagnosis step on the modelled
// servo positions, the detection statistic's maxima before and after onset, the first isolation.
DiagnosisStep FlightRun::SenseAndDiagnose(double t) {
  model::Measurement y = sensors_.Measure(plant_.state());
  if (!still_) y += sensor_bias_;
  const Vector<5> servo_position = plant_.servo_position();
  DiagnosisStep step = diagnosis_->Step(DiagnosisInput{t, servo_model_, y, spec_.fault, servo_position});
  estimate_ = step.estimate;
  const model::ActuatorFault& fault = spec_.fault;
  double& statistic = fault.active() && t >= fault.onset_s ? wssr_post_ : wssr_pre_;
  statistic = std::isnan(statistic) ? step.statistic : std::max(statistic, step.statistic);
  if (step.isolated >= 0 && !r_.t_isolate) r_.t_isolate = t;
  return step;
}

// The arm's decision: reconfigure once, on the first period the diagnosis gives a condition and
// the reconfiguration takes it.
std::optional<control::DesignRequest> FlightRun::Decide(const DiagnosisStep& diagnosis) const {
  if (reconfigured_ || !diagnosis.condition) return std::nullopt;
  return reconfiguration_->Request(*diagnosis.condition);
}

// Reconfiguration: the planner's evaluation (and re-planning) at the current reference, the
// post-fault designs of the remaining references, and the integrator carried over bumplessly.
void FlightRun::Reconfigure(double t, const control::DesignRequest& request) {
  reconfigured_ = true;
  const Matrix<5, 18> k_before = legs_[leg_].design.K;
  const DesignState xh = Estimate() - x_trim_;
  PlanningOutcome planned =
      planner_->AfterFault(context_, spec_.scene, request, FaultMoment{legs_, leg_, Estimate(), x_trim_, integrator_},
                           &log_);
  if (planned.in_safety_region) r_.in_safety_region_at_detection = planned.in_safety_region;
  if (planned.reference_reachable) r_.reference_reachable = planned.reference_reachable;
  if (!planned.message.empty()) r_.message = planned.message;
  if (planned.replacement) {
    legs_.erase(legs_.begin() + static_cast<std::ptrdiff_t>(leg_), legs_.end());
    legs_.insert(legs_.end(), planned.replacement->begin(), planned.replacement->end());
    r_.replanned = true;
    ++r_.replans;
  } else {
    const std::string message = reconfiguration_->Redesign(context_, spec_.scene, request, &legs_, leg_, &log_);
    if (!message.empty()) r_.message = message;
  }
  RecordSets(1, t, leg_);
  DesignState about_centre = xh;
  about_centre.segment<kExtPosition.size>(kExtPosition.start) -= legs_[leg_].centre;
  integrator_ = BumplessIntegrator(k_before, legs_[leg_].design.K, about_centre, integrator_);
}

// Reference switching: take the next reference once the estimate is inside its set (library) or
// within half a spacing of the current one (fixed legs).
void FlightRun::SwitchReference() {
  while (leg_ + 1 < legs_.size()) {
    const Leg& next = legs_[leg_ + 1];
    bool take = false;
    if (library_mode_) {
      // Inside the projection of S(next) on the plant states: some integrator value puts the
      // extended state in S, min_e x̄ᵀPx̄ = x̄hᵀ(P_hh − P_he P_ee⁻¹ P_eh)x̄h ≤ 1. The integrator
      // itself is carried over (it holds the trim correction of the current condition, e.g.
      // an undiagnosed fault), so the switch needs no knowledge of the fault.
      const ExtendedState xbar = LegDeviation(Estimate(), x_trim_, next, integrator_);
      const DesignState xh = xbar.segment<kExtDesign.size>(kExtDesign.start);
      const Matrix<4, 4> p_ee = next.design.P.bottomRightCorner<4, 4>();
      const Matrix<4, 14> p_eh = next.design.P.bottomLeftCorner<4, 14>();
      const Matrix<14, 14> schur = next.design.P.topLeftCorner<14, 14>() - p_eh.transpose() * p_ee.ldlt().solve(p_eh);
      take = xh.dot(schur * xh) <= 1.0;
    } else {
      take = (Estimate().segment<kExtPosition.size>(kExtPosition.start) - legs_[leg_].centre).norm() < switch_radius_;
    }
    if (!take) break;
    ++leg_;
  }
}

// Control: v = u* + K [xh − x_c; e];  e ← e + Ts (ref − C xh) − Ts Ec φ(v).
ControlStep FlightRun::Control() {
  const Leg& current = legs_[leg_];
  ExtendedState xe;
  xe << Estimate() - x_trim_, integrator_;
  xe.segment<kExtPosition.size>(kExtPosition.start) -= current.centre;
  // The controller output is limited to the servo range, σ(v) of seed E110 (the synthesis'
  // headroom assumes it); the plant then applies the fault and clips again (a no-op unless
  // the faulty servo is driven past its travel).
  const fdd::Input unsaturated = u_trim_ + current.design.K * xe;
  ControlStep out;
  out.command = unsaturated.cwiseMax(-1.0).cwiseMin(1.0);
  out.phi = unsaturated - out.command;
  // ref − C xh about the centre: the reference is the centre itself (ψ_ref = 0).
  const Vector3d position_error = -xe.segment<kExtPosition.size>(kExtPosition.start);
  const Integrator output_error(position_error(0), position_error(1), position_error(2), -xe(kExtYaw));
  integrator_ += ts_ * output_error - ts_ * (current.design.Ec * out.phi);
  return out;
}

// The plant's period: the wind of this period, the plant step, the modelled healthy servos.
void FlightRun::Actuate(const ControlStep& control, PeriodSample* sample) {
  if (turbulence_.on()) {
    turbulence_.Next(&sample->gust, &sample->wind);
    plant_.SetWind(sample->wind);
  } else if (spec_.trace_every > 0) {
    turbulence_.Next(&sample->gust, &sample->wind);  // the steady wind, for the trace
  }
  plant_.Step(control.command);
  servo_model_ += (control.command - servo_model_).cwiseMax(-max_slew_).cwiseMin(max_slew_);
}

// Recording: the saturation record and, every trace_every periods, the trace row.
void FlightRun::RecordPeriod(const PeriodSample& s) {
  const bool any_clipped =
      (s.control.phi.head<model::kNumFailableActuators>().array() != 0.0).any() ||
      plant_.clipped().head<model::kNumFailableActuators>().any();
  if (any_clipped) {
    r_.time_saturated_s += ts_;
    saturated_run_s_ += ts_;
  } else {
    saturated_run_s_ = 0.0;
  }
  safety_.Step(s.t + ts_, plant_.state(), legs_[leg_].centre, any_clipped);  // the state after this period's step
  if (spec_.trace_every <= 0 || s.k % spec_.trace_every != 0) return;
  TraceRow row;
  row.t = s.t;
  row.position = s.truth.position;
  row.reference = legs_[leg_].centre;
  row.attitude = s.truth.euler;
  row.command = s.control.command;
  row.actuator = plant_.actuator_command();
  row.wssr = s.diagnosis->statistic;
  row.isolation_residual = s.diagnosis->isolation_residual;
  row.isolated = s.diagnosis->isolated;
  row.lambda_hat = s.diagnosis->lambda_hat;
  row.wind_ned = s.wind;
  row.turbulence = s.gust;
  result_.trace.push_back(row);
}

// The outcome and the FDD record at the end of the flight.
void FlightRun::Finish(WssrMaxima* wssr_maxima) {
  const model::ActuatorFault& fault = spec_.fault;
  const Vector3d final_position = plant_.state().segment<model::kPosition.size>(model::kPosition.start);
  r_.flight_time_s = plant_.time();
  r_.final_position_error_m = plant_.finite() ? Opt((final_position - goal_).norm()) : std::nullopt;
  r_.max_tracking_error_m = max_tracking_;
  if (!spec_.scene.obstacles.empty() && std::isfinite(min_clearance_)) r_.min_clearance_m = min_clearance_;
  if (outcome_ == FlightOutcome::kTimeout) {
    if (r_.final_position_error_m && *r_.final_position_error_m <= spec_.scene.goal_tolerance_m) {
      outcome_ = FlightOutcome::kReachedGoal;
    } else if (saturated_run_s_ >= spec_.saturation_window_s) {
      outcome_ = FlightOutcome::kSaturatedUnrecovered;
    }
  }
  r_.outcome = outcome_;
  safety_.Fill(&r_);

  const DiagnosisSummary d = diagnosis_->Summary();
  r_.t_alarm = Opt(d.t_alarm);
  r_.t_detect = Opt(d.t_detect);
  if (d.detected) {
    const bool before_onset = !fault.active() || d.t_detect < fault.onset_s;
    r_.false_alarm = before_onset;
    r_.false_alarm_count = before_onset ? 1 : 0;
    r_.detected = fault.active() && !before_onset;
    if (r_.detected) r_.detection_delay_s = d.t_detect - fault.onset_s;
  }
  if (wssr_maxima != nullptr && d.max_statistic && d.max_persistent_statistic) {
    *wssr_maxima = WssrMaxima{*d.max_statistic, *d.max_persistent_statistic};
  }
  r_.wssr_max_pre_onset = Opt(wssr_pre_);
  r_.wssr_max_post_onset = Opt(wssr_post_);
  r_.isolated_actuator = d.isolated;
  r_.lambda_hat = d.lambda_hat;
  r_.bias_hat = d.bias_hat;
}

// A flight that ended with kError before it flew: not survived, the outcome is the broken rule at
// t = 0 (as SafetyMonitor::Verdict says of a flight without samples).
void NotFlown(FlightRecord* r) {
  r->outcome = FlightOutcome::kError;
  r->survived = false;
  r->mission_complete = false;
  r->t_unsafe_s = 0.0;
  r->safety_violation = std::string("outcome ") + FlightOutcomeName(FlightOutcome::kError);
  if (r->fault_actuator >= 0) r->recovered = false;
}

// The record's ground truth: flight, arm, seed and the injected fault.
void StartRecord(const FlightSpec& spec, const ArmDefinition& arm, FlightRecord* r) {
  r->flight_index = spec.flight_index;
  r->arm = arm.name;
  r->seed = spec.seed;
  const model::ActuatorFault& fault = spec.fault;
  if (!fault.active()) return;
  r->fault_actuator = fault.actuator;
  r->fault_kind = model::FaultKindName(fault.kind);
  r->t_fault = fault.onset_s;
  r->fault_lambda = fault.effectiveness;
  r->fault_bias = fault.bias;
}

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
  return Fly(context, spec, *ShippedArm(ArmName(arm)), wssr_maxima);
}

FlightResult Fly(const FlightContext& context, const FlightSpec& spec, const ArmDefinition& arm,
                 WssrMaxima* wssr_maxima) {
  FlightResult result;
  FlightRecord& r = result.record;
  StartRecord(spec, arm, &r);
  if (!context.trim.converged || !context.fdd_model || !context.controllers) {
    NotFlown(&r);
    r.message = "flight context not initialised (hover trim failed)";
    return result;
  }
  SHC_CHECK(!spec.scene.path.empty()) << "scene without path nodes";
  // The world: plant parameters, trim in the plant's wind (world.h).
  const bool still = spec.world.IsStill();
  result.plant_parameters = still ? context.params : PlantParameters(context.params, spec.world);
  model::TrimResult world_trim;
  if (!still) {
    world_trim = model::Trim(result.plant_parameters, 0.0);
    if (!world_trim.converged) {
      NotFlown(&r);
      r.message = "no hover trim in this world (wind and plant parameters): max residual " +
                  std::to_string(world_trim.residual_max);
      return result;
    }
  }
  FlightRun run(context, spec, arm, still ? context.trim : world_trim, &result);
  if (!run.TakeOff()) return result;
  run.FlyPeriods();
  run.Finish(wssr_maxima);
  return result;
}

}  // namespace shc
