#pragma once
/// @file
/// The campaign spec's format, listed once: VisitCampaignSpec names every table and key of a spec
/// file with its rule, its default (the CampaignSpec member's initial value) and its doc line, in
/// the style of HeliParameters::Visit. Three visitors walk the one list (spec_fields.cc):
/// - the reader (ReadCampaignSpecTables): strict TOML through io::StrictTomlReader, every broken
///   rule one Diagnostic (file:line:column, dotted key, rule), unknown keys refused;
/// - the resolved JSON (ResolvedSpecJsonValue): what `shc campaign check` prints and SpecHash hashes;
/// - the key list (CampaignSpecKeys, spec.h): docs/campaign-format.md and
///   schemas/campaign.schema.json are tested against it (tests/campaign/spec_fields_test.cc).
///
/// Adding a key is one line in its section below (CONTRIBUTING.md). Adding a table is one
/// `v->Section(...)` block, or a call of the table's own `Visit…(s, v)` template from a file of
/// its own, in VisitCampaignSpec's list of tables. A visitor implements every method used here.

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "engine/campaign/spec.h"
#include "engine/common/names.h"
#include "engine/common/range.h"
#include "engine/fdd/detector.h"
#include "engine/fdd/isolation.h"
#include "engine/io/toml_reader.h"
#include "engine/model/actuators.h"
#include "engine/model/turbulence.h"

