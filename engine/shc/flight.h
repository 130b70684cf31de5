#pragma once
/// @file
/// One SHC flight (docs/design.md §3): nonlinear plant, actuator fault, sensors, FDD (EKF + WSSR +
/// isolation bank + LNN identification), reconfigurable tracking controller on the extended
/// system x = [xh; e] (14 design states + 4 integrators on y = [px py pz ψ]), a reference
/// sequence along the scene's path, and the outcome of docs/design.md §3, at Ts = 0.02 s.
///
/// Per period k (t = k Ts), one step each (FlightRun in flight.cc):
///   1. envelope check on the true state (attitude, rotor speed, corridor, obstacles);
///   2. sensing and diagnosis: y_k = sensors(plant); the arm's diagnosis steps with the modelled
///      servo positions v_{k−1} and gives x̂k|k and, once known, a fault condition;
///   3. the arm's decision: on the first condition the arm's reconfiguration accepts,
///   4. reconfiguration: the planner evaluates (and may re-plan) at the current reference, the
///      reconfiguration redesigns the remaining references, the integrator is carried over;
///   5. reference switching;  6. control: xh = x̂k|k − x*;  v_k = u* + K [xh − x_c; e];
///      e ← e + Ts (ref − C xh) − Ts Ec φ(v_k); plant.Step(σ(v_k)) (σ: |v| ≤ 1; the plant applies
///      the fault, clips, slews);  7. recording (saturation, trace).
/// Arms (arm.h; common random numbers: the same seed gives the same noise in every arm) are
/// compositions of a diagnosis (diagnosis.h), a reconfiguration (reconfiguration.h) and a planner
/// (planner.h), made by name from FlightContext::components (components.h). The shipped ones:
///   no_ftc        the fault-free controller keeps flying (the chapter's FDD only records);
///   reconfig_only after isolation and identification (λ̂ valid) the controller is redesigned for
///                 B0 = B Λ̂ (λ̂ rounded down to the library grid);
///   shc           reconfig_only plus the evaluator (safety region, reference reachability) and
///                 re-planning of the remaining reference sequence with the post-fault design;
///   oracle_fdd    the true fault is known at onset: redesign (and evaluation) for the true Λ.
///
/// A flight is a pure function of (context, spec, arm): no clock, no global state, no I/O.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/eigen_types.h"
#include "engine/common/names.h"
#include "engine/control/controller_library.h"
#include "engine/fdd/diagnoser.h"
#include "engine/fdd/lnn.h"
#include "engine/fdd/simplified_model.h"
#include "engine/model/actuators.h"
#include "engine/model/linearize.h"
#include "engine/model/parameters.h"
#include "engine/model/trim.h"
#include "engine/planning/isbp.h"
#include "engine/shc/arm.h"
#include "engine/shc/flight_record.h"
#include "engine/shc/safety_limits.h"
#include "engine/shc/world.h"

