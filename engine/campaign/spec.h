#pragma once
/// @file
/// Campaign specs (docs/design.md §5): a strict TOML file that says which flights a campaign flies, and
/// the mapping of flight i to its shc::FlightSpec. The format is listed once, key by key, in
/// spec_fields.h (VisitCampaignSpec); docs/campaign-format.md and schemas/campaign.schema.json are
/// tested against that list (CampaignSpecKeys).
///
/// Loading (error channel 2): every unknown key, wrong type, out-of-range value, bad dispersion
/// and unreadable file is one Diagnostic with file:line:column, the dotted key and the rule; all
/// are reported at once. The core only ever sees a validated CampaignSpec.
///
/// Sampling: flight i's design point comes from Design::PointFor(i) (engine/campaign/design.h).
/// Stratified factors, in this order: fault-free share, actuator, fault kind, hard-over side —
/// each only when it is a Choice. Continuous coordinates, most important first: fault time, λ,
/// bias, incipient ramp, sensor-noise scale, initial offset north, east, down — each only when
/// it is dispersed (Uniform, Normal, TruncatedNormal). Constants consume no coordinate.
/// The world's coordinates come after all of these, so a spec without world sections samples
/// exactly as before (and the [obstacles] offset north, east, down and radius scale after the world's): [environment] wind speed, wind direction, vertical wind, W20, altitude;
/// [plant] in the model's Visit order; [sensors] bias per group (position, velocity, attitude,
/// rate; three axes each) and then noise scale per group. (A Choice among these is a stratified
/// factor, counted after the fault factors in the same order.)
/// The flight seed is RandomStream(campaign seed, i, StreamId("flight")).Bits(); all arms of a
/// flight share it (common random numbers, docs/design.md §4).
///
/// Thread-safety: a loaded CampaignSpec is an immutable value; SampleFlight is reentrant.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/campaign/adaptive_spec.h"
#include "engine/campaign/design.h"
#include "engine/campaign/dispersion.h"
#include "engine/common/names.h"
#include "engine/common/result.h"
#include "engine/fdd/diagnoser.h"
#include "engine/fdd/lnn.h"
#include "engine/model/parameters.h"
#include "engine/shc/flight.h"