namespace shc::campaign::spec_fields {

// Upper bounds that catch unit mix-ups rather than physics: an hour of flight at 50 Hz is 180 000
// periods; a campaign of more than 2³¹ flights does not fit the LHS permutation tables.
inline constexpr double kMaxDurationS = 3600.0;
inline constexpr long long kMaxFlights = 1LL << 31;
inline constexpr long long kMaxInt64 = 0x7fffffffffffffffLL;
// The model is valid near hover (docs/model.md §1); scene nodes farther than this from the start
// are a unit error (mm for m), not a mission.
inline constexpr double kMaxSceneExtentM = 1000.0;
// Sensor noise scale: 0 = noiseless; 100× the published σ is far beyond any sensor of this class.
inline constexpr double kMaxNoiseScale = 100.0;
// Initial offsets beyond this put the start outside the linearisation's validity.
inline constexpr double kMaxInitialOffsetM = 10.0;
inline constexpr int kMaxIsolationHold = 10000;
inline constexpr double kMaxWindSpeed = 30.0;    // m/s: the model's wind range (parameters.h)
inline constexpr double kMaxVerticalWind = 10.0;
inline constexpr double kMaxW20 = 30.0;          // m/s: beyond "severe" (23.2)
inline constexpr double kMaxSafetyTimeS = 86400.0;  // a day: longer than any flight
// Sensor groups (world.h order): the bias key, its largest magnitude (a position fix 10 m off,
// 2 m/s, 0.2 rad = 11°, 0.2 rad/s) and the noise-scale key.
inline constexpr std::array<const char*, kNumSensorGroups> kBiasKeys{"position_bias_m", "velocity_bias_m_s",
                                                                     "attitude_bias_rad", "rate_bias_rad_s"};
inline constexpr std::array<double, kNumSensorGroups> kMaxBias{10.0, 2.0, 0.2, 0.2};
inline constexpr std::array<const char*, kNumSensorGroups> kNoiseKeys{
    "position_noise_scale", "velocity_noise_scale", "attitude_noise_scale", "rate_noise_scale"};

inline const std::array<NamedValue<DesignKind>, 3> kDesignNames{{
    {DesignKind::kMonteCarlo, "mc"}, {DesignKind::kLatinHypercube, "lhs"}, {DesignKind::kSobol, "sobol"}}};
inline constexpr std::array<NamedValue<bool>, 2> kTurbulenceNames{{{false, "none"}, {true, "dryden"}}};

/// One key: its doc line, whether it is required, and (for the docs) a rule text where the rule
/// depends on another key.
struct KeyInfo {
  const char* doc = "";
  bool required = false;
  const char* rule = nullptr;
};

/// One table.
struct SectionInfo {
  const char* doc = "";
  bool required = false;
  bool world = false;  ///< [environment], [plant], [sensors]: present sets has_world
  /// Not null: the table is in the resolved JSON (and the spec hash) only when this says so, so a
  /// spec without the table keeps the hash it had before the table existed ([safety], [obstacles]).
  bool (*resolved_when)(const CampaignSpec&) = nullptr;
  /// [stopping], [search]: how a campaign is flown, not what a flight is; not in the resolved
  /// spec (nor its hash).
  bool adaptive = false;
};

/// What a dispersed parameter may take: names from `allowed`, or numbers inside `range`.
struct DispersionRule {
  std::vector<std::string> allowed;  ///< not empty: a name or a choice of names
  Range range;
  bool signs_only = false;  ///< numbers must be exactly -1 or +1
};
inline DispersionRule Numbers(double lo, double hi) { return DispersionRule{{}, Range::Closed(lo, hi), false}; }

template <class V>
void VisitWorldSections(CampaignSpec* s, V* v);
template <class V>
void VisitObstaclesSection(CampaignSpec* s, V* v);
template <class V>
void VisitSafetySection(CampaignSpec* s, V* v);
template <class V>
void VisitAdaptiveSections(CampaignSpec* s, V* v);

/// The format of a campaign spec: every table and key, in reading order.
template <class V>
void VisitCampaignSpec(CampaignSpec* s, V* v) {
  v->Section("campaign", {.doc = "what the campaign flies", .required = true}, [&] {
    v->String("name", &s->name, {.doc = "the campaign's name, stored with its flights", .required = true});
    v->Integer("seed", &s->seed, 0, kMaxInt64,
               {.doc = "campaign seed; flight i flies with RandomStream(seed, i, \"flight\")", .required = true});
    v->Integer("flights", &s->flights, 1, kMaxFlights, {.doc = "number of flights", .required = true});
    v->Enum("design", &s->design, kDesignNames,
            {.doc = "how flights sample the dispersions: Monte Carlo, Latin hypercube or scrambled Sobol'"});
    v->Arms("arms", &s->arms, {.doc = "the arms every flight is flown with (common random numbers)"});
    v->Number("duration_s", &s->duration_s, Range::Closed(0.02, kMaxDurationS), {.doc = "flight length [s]"});
    v->File("model", &s->model, &s->model_path,
            {.doc = "model file, relative to the spec's directory", .required = true});
    v->File("lnn_weights", &s->lnn_weights, &s->lnn_weights_path,
            {.doc = "trained LNN weights file (shc fdd train); absent: the default untrained weights"});
  });
  v->Section("scene", {.doc = "the mission: path and obstacles (NED, relative to the trimmed start)"}, [&] {
    const Range extent = Range::Closed(-kMaxSceneExtentM, kMaxSceneExtentM);
    v->Path("path", &s->scene.path, extent,
            {.doc = "[[n, e, d], ...] nodes [m]: path[0] the start, the last the goal; legs >= 0.001 m"});
    v->Obstacles("obstacles", &s->scene.obstacles, extent,
                 {.doc = "[{ center = [n, e, d], radius_m = r }, ...] sphere obstacles [m]"});
    v->Number("goal_tolerance_m", &s->scene.goal_tolerance_m, Range::Closed(1e-3, kMaxSceneExtentM),
              {.doc = "reached_goal: within this distance of the goal at the end [m]"});
    v->Number("reference_spacing_m", &s->scene.reference_spacing_m, Range::Closed(1e-3, kMaxSceneExtentM),
              {.doc = "spacing of the references along the path [m]"});
  });
  v->Section("fault", {.doc = "the injected actuator fault; absent: every flight fault-free"}, [&] {
    FaultSpec& f = s->fault;
    const double t = s->duration_s;
    v->Number("fault_free_share", &f.fault_free_share, Range::Closed(0.0, 1.0),
              {.doc = "share of fault-free flights (a stratum of the design)"});
    v->Dispersion("actuator", &f.actuator,
                  {NamesIn(model::kActuatorNames, 0, model::kNumFailableActuators), {}, false},
                  {.doc = "the failed actuator, or a choice of them"});
    v->Dispersion("kind", &f.kind, {NamesIn(model::kFaultKindNames, 1), {}, false},  // every kind but "none"
                  {.doc = "fault kind (engine/model/actuators.h), or a choice of them"});
    v->Dispersion("time_s", &f.time_s, Numbers(0.0, t), {.doc = "fault onset [s]", .rule = "in [0, duration_s]"});
    v->Dispersion("lambda", &f.lambda, Numbers(0.0, 1.0), {.doc = "effectiveness λ of the failed actuator"});
    v->Dispersion("bias", &f.bias, Numbers(-1.0, 1.0), {.doc = "additive bias ū, normalised servo units"});
    v->Dispersion("ramp_s", &f.ramp_s, Numbers(0.0, t),
                  {.doc = "incipient fault: ramp time to the full fault [s]", .rule = "in [0, duration_s]"});
    v->Dispersion("hard_over_position", &f.hard_over_position, {{}, Range::Closed(-1.0, 1.0), true},
                  {.doc = "hard-over fault: the side it latches to", .rule = "-1 or 1, or a choice of them"});
  });
  v->Section("fdd", {.doc = "overrides of the diagnoser's defaults (docs/fdd.md)"}, [&] {
    FddSpec& f = s->fdd;
    v->Number("threshold", &f.threshold, Range::Closed(1e-12, 1e12), {.doc = "WSSR detection threshold γ"});
    v->Integer("persistence", &f.persistence, 1, fdd::kMaxPersistence,
               {.doc = "consecutive exceedances for a detection"});
    v->Integer("isolation_window", &f.isolation_window, 1, fdd::kMaxIsolationWindow,
               {.doc = "samples in the isolation residual average"});
    v->Integer("isolation_hold", &f.isolation_hold, 1, kMaxIsolationHold,
               {.doc = "samples a candidate must hold before it is isolated"});
    v->Number("identification_delay_s", &f.identification_delay_s, Range::Closed(0.0, kMaxDurationS),
              {.doc = "reconfigure this long after isolation [s]"});
    v->Number("lambda_grid", &f.lambda_grid, Range::Closed(1e-3, 1.0),
              {.doc = "λ̂ is rounded down to this grid for the design"});
  });
  v->Section("noise", {.doc = "sensor noise"}, [&] {
    v->Dispersion("scale", &s->noise_scale, Numbers(0.0, kMaxNoiseScale),
                  {.doc = "multiplies every sensor σ (0 = noiseless)"});
  });
  v->Section("initial", {.doc = "the initial state"}, [&] {
    v->Dispersion("position_offset_m", &s->position_offset_m, DispersionRule{},
                  {.doc = "offset of the start per NED axis, drawn per axis [m]",
                   .rule = "mean and sd within 10 m of the start"});
    v->Rule([s](io::StrictTomlReader* r) {
      // An unbounded normal is allowed per axis; its centre and spread must stay near the start.
      const std::optional<double> mean = Mean(s->position_offset_m);
      const auto* normal = std::get_if<Normal>(&s->position_offset_m);
      if ((mean && std::abs(*mean) > kMaxInitialOffsetM) || (normal != nullptr && normal->sd > kMaxInitialOffsetM)) {
        r->Error(r->table().get("position_offset_m"), "position_offset_m",
                 "mean and sd must be within " + FormatNumber(kMaxInitialOffsetM) + " m of the start");
      }
    });
  });
  v->Section("envelope", {.doc = "the lost_control envelope"}, [&] {
    v->Number("max_attitude_rad", &s->max_attitude_rad, Range::Closed(1e-3, 3.2),
              {.doc = "largest roll or pitch before lost_control [rad]"});
    v->Number("max_path_deviation_m", &s->max_path_deviation_m, Range::Closed(1e-3, kMaxSceneExtentM),
              {.doc = "largest distance from the path before lost_control [m]"});
  });
  VisitObstaclesSection(s, v);
  VisitSafetySection(s, v);
  v->Section("controller", {.doc = "how flights are controlled"}, [&] {
    v->Enum("mode", &s->controller_mode, kControllerModeNames,
            {.doc = "lqr: DARE gains (bit-exact replay); lmi: the chapter's anti-windup designs and ISBP references"});
  });
  v->Section("traces", {.doc = "which flights keep a time series in the trace table"}, [&] {
    v->Enum("policy", &s->traces.policy, kTracePolicyNames, {.doc = "which flights keep a trace"});
    v->Integer("first", &s->traces.first, 0, kMaxInt64, {.doc = "policy \"first\": flights 0..first-1"});
    v->Integer("every", &s->traces.every, 1, 100000,
               {.doc = "keep every n-th control period (5 = 10 Hz)"});
  });
  VisitWorldSections(s, v);
  v->ArmTables("arms", &s->arms,
               {.doc = "user arms: [arms.NAME] with diagnosis, reconfiguration and planning, each a component name "
                       "or { name = ..., parameters } (docs/components.md)"});
  VisitAdaptiveSections(s, v);  // after the arms: their rules name them
  // Tables kept in files of their own go here, one line each: a `Visit…(s, v)` template of their
  // keys. A table whose keys are names (like [plant]'s model parameters) is one visitor method of
  // its own, as Plant is, implemented by the three visitors of spec_fields.cc.
}

/// [environment], [plant], [sensors] (docs/world.md): absent, the still world, and the spec hash
/// of a spec without them is the one it had before they existed.
template <class V>
void VisitWorldSections(CampaignSpec* s, V* v) {
  v->Section("environment", {.doc = "steady wind and turbulence", .world = true}, [&] {
    EnvironmentSpec& e = s->environment;
    v->Dispersion("wind_speed_m_s", &e.wind_speed_m_s, Numbers(0.0, kMaxWindSpeed), {.doc = "steady wind speed [m/s]"});
    v->Dispersion("wind_from_deg", &e.wind_from_deg, Numbers(-360.0, 360.0),
                  {.doc = "direction the wind blows from, 0 = north, clockwise [deg]"});
    v->Dispersion("wind_up_m_s", &e.wind_up_m_s, Numbers(-kMaxVerticalWind, kMaxVerticalWind),
                  {.doc = "vertical wind, positive up [m/s]"});
    v->Enum("turbulence", &e.dryden, kTurbulenceNames, {.doc = "Dryden turbulence (MIL-F-8785C, low altitude)"});
    v->Dispersion("w20_m_s", &e.w20_m_s, Numbers(0.0, kMaxW20),
                  {.doc = "with dryden: wind at 20 ft (light 7.7, moderate 15.4, severe 23.2) [m/s]"});
    v->Dispersion("altitude_m", &e.altitude_m, Numbers(model::kMinLowAltitudeM, model::kMaxLowAltitudeM),
                  {.doc = "with dryden: altitude of the turbulence model [m]"});
    v->Rule([s](io::StrictTomlReader* r) {
      if (s->environment.dryden) return;
      for (const char* key : {"w20_m_s", "altitude_m"}) {
        if (const toml::node* node = r->Get(key)) r->Error(node, key, "only with turbulence = \"dryden\"");
      }
    });
  });
  v->Plant("plant", &s->plant,
           {.doc = "model parameters by the model file's names, absolute; [plant.scale]: factors (> 0) on the "
                   "model's value. The support must stay inside the parameter's range. Only the plant: the FDD "
                   "and the designs stay nominal.",
            .world = true});
  v->Section("sensors", {.doc = "sensor errors per channel group", .world = true}, [&] {
    SensorErrorSpec& e = s->sensors;
    for (int g = 0; g < kNumSensorGroups; ++g) {
      v->SensorBias(kBiasKeys[g], &e.bias[g], &e.bias_axes[g], Range::Closed(-kMaxBias[g], kMaxBias[g]),
                    {.doc = "bias: [x, y, z] constants, or one dispersion drawn per axis"});
    }
    for (int g = 0; g < kNumSensorGroups; ++g) {
      v->OptionalDispersion(kNoiseKeys[g], &e.noise_scale[g], Numbers(0.0, kMaxNoiseScale),
                            {.doc = "noise scale of the group; absent: [noise] scale"});
    }
  });
}

/// [obstacles]: absent (or the identity), not in the resolved spec: the hash is as before.
template <class V>
void VisitObstaclesSection(CampaignSpec* s, V* v) {
  v->Section("obstacles",
             {.doc = "the scene's obstacles dispersed: every centre moved by one offset, every radius scaled by one "
                     "factor (drawn after the world's coordinates)",
              .resolved_when = &HasObstacleDispersion},
             [&] {
               v->Dispersion("center_offset_m", &s->obstacle_offset_m, Numbers(-kMaxInitialOffsetM, kMaxInitialOffsetM),
                             {.doc = "offset of every obstacle centre, drawn per NED axis [m]"});
               v->Dispersion("radius_scale", &s->obstacle_radius_scale, Numbers(0.1, 10.0),
                             {.doc = "factor on every obstacle radius"});
             });
}

/// [safety] (docs/outcomes.md): every key optional, absent = the envelope's or the scene's value;
/// only the keys set are in the resolved spec, and the table only when one is.
template <class V>
void VisitSafetySection(CampaignSpec* s, V* v) {
  v->Section("safety",
             {.doc = "what survived, mission_complete and recovered mean (docs/outcomes.md); they judge a flight, "
                     "they do not end it",
              .resolved_when = &HasSafetyLimits},
             [&] {
               SafetyLimits& l = s->safety;
               const Range distance{0.0, kMaxSceneExtentM, true};
               const Range time{0.0, kMaxSafetyTimeS, true};
               v->OptionalNumber("goal_tolerance_m", &l.goal_tolerance_m, distance,
                                 {.doc = "mission: within this of the goal [m]; absent: scene.goal_tolerance_m"});
               v->OptionalNumber("deadline_s", &l.deadline_s, time,
                                 {.doc = "mission: at the goal (and kept there) by this time [s]; absent: duration_s"});
               v->OptionalNumber("corridor_half_width_m", &l.corridor_half_width_m, distance,
                                 {.doc = "survival: largest distance from the path [m]; absent: "
                                         "envelope.max_path_deviation_m"});
               v->OptionalNumber("max_attitude_rad", &l.max_attitude_rad, Range{0.0, 3.2, true},
                                 {.doc = "survival: largest roll or pitch [rad]; absent: envelope.max_attitude_rad"});
               v->OptionalNumber("min_rotor_speed_fraction", &l.min_rotor_speed_fraction, Range::Closed(0.0, 1.0),
                                 {.doc = "survival: smallest main-rotor speed / nominal; absent: 0.6"});
               v->OptionalNumber("saturation_window_s", &l.saturation_window_s, time,
                                 {.doc = "survival: a clipped run this long lasting to the end is unrecovered [s]; "
                                         "absent: 2"});
               v->OptionalNumber("recovery_tolerance_m", &l.recovery_tolerance_m, distance,
                                 {.doc = "recovery: within this of the reference [m]; absent: the goal tolerance"});
               v->OptionalNumber("hold_time_s", &l.hold_time_s, Range::Closed(0.0, kMaxSafetyTimeS),
                                 {.doc = "recovery: kept within tolerance this long to the end [s]; absent: the "
                                         "saturation window"});
             });
}

/// [stopping], [search] (docs/adaptive.md; adaptive_spec.h): how a campaign is flown or searched.
template <class V>
void VisitAdaptiveSections(CampaignSpec* s, V* v) {
  v->Section("stopping", {.doc = "sequential stopping of campaign run (docs/adaptive.md §1)", .adaptive = true}, [&] {
    StoppingSpec& t = s->adaptive.stopping;
    v->String("rule", &s->adaptive.stopping_rule_text,
              {.doc = "BOUND(P(EVENT)[, arm=ARM]) OP NUMBER, e.g. \"halfwidth(P(survive), arm=shc) <= 0.01\"; "
                      "--until replaces it",
               .required = true});
    v->Integer("batch_flights", &t.batch_flights, 1, 1000000, {.doc = "flights between checks of the rule"});
    v->Number("confidence", &t.confidence, Range::Closed(0.5, 0.9999),
              {.doc = "level of the beta-mixture confidence sequence the rule reads"});
    v->Rule([s](io::StrictTomlReader* r) { CheckStoppingTable(r, s); });
  });
  v->Section("search", {.doc = "worst-case or boundary search: shc campaign search (docs/adaptive.md §2)",
                        .adaptive = true},
             [&] {
               SearchSpec& t = s->adaptive.search;
               v->Enum("mode", &t.mode, kSearchModeNames, {.doc = "what the search looks for", .required = true});
               v->String("objective", &t.objective,
                         {.doc = "worst_case: the numeric flight-record field optimised",
                          .rule = "a numeric record field; required for worst_case"});
               v->Enum("sense", &t.maximise, kSenseNames, {.doc = "worst_case: maximise or minimise the objective"});
               v->String("arm", &t.arm, {.doc = "worst_case: the arm flown; absent: the campaign's first arm",
                                         .rule = "one of campaign.arms"});
               v->String("versus", &t.versus,
                         {.doc = "worst_case: a second arm; the objective is then f(arm) - f(versus) on the same seeds",
                          .rule = "one of campaign.arms, not arm"});
               v->Names("coordinates", &t.coordinates,
                        {.doc = "worst_case: the searched coordinates; absent: every one the spec disperses",
                         .rule = "among fault.lambda, fault.time_s, fault.bias, each dispersed over a bounded support"});
               v->Names("actuators", &t.actuator_names,
                        {.doc = "strata, searched one at a time; absent: every value of fault.actuator",
                         .rule = "among the values of fault.actuator"});
               v->Integer("seeds", &t.seeds, 1, 1000, {.doc = "noise seeds per point (objective averaged, boundary band)"});
               v->Integer("evaluations", &t.evaluations, 10, 100000, {.doc = "worst_case: objective calls in all"});
               v->Number("global_share", &t.global_share, Range::Closed(0.05, 0.95),
                         {.doc = "worst_case: share of the evaluations for DIRECT-L (the rest: local refinement)"});
               v->Number("x_tolerance", &t.x_tolerance, Range::Closed(1e-15, 0.1),
                         {.doc = "worst_case: the local stage stops when a step moves x by less (relative to the box)"});
               v->NumberList("onsets_s", &t.onsets_s, Range::Closed(0.0, kMaxDurationS),
                             {.doc = "boundary: fault onsets at which λ* is bisected [s]",
                              .rule = "non-empty, each in [0, duration_s); required for boundary"});
               v->Number("lambda_tolerance", &t.lambda_tolerance, Range::Closed(1e-6, 0.5),
                         {.doc = "boundary: width of the final λ bracket"});
               v->Names("arms", &t.arms, {.doc = "boundary: the arms; absent: the campaign's arms",
                                          .rule = "among campaign.arms"});
               v->Rule([s](io::StrictTomlReader* r) { CheckSearchTable(r, s); });
             });
}

/// Reads the tables of a parsed spec into `spec` through VisitCampaignSpec; `base_directory`
/// resolves the file keys. Every broken rule is appended to `errors`.
void ReadCampaignSpecTables(const toml::table& root, const std::string& file, const std::string& base_directory,
                            CampaignSpec* spec, std::vector<Diagnostic>* errors);

/// The [plant] rules again with the loaded model's values (a [plant.scale] support depends on them).
void CheckPlantAgainstModel(const model::HeliParameters& params, CampaignSpec* spec, std::vector<Diagnostic>* errors);

}  // namespace shc::campaign::spec_fields