namespace shc {

struct ComponentRegistry;  // components.h

/// The shipped arms as an enum (arm.h defines them as compositions; ShippedArm(ArmName(a))).
enum class Arm : int { kShc = 0, kReconfigOnly, kNoFtc, kOracleFdd };
inline constexpr int kNumArms = 4;
/// The arms' names (common/names.h).
inline constexpr std::array<NamedValue<Arm>, kNumArms> kArmNames{{
    {Arm::kShc, "shc"},
    {Arm::kReconfigOnly, "reconfig_only"},
    {Arm::kNoFtc, "no_ftc"},
    {Arm::kOracleFdd, "oracle_fdd"},
}};
const char* ArmName(Arm arm);
/// The arm named `name`, or std::nullopt.
std::optional<Arm> ArmFromName(std::string_view name);

/// A sphere obstacle in NED [m].
struct SphereObstacle {
  Vector3d center = Vector3d::Zero();
  double radius_m = 1.0;
};

/// The pre-known work space (seed §5): a feasible path of nodes (NED, relative to the trimmed
/// start) and sphere obstacles.
struct Scene {
  std::vector<Vector3d> path{Vector3d::Zero()};  ///< path[0] = start; the last node is the goal
  std::vector<SphereObstacle> obstacles;
  double goal_tolerance_m = 0.5;        ///< reached_goal: within this of the goal at the end
  double reference_spacing_m = 1.0;     ///< spacing of references along the path (no planner)
};

/// Controller weights of seed Eq. E131 (18 = 14 + 4 extended states; 5 inputs).
struct ControllerWeights {
  Vector<18> state = (Vector<18>() << 0, 0, 0, 0.01, 0.01, 0.01, 3, 1, 0.02, 0, 0, 0, 0.1, 0.1,
                      0.001, 0.001, 0.003, 0.01).finished();
  Vector<5> input = (Vector<5>() << 1, 1, 1, 0.5, 0.1).finished();
};

/// A tracking controller for one actuator-health condition.
struct ControllerDesign {
  bool ok = false;                  ///< false: synthesis infeasible (outcome data)
  std::string message;
  Matrix<5, 18> K = Matrix<5, 18>::Zero();   ///< v − u* = K [xh; e]
  Matrix<4, 5> Ec = Matrix<4, 5>::Zero();    ///< saturation compensator (0 for plain LQR)
  Matrix<18, 18> P = Matrix<18, 18>::Zero(); ///< safety region S = {xᵀPx ≤ 1}; 0 if not designed
  Matrix<4, 4> Qr = Matrix<4, 4>::Zero();    ///< reachable set Sr = {refᵀQr ref ≤ 1}; 0 if none
  bool has_sets = false;            ///< P and Qr are certified invariant/reachable sets
  std::string key;                  ///< library key ("" for provider designs)
  double synthesis_ms = 0.0;        ///< solve time of this design (once per distinct key per flight)
};

/// Designs a controller for the effectiveness vector Λ (5 entries, 1 = healthy). The flight calls
/// it at start (Λ = 1) and at reconfiguration. Must be thread-safe if flights run in parallel.
using ControllerProvider = std::function<ControllerDesign(const Vector<5>& effectiveness)>;

/// Plain LQR (DARE) on the extended system with the given weights: the controllers of
/// `[controller] mode = "lqr"` (no library).
ControllerProvider MakeLqrProvider(const model::DesignModel& design, const ControllerWeights& weights);

/// Built once per campaign and shared read-only by every flight.
///
/// Two controller modes:
///  * `library` set: the chapter's method. Anti-windup designs (Theorems 2/3) from the shared,
///    thread-safe controller library; the reference sequence from ISBP along the scene's path;
///    a leg's reference is taken when the state (about that reference, with the integrator
///    carried over bumplessly) lies in the leg's invariant set S; the shc arm evaluates the
///    post-fault safety region and reachability and re-plans with ISBP when the reference is
///    unreachable.
///  * `library` null: `controllers` (e.g. plain LQR) with references every
///    `Scene::reference_spacing_m` along the path, taken within half a spacing.
struct FlightContext {
  model::HeliParameters params;
  std::string model_hash;
  model::TrimResult trim;
  model::DesignModel design;
  std::shared_ptr<const fdd::SimplifiedModel> fdd_model;
  fdd::LnnWeights lnn;
  ControllerProvider controllers;
  std::shared_ptr<control::ControllerLibrary> library;
  planning::IsbpOptions isbp;
  /// The components arms are made of (components.h); null: ShippedComponents().
  std::shared_ptr<const ComponentRegistry> components;
};

/// Adds the LMI controller library (chapter weights) to a context: switches it to ISBP mode.
void UseControllerLibrary(FlightContext* context, std::shared_ptr<control::ControllerLibrary> library);

/// Trims at hover, builds the design and FDD models; `controllers` defaults to MakeLqrProvider.
/// Returns a context with trim.converged == false if the trim fails (the caller reports it).
FlightContext MakeFlightContext(const model::HeliParameters& params, const fdd::LnnWeights& lnn,
                                const ControllerWeights& weights = {});

/// Everything that varies between flights.
struct FlightSpec {
  std::int64_t flight_index = 0;
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  model::ActuatorFault fault;           ///< inactive: fault-free
  Scene scene;
  double sensor_noise_scale = 1.0;      ///< multiplies every sensor σ (World::noise_scale per group)
  /// Wind, turbulence, plant parameters and sensor errors of the plant side (world.h). The plant
  /// starts trimmed in the world (its wind, its parameters); the FDD and the designs stay nominal.
  World world;
  Vector3d initial_position_offset_m = Vector3d::Zero();
  fdd::DiagnoserOptions fdd;
  double identification_delay_s = 1.0;  ///< reconfigure this long after isolation (λ̂ window)
  double lambda_grid = 0.05;            ///< λ̂ is rounded down to this grid for the design
  // Envelope of lost_control.
  double max_attitude_rad = 1.0;
  double max_path_deviation_m = 15.0;
  double saturation_window_s = 2.0;     ///< saturated in all of the last window: unrecovered
  bool obstacles_dispersed = false;     ///< the scene's obstacles were sampled ([obstacles]): the record's parameters list them
  SafetyLimits safety;                  ///< what survived / mission_complete / recovered mean (safety_monitor.h)
  /// Trace decimation: record every n-th period (0 = no trace).
  int trace_every = 0;
};

/// One traced sample.
struct TraceRow {
  double t = 0.0;
  Vector3d position = Vector3d::Zero();
  Vector3d reference = Vector3d::Zero();
  Vector3d attitude = Vector3d::Zero();
  Vector<5> command = Vector<5>::Zero();      ///< v
  Vector<5> actuator = Vector<5>::Zero();     ///< faulted, clipped command
  double wssr = 0.0;
  std::array<double, 4> isolation_residual{};
  int isolated = -1;
  double lambda_hat = 1.0;
  Vector3d wind_ned = Vector3d::Zero();       ///< total wind the plant sees (steady + gust), NED [m/s]
  Vector3d turbulence = Vector3d::Zero();     ///< gust in the mean-wind axes (u, v, w) [m/s]
};

/// One reference of a plan with its sets, for `--trace` and `--plot` (seed Figs. 11–14); recorded
/// only for a traced flight (trace_every > 0) whose controllers carry certified sets (lmi mode).
struct PlannedSet {
  int plan = 0;      ///< 0: the plan at take-off; 1: the references after reconfiguration
  double t_s = 0.0;  ///< time the plan was made [s]
  int index = 0;     ///< position in that plan's reference sequence
  Vector3d centre = Vector3d::Zero();               ///< reference position c_k [m]
  Matrix3d reachable_shape = Matrix3d::Identity();  ///< Sr(D_k) slice at ψ_ref = 0, about c_k [1/m²]
  Vector3d invariant_centre = Vector3d::Zero();     ///< c_k + the loop's equilibrium offset [m]
  Matrix3d invariant_shape = Matrix3d::Identity();  ///< S(D_k) projected on positions [1/m²]
};

struct FlightResult {
  FlightRecord record;
  /// The parameters the plant flew with (the model with the world's dispersions and steady wind).
  model::HeliParameters plant_parameters;
  std::vector<TraceRow> trace;
  std::vector<PlannedSet> sets;  ///< empty unless traced (see PlannedSet)
};

/// The detector's whole-flight WSSR statistics (engine/fdd/detector.h), for threshold calibration
/// (`shc fdd calibrate`): not part of the record.
struct WssrMaxima {
  double raw = 0.0;         ///< max_k WSSR_k (+∞ for a non-finite WSSR)
  double persistent = 0.0;  ///< max_k min(WSSR_{k−m+1}, …, WSSR_k), m = persistence
};

/// Flies one flight in one arm. Never throws for numerical trouble (it is the outcome);
/// SHC_CHECK failures (programmer errors) propagate. `wssr_maxima`, if not null, receives the
/// detector's maxima at the end of the flight (left as given when the flight ends before its
/// first period: outcome error or infeasible_synthesis).
FlightResult Fly(const FlightContext& context, const FlightSpec& spec, const ArmDefinition& arm,
                 WssrMaxima* wssr_maxima = nullptr);
/// Fly in a shipped arm.
FlightResult Fly(const FlightContext& context, const FlightSpec& spec, Arm arm, WssrMaxima* wssr_maxima = nullptr);

}  // namespace shc