namespace shc::campaign {

/// Which flights keep a time series in the `trace` table.
enum class TracePolicy { kNone, kFailures, kFirst, kAll };
inline constexpr std::array<NamedValue<TracePolicy>, 4> kTracePolicyNames{{
    {TracePolicy::kNone, "none"}, {TracePolicy::kFailures, "failures"}, {TracePolicy::kFirst, "first"},
    {TracePolicy::kAll, "all"}}};
const char* ToString(TracePolicy policy);

struct TraceSpec {
  TracePolicy policy = TracePolicy::kNone;
  std::int64_t first = 10;  ///< kFirst: flights with index < first keep their trace
  int every = 5;            ///< decimation: every n-th control period (n = 5 → 10 Hz)
};

/// The [fault] section. Dispersions are validated against the parameter's bounds: their whole
/// support must lie inside (a normal is unbounded, so λ or t must use truncated_normal).
struct FaultSpec {
  double fault_free_share = 0.0;                 ///< share of fault-free flights, [0, 1]
  Dispersion actuator = Choice{{std::string("left"), std::string("right"), std::string("back"),
                                std::string("tail")}, {}};  ///< names: left right back tail
  Dispersion kind = Choice{{std::string("abrupt")}, {}};  ///< abrupt incipient stuck hard_over
  Dispersion time_s = Constant{20.0};            ///< onset [s], in [0, duration_s]
  Dispersion lambda = Constant{0.6};             ///< effectiveness λ, in [0, 1]
  Dispersion bias = Constant{0.0};               ///< ū, normalised servo units, in [−1, 1]
  Dispersion ramp_s = Constant{2.0};             ///< incipient ramp [s], in [0, duration_s]
  Dispersion hard_over_position = Constant{1.0}; ///< hard-over side, −1 or +1
};

/// The [fdd] section: overrides of the diagnoser defaults (fdd::DefaultDiagnoserOptions).
struct FddSpec {
  double threshold = 200.0;               ///< WSSR threshold γ
  int persistence = 3;                    ///< consecutive exceedances for a detection
  int isolation_window = 10;              ///< samples in the isolation residual average
  int isolation_hold = 15;                ///< samples as candidate before isolation
  double identification_delay_s = 1.0;    ///< reconfigure this long after isolation [s]
  double lambda_grid = 0.05;              ///< λ̂ rounded down to this grid for the design
};

/// The [environment] section (world.h): steady wind (meteorological convention) and turbulence.
struct EnvironmentSpec {
  Dispersion wind_speed_m_s = Constant{0.0};  ///< [0, 30]
  Dispersion wind_from_deg = Constant{0.0};   ///< direction the wind blows from, [-360, 360]
  Dispersion wind_up_m_s = Constant{0.0};     ///< vertical wind, positive up, [-10, 10]
  bool dryden = false;                        ///< turbulence = "dryden" (default "none")
  Dispersion w20_m_s = Constant{0.0};         ///< wind at 20 ft, [0, 30]; only with dryden
  Dispersion altitude_m = Constant{10.0};     ///< [3.048, 304.8] m (10–1000 ft); only with dryden
};

/// One [plant] dispersion: a model parameter by its dotted name (engine/model/parameter_path.h).
struct PlantDispersion {
  std::string name;          ///< e.g. "body.mass_kg"
  bool scale = false;        ///< [plant.scale]: the dispersion is a factor on the model's value
  Dispersion dispersion;
  double nominal = 0.0;      ///< the model's value: HeliParameters{} after parsing, the model file's after LoadCampaign
  int line = 0;              ///< position in the spec, for the check against the loaded model
  int column = 0;
};

/// The [sensors] section: per channel group (position, velocity, attitude, rate).
struct SensorErrorSpec {
  /// Bias per group: the same dispersion drawn for each of the three axes...
  std::array<Dispersion, 4> bias{Constant{0.0}, Constant{0.0}, Constant{0.0}, Constant{0.0}};
  /// ...or three constants [x, y, z] (then `bias` is unused).
  std::array<std::optional<Vector3d>, 4> bias_axes{};
  /// Noise scale per group; absent: [noise] scale.
  std::array<std::optional<Dispersion>, 4> noise_scale{};
};

/// How flights are controlled ([controller] mode).
///  lmi: the chapter's method: anti-windup designs of Theorems 2/3 from the controller library
///       and ISBP references (shc::UseControllerLibrary);
///  lqr: plain DARE gains of the extended system with references every reference_spacing_m.
enum class ControllerMode { kLmi, kLqr };
inline constexpr std::array<NamedValue<ControllerMode>, 2> kControllerModeNames{{
    {ControllerMode::kLmi, "lmi"}, {ControllerMode::kLqr, "lqr"}}};
const char* ToString(ControllerMode mode);

struct CampaignSpec {
  // ---- provenance ----
  std::string file;          ///< path the spec was read from
  std::string text;          ///< the file's bytes (stored in the database)
  // ---- [campaign] ----
  std::string name;
  std::uint64_t seed = 0;
  std::int64_t flights = 1;
  DesignKind design = DesignKind::kMonteCarlo;
  std::vector<ArmDefinition> arms{*ShippedArm("shc")};  ///< arm_spec.h
  double duration_s = 60.0;
  std::string model;          ///< as written (relative to the spec's directory)
  std::string lnn_weights;    ///< as written; "" = default weights
  std::string model_path;     ///< resolved path
  std::string lnn_weights_path;  ///< resolved path, "" if none
  // ---- sections ----
  Scene scene;
  FaultSpec fault;
  FddSpec fdd;
  Dispersion noise_scale = Constant{1.0};        ///< multiplies every sensor σ, ≥ 0
  Dispersion position_offset_m = Constant{0.0};  ///< initial offset per NED axis [m], |x| ≤ 10
  /// [obstacles]: every obstacle's centre moved by one offset per NED axis [m] (|x| ≤ 10) and its
  /// radius multiplied by one factor (in [0.1, 10]); drawn after the world's coordinates.
  Dispersion obstacle_offset_m = Constant{0.0};
  Dispersion obstacle_radius_scale = Constant{1.0};
  double max_attitude_rad = 1.0;                 ///< lost_control envelope
  double max_path_deviation_m = 15.0;
  SafetyLimits safety;                           ///< [safety] (shc/safety_limits.h); absent keys: the envelope's
  TraceSpec traces;
  // ---- the world (new sections; absent = the still world) ----
  bool has_world = false;                  ///< any of [environment], [plant], [sensors] present
  EnvironmentSpec environment;
  std::vector<PlantDispersion> plant;      ///< in the model's Visit order
  SensorErrorSpec sensors;
  /// lqr by default: bit-exact replay is guaranteed for it; lmi designs are solved per process and
  /// a replay can differ in the last bits when the solve history differs (issue #4 note).
  ControllerMode controller_mode = ControllerMode::kLqr;
  /// Diagnoser configuration with the [fdd] overrides applied: on DiagnoserOptions{} after
  /// LoadCampaignSpec, on the model's fdd::DefaultDiagnoserOptions after LoadCampaign.
  fdd::DiagnoserOptions fdd_options;
  /// [stopping], [search]: how the campaign is flown or searched (adaptive_spec.h); not hashed.
  AdaptiveSpec adaptive;
};

/// Reads and validates a spec file. Paths (model, lnn_weights) are resolved against the spec's
/// directory, or against `base_directory` when it is not empty (replay of a stored spec).
/// Does not read the model file; LoadCampaign does.
Result<CampaignSpec> LoadCampaignSpec(const std::string& path, const std::string& base_directory = "");
/// The same from text; `file` names the source in diagnostics.
Result<CampaignSpec> ParseCampaignSpec(const std::string& text, const std::string& file,
                                       const std::string& base_directory);

/// The resolved spec with every default, as canonical JSON (sorted keys, round-trip numbers,
/// no provenance and no resolved paths: the same spec gives the same text in any checkout).
std::string ResolvedSpecJson(const CampaignSpec& spec, int indent = -1);
/// FNV-1a 64 of ResolvedSpecJson(spec) (16 hex digits).
std::string SpecHash(const CampaignSpec& spec);

/// [obstacles] with anything but the identity (offset 0, scale 1): the flights' obstacles are
/// sampled, the records list them, and the table is in the resolved spec (else its hash is as before).
bool HasObstacleDispersion(const CampaignSpec& spec);
/// Any [safety] key set: the table is in the resolved spec (else its hash is as before).
bool HasSafetyLimits(const CampaignSpec& spec);

/// One key of the spec format, from the field list (spec_fields.h): what docs/campaign-format.md
/// documents and schemas/campaign.schema.json describes.
struct SpecKey {
  std::string key;            ///< dotted key ("fault.lambda"); a table is a key of type "table"
  std::string type;           ///< table, number, integer, string, name, names, dispersion, path, ...
  std::string rule;           ///< "in [0, 1]", "one of mc, lhs, sobol", ... ("" for a table)
  std::string default_value;  ///< the default as JSON text; "" for a required key or a table
  std::string doc;
  bool required = false;
  /// A key that stands for a family ("plant.<section>.<parameter>"): its members.
  std::vector<std::string> members;
  /// false: a key of [stopping] or [search], not in the resolved spec (how a campaign is flown).
  bool resolved = true;
};
/// Every table and key of the format, in the field list's order.
std::vector<SpecKey> CampaignSpecKeys();
/// The reference table of docs/campaign-format.md, generated from CampaignSpecKeys().
std::string CampaignSpecKeysMarkdown();

/// Coordinates the spec's design needs.
DesignDims DimsOf(const CampaignSpec& spec);
/// The spec's design (validated by LoadCampaignSpec, so this does not throw).
Design MakeDesign(const CampaignSpec& spec);

/// A spec with its model and LNN weights loaded: everything a run, fly or replay needs.
struct Campaign {
  CampaignSpec spec;
  model::HeliParameters params;
  std::string model_name;
  std::string model_hash;    ///< model::ModelHash of params
  fdd::LnnWeights lnn;
  std::string lnn_hash;      ///< hash of the canonical text of `lnn`
  bool default_lnn = true;   ///< no lnn_weights file: the default (untrained) weights
  std::string spec_hash;     ///< SpecHash(spec)
};

/// LoadCampaignSpec, then the model file (and LNN weights): all diagnostics of both at once.
Result<Campaign> LoadCampaign(const std::string& path, const std::string& base_directory = "");
/// The same from stored text (replay).
Result<Campaign> LoadCampaignFromText(const std::string& text, const std::string& file,
                                      const std::string& base_directory);

/// Canonical text of LNN weights (17 significant digits) and its hash.
std::string LnnHash(const fdd::LnnWeights& weights);

/// Flight i: the FlightSpec to fly and the canonical JSON of every sampled parameter.
struct SampledFlight {
  FlightSpec flight;
  std::string sampled_json;  ///< {"actuator":..., "kind":..., "t_fault_s":..., ...}
};

/// Maps the design point of flight `index` ∈ [0, spec.flights) to its FlightSpec (trace_every
/// = 0; the runner sets it). Deterministic: a pure function of (spec, design, index), so any
/// order of calls and any thread gives the same bits. @throws std::logic_error for an index out
/// of range or a design of other dimensions than DimsOf(spec).
SampledFlight SampleFlight(const CampaignSpec& spec, const Design& design, std::int64_t index);
/// SampleFlight(...).flight.
FlightSpec FlightSpecFor(const CampaignSpec& spec, const Design& design, std::int64_t index);

/// The parameters a FlightSpec applies, as canonical JSON with the same keys as sampled_json.
std::string AppliedParametersJson(const FlightSpec& flight);

/// The flight seed of flight `index`.
std::uint64_t FlightSeed(std::uint64_t campaign_seed, std::int64_t index);

}  // namespace shc::campaign
