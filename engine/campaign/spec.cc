#include "engine/campaign/spec.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "engine/campaign/spec_fields.h"
#include "engine/common/check.h"
#include "engine/common/hash.h"
#include "engine/common/random.h"
#include "engine/fdd_io/lnn_weights_file.h"
#include "engine/io/toml_reader.h"
#include "engine/model/canonical.h"
#include "engine/model_io/model_file.h"
#include "engine/shc/world.h"

namespace shc::campaign {
namespace {

using Json = nlohmann::json;

void ApplyFdd(const FddSpec& f, fdd::DiagnoserOptions* options) {
  options->detector.threshold = f.threshold;
  options->detector.persistence = f.persistence;
  options->isolation.window = f.isolation_window;
  options->isolation.hold = f.isolation_hold;
}

Json Vector3Json(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

}  // namespace

const char* ToString(ControllerMode mode) { return NameIn(kControllerModeNames, mode); }

namespace {

// ---- sampling --------------------------------------------------------------------------------

// A dispersion consumes a coordinate only if it varies: a one-value Choice is a constant.
Coordinate Consumes(const Dispersion& d) {
  if (const auto* c = std::get_if<Choice>(&d)) {
    return c->values.size() > 1 ? Coordinate::kStratified : Coordinate::kNone;
  }
  return CoordinateOf(d);
}

bool HasFaultFreeStratum(const FaultSpec& f) { return f.fault_free_share > 0.0 && f.fault_free_share < 1.0; }

// Hands out a flight's coordinates in the documented order.
class PointCursor {
 public:
  explicit PointCursor(FlightPoint point) : point_(std::move(point)) {}
  ChoiceValue Draw(const Dispersion& d) {
    switch (Consumes(d)) {
      case Coordinate::kNone: return Nominal(d);
      case Coordinate::kContinuous:
        SHC_CHECK(next_continuous_ < point_.continuous.size()) << "design has too few continuous dims";
        return Sample(d, point_.continuous[next_continuous_++]);
      case Coordinate::kStratified:
        SHC_CHECK(next_stratified_ < point_.stratified.size()) << "design has too few stratified dims";
        return Sample(d, point_.stratified[next_stratified_++]);
    }
    return Nominal(d);
  }
  double DrawNumber(const Dispersion& d) { return std::get<double>(Draw(d)); }
  std::string DrawName(const Dispersion& d) { return std::get<std::string>(Draw(d)); }
  double DrawStratum() {
    SHC_CHECK(next_stratified_ < point_.stratified.size()) << "design has too few stratified dims";
    return point_.stratified[next_stratified_++];
  }
  const FlightPoint& point() const { return point_; }

 private:
  FlightPoint point_;
  std::size_t next_continuous_ = 0;
  std::size_t next_stratified_ = 0;
};

// The world's coordinates, after every other (spec.h): environment, plant, sensor bias, noise.
template <class Count>
void CountWorldDims(const CampaignSpec& spec, Count count) {
  const EnvironmentSpec& e = spec.environment;
  for (const Dispersion* d : {&e.wind_speed_m_s, &e.wind_from_deg, &e.wind_up_m_s, &e.w20_m_s, &e.altitude_m}) {
    count(*d, 1);
  }
  for (const PlantDispersion& p : spec.plant) count(p.dispersion, 1);
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (!spec.sensors.bias_axes[g]) count(spec.sensors.bias[g], 3);
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (spec.sensors.noise_scale[g]) count(*spec.sensors.noise_scale[g], 1);
  }
}

World DrawWorld(const CampaignSpec& spec, PointCursor* cursor) {
  World w;
  const EnvironmentSpec& e = spec.environment;
  w.wind_speed_m_s = cursor->DrawNumber(e.wind_speed_m_s);
  w.wind_from_deg = cursor->DrawNumber(e.wind_from_deg);
  w.wind_up_m_s = cursor->DrawNumber(e.wind_up_m_s);
  w.dryden = e.dryden;
  w.w20_m_s = cursor->DrawNumber(e.w20_m_s);
  w.altitude_m = cursor->DrawNumber(e.altitude_m);
  for (const PlantDispersion& p : spec.plant) {
    const double v = cursor->DrawNumber(p.dispersion);
    w.plant.emplace_back(p.name, p.scale ? v * p.nominal : v);
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (spec.sensors.bias_axes[g]) {
      w.sensor_bias[g] = *spec.sensors.bias_axes[g];
    } else {
      for (int axis = 0; axis < 3; ++axis) w.sensor_bias[g](axis) = cursor->DrawNumber(spec.sensors.bias[g]);
    }
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (spec.sensors.noise_scale[g]) w.noise_scale[g] = cursor->DrawNumber(*spec.sensors.noise_scale[g]);
  }
  return w;
}

// Every world quantity of a flight (sampled and applied use the same keys); `noise` is the
// flight's [noise] scale, the default of the groups.
Json WorldJson(const World& w, double noise) {
  Json j;
  j["wind_speed_m_s"] = w.wind_speed_m_s;
  j["wind_from_deg"] = w.wind_from_deg;
  j["wind_up_m_s"] = w.wind_up_m_s;
  j["wind_ned_m_s"] = Vector3Json(SteadyWindNed(w));
  j["turbulence"] = w.dryden ? "dryden" : "none";
  j["w20_m_s"] = w.dryden ? Json(w.w20_m_s) : Json();
  j["altitude_m"] = w.dryden ? Json(w.altitude_m) : Json();
  Json plant = Json::object();
  for (const auto& [name, value] : w.plant) plant[name] = value;
  j["plant"] = plant;
  Json bias = Json::object(), scale = Json::object();
  for (int g = 0; g < kNumSensorGroups; ++g) {
    bias[SensorGroupName(g)] = Vector3Json(w.sensor_bias[g]);
    scale[SensorGroupName(g)] = w.noise_scale[g].value_or(noise);
  }
  j["sensor_bias"] = bias;
  j["noise_scale"] = scale;
  return j;
}

// The flight's obstacles [{center, radius_m}] (a spec with [obstacles]: they were sampled).
Json ObstaclesJson(const std::vector<SphereObstacle>& obstacles) {
  Json j = Json::array();
  for (const SphereObstacle& o : obstacles) j.push_back(Json{{"center", Vector3Json(o.center)}, {"radius_m", o.radius_m}});
  return j;
}

// Keys of the parameters a flight applies; the same function serves sampled and applied values.
Json ParametersJson(const FlightSpec& f) {
  const model::ActuatorFault& fault = f.fault;
  Json j;
  j["seed"] = f.seed;
  j["duration_s"] = f.duration_s;
  j["noise_scale"] = f.sensor_noise_scale;
  j["position_offset_m"] = Vector3Json(f.initial_position_offset_m);
  const bool active = fault.active();
  j["fault_free"] = !active;
  j["actuator"] = active ? model::ActuatorName(static_cast<model::Actuator>(fault.actuator)) : "none";
  j["kind"] = active ? model::FaultKindName(fault.kind) : "none";
  j["t_fault_s"] = active ? Json(fault.onset_s) : Json();
  const bool has_lambda = active && (fault.kind == model::FaultKind::kAbrupt ||
                                     fault.kind == model::FaultKind::kIncipient);
  j["lambda"] = has_lambda ? Json(fault.effectiveness) : Json();
  j["bias"] = has_lambda ? Json(fault.bias) : Json();
  j["ramp_s"] = active && fault.kind == model::FaultKind::kIncipient ? Json(fault.ramp_s) : Json();
  j["hard_over_position"] =
      active && fault.kind == model::FaultKind::kHardOver ? Json(fault.hard_over_position) : Json();
  if (!f.world.IsStill()) j["world"] = WorldJson(f.world, f.sensor_noise_scale);
  if (f.obstacles_dispersed) j["obstacles"] = ObstaclesJson(f.scene.obstacles);
  return j;
}

}  // namespace

const char* ToString(TracePolicy policy) { return NameIn(kTracePolicyNames, policy); }

Result<CampaignSpec> ParseCampaignSpec(const std::string& text, const std::string& file,
                                       const std::string& base_directory) {
  Result<toml::table> parsed = io::ParseTomlText(text, file);  // size and depth limits first
  if (!parsed.ok()) return parsed.errors();
  const toml::table& root = parsed.value();
  std::vector<Diagnostic> errors;
  CampaignSpec spec;
  spec.file = file;
  spec.text = text;
  spec_fields::ReadCampaignSpecTables(root, file, base_directory, &spec, &errors);
  if (root.get("fault") == nullptr) spec.fault.fault_free_share = 1.0;  // no [fault]: a fault-free campaign
  if (errors.empty()) {
    for (Diagnostic d : ValidateDesign(spec.design, static_cast<std::uint64_t>(spec.flights), DimsOf(spec))) {
      d.file = file;
      errors.push_back(d);
    }
  }
  if (!errors.empty()) return errors;
  ApplyFdd(spec.fdd, &spec.fdd_options);
  return spec;
}

Result<CampaignSpec> LoadCampaignSpec(const std::string& path, const std::string& base_directory) {
  Result<std::string> text = io::ReadTomlFile(path);  // regular file, size limit before reading
  if (!text.ok()) return text.errors();
  const std::string base = !base_directory.empty()
                               ? base_directory
                               : std::filesystem::path(path).parent_path().string();
  return ParseCampaignSpec(text.value(), path, base.empty() ? "." : base);
}

std::string SpecHash(const CampaignSpec& spec) { return HexHash(ResolvedSpecJson(spec)); }

std::string LnnHash(const fdd::LnnWeights& weights) {
  std::string text;
  char buffer[40];
  for (const fdd::LinearNeuron& n : weights.neuron) {
    for (int i = 0; i < fdd::kLnnInputs; ++i) {
      std::snprintf(buffer, sizeof buffer, "%.17g ", n.W(i));
      text += buffer;
    }
    std::snprintf(buffer, sizeof buffer, "%.17g\n", n.b);
    text += buffer;
  }
  return HexHash(text);
}

namespace {

Result<Campaign> FinishCampaign(Result<CampaignSpec> spec_result) {
  if (!spec_result.ok()) return spec_result.errors();
  Campaign c;
  c.spec = std::move(spec_result).value();
  std::vector<Diagnostic> errors;
  Result<model_io::ModelFile> model = model_io::LoadModelFile(c.spec.model_path);
  if (!model.ok()) {
    errors = model.errors();
  } else {
    c.params = model.value().params;
    c.model_name = model.value().name;
    c.model_hash = model::ModelHash(c.params);
  }
  c.default_lnn = c.spec.lnn_weights.empty();
  if (!c.default_lnn && model.ok()) {
    // Strict: wrong shape, unknown keys or weights trained for another model are errors.
    Result<fdd_io::LnnWeightsFile> weights = fdd_io::LoadLnnWeightsFile(c.spec.lnn_weights_path, c.model_hash);
    if (weights.ok()) {
      c.lnn = weights.value().weights;
    } else {
      errors.insert(errors.end(), weights.errors().begin(), weights.errors().end());
    }
  }
  if (model.ok()) spec_fields::CheckPlantAgainstModel(c.params, &c.spec, &errors);
  if (!errors.empty()) return errors;
  c.lnn_hash = LnnHash(c.lnn);
  c.spec.fdd_options = fdd::DefaultDiagnoserOptions(c.params);
  ApplyFdd(c.spec.fdd, &c.spec.fdd_options);
  c.spec_hash = SpecHash(c.spec);
  return c;
}

}  // namespace

Result<Campaign> LoadCampaign(const std::string& path, const std::string& base_directory) {
  return FinishCampaign(LoadCampaignSpec(path, base_directory));
}

Result<Campaign> LoadCampaignFromText(const std::string& text, const std::string& file,
                                      const std::string& base_directory) {
  return FinishCampaign(ParseCampaignSpec(text, file, base_directory));
}

DesignDims DimsOf(const CampaignSpec& spec) {
  DesignDims dims;
  auto count = [&dims](const Dispersion& d, int times = 1) {
    const Coordinate c = Consumes(d);
    if (c == Coordinate::kContinuous) dims.continuous += times;
    if (c == Coordinate::kStratified) dims.stratified += times;
  };
  const FaultSpec& f = spec.fault;
  if (HasFaultFreeStratum(f)) ++dims.stratified;
  count(f.actuator);
  count(f.kind);
  count(f.hard_over_position);
  count(f.time_s);
  count(f.lambda);
  count(f.bias);
  count(f.ramp_s);
  count(spec.noise_scale);
  count(spec.position_offset_m, 3);
  CountWorldDims(spec, count);
  count(spec.obstacle_offset_m, 3);  // after the world: specs without [obstacles] sample as before
  count(spec.obstacle_radius_scale);
  return dims;
}

Design MakeDesign(const CampaignSpec& spec) {
  return Design(spec.design, spec.seed, static_cast<std::uint64_t>(spec.flights), DimsOf(spec));
}

std::uint64_t FlightSeed(std::uint64_t campaign_seed, std::int64_t index) {
  return RandomStream(campaign_seed, static_cast<std::uint64_t>(index), StreamId("flight")).Bits();
}

SampledFlight SampleFlight(const CampaignSpec& spec, const Design& design, std::int64_t index) {
  SHC_CHECK(index >= 0 && index < spec.flights) << "flight index " << index << " outside [0, " << spec.flights << ")";
  const DesignDims dims = DimsOf(spec);
  SHC_CHECK(design.dims().continuous == dims.continuous && design.dims().stratified == dims.stratified &&
            design.num_flights() == static_cast<std::uint64_t>(spec.flights))
      << "the design was not made for this spec (MakeDesign)";
  PointCursor cursor(design.PointFor(static_cast<std::uint64_t>(index)));
  const FaultSpec& f = spec.fault;

  // Stratified factors first, then continuous coordinates, in the order of spec.h.
  bool fault_free = f.fault_free_share >= 1.0;
  if (HasFaultFreeStratum(f)) {
    const Choice stratum{{0.0, 1.0}, {1.0 - f.fault_free_share, f.fault_free_share}};
    fault_free = stratum.SampleIndex(cursor.DrawStratum()) == 1;
  }
  const std::string actuator = cursor.DrawName(f.actuator);
  const std::string kind = cursor.DrawName(f.kind);
  const double hard_over = cursor.DrawNumber(f.hard_over_position);
  const double onset = cursor.DrawNumber(f.time_s);
  const double lambda = cursor.DrawNumber(f.lambda);
  const double bias = cursor.DrawNumber(f.bias);
  const double ramp = cursor.DrawNumber(f.ramp_s);
  const double noise = cursor.DrawNumber(spec.noise_scale);
  Vector3d offset;
  for (int axis = 0; axis < 3; ++axis) offset(axis) = cursor.DrawNumber(spec.position_offset_m);
  const World world = DrawWorld(spec, &cursor);
  Vector3d obstacle_offset;
  for (int axis = 0; axis < 3; ++axis) obstacle_offset(axis) = cursor.DrawNumber(spec.obstacle_offset_m);
  const double radius_scale = cursor.DrawNumber(spec.obstacle_radius_scale);

  SampledFlight out;
  FlightSpec& fs = out.flight;
  fs.flight_index = index;
  fs.seed = FlightSeed(spec.seed, index);
  fs.duration_s = spec.duration_s;
  fs.scene = spec.scene;
  for (SphereObstacle& o : fs.scene.obstacles) o = SphereObstacle{o.center + obstacle_offset, o.radius_m * radius_scale};
  fs.sensor_noise_scale = noise;
  fs.initial_position_offset_m = offset;
  fs.world = world;
  fs.fdd = spec.fdd_options;
  fs.identification_delay_s = spec.fdd.identification_delay_s;
  fs.lambda_grid = spec.fdd.lambda_grid;
  fs.max_attitude_rad = spec.max_attitude_rad;
  fs.max_path_deviation_m = spec.max_path_deviation_m;
  fs.safety = spec.safety;
  fs.obstacles_dispersed = HasObstacleDispersion(spec);
  fs.trace_every = 0;
  if (!fault_free) {
    // The spec's rules admit only these names ([fault] in spec_fields.h), so both lookups succeed.
    const std::optional<model::Actuator> fault_actuator = model::ActuatorFromName(actuator);
    const std::optional<model::FaultKind> fault_kind = model::FaultKindFromName(kind);
    SHC_CHECK(fault_actuator && fault_kind) << "sampled fault '" << actuator << "' '" << kind << "' has no enum";
    fs.fault.actuator = static_cast<int>(*fault_actuator);
    fs.fault.kind = *fault_kind;
    fs.fault.onset_s = onset;
    fs.fault.effectiveness = lambda;
    fs.fault.bias = bias;
    fs.fault.ramp_s = ramp;
    fs.fault.hard_over_position = hard_over;
    // Stuck and hard-over faults have λ = 0 by definition (actuators.h); the record's ground truth
    // then says so. Their ū is the latched position (stuck, not known before the flight: 0 here)
    // or the hard-over side.
    if (fs.fault.kind == model::FaultKind::kStuck || fs.fault.kind == model::FaultKind::kHardOver) {
      fs.fault.effectiveness = 0.0;
      fs.fault.bias = fs.fault.kind == model::FaultKind::kHardOver ? hard_over : 0.0;
    }
  }
  // The sampled values, written from the draws (not from fs), so AppliedParametersJson(fs)
  // equal to this is a real check that every draw reached the FlightSpec.
  Json s;
  s["seed"] = FlightSeed(spec.seed, index);
  s["duration_s"] = spec.duration_s;
  s["noise_scale"] = noise;
  s["position_offset_m"] = Vector3Json(offset);
  s["fault_free"] = fault_free;
  s["actuator"] = fault_free ? "none" : actuator;
  s["kind"] = fault_free ? "none" : kind;
  s["t_fault_s"] = fault_free ? Json() : Json(onset);
  const bool has_lambda = !fault_free && (kind == "abrupt" || kind == "incipient");
  s["lambda"] = has_lambda ? Json(lambda) : Json();
  s["bias"] = has_lambda ? Json(bias) : Json();
  s["ramp_s"] = !fault_free && kind == "incipient" ? Json(ramp) : Json();
  s["hard_over_position"] = !fault_free && kind == "hard_over" ? Json(hard_over) : Json();
  if (!world.IsStill()) s["world"] = WorldJson(world, noise);
  if (fs.obstacles_dispersed) {
    std::vector<SphereObstacle> moved = spec.scene.obstacles;  // from the draws, as the rest of s
    for (SphereObstacle& o : moved) o = SphereObstacle{o.center + obstacle_offset, o.radius_m * radius_scale};
    s["obstacles"] = ObstaclesJson(moved);
  }
  out.sampled_json = s.dump();
  return out;
}

FlightSpec FlightSpecFor(const CampaignSpec& spec, const Design& design, std::int64_t index) {
  return SampleFlight(spec, design, index).flight;
}

std::string AppliedParametersJson(const FlightSpec& flight) { return ParametersJson(flight).dump(); }

bool HasObstacleDispersion(const CampaignSpec& s) {
  const auto* offset = std::get_if<Constant>(&s.obstacle_offset_m);
  const auto* scale = std::get_if<Constant>(&s.obstacle_radius_scale);
  return offset == nullptr || scale == nullptr || offset->value != 0.0 || scale->value != 1.0;
}

bool HasSafetyLimits(const CampaignSpec& s) {
  const SafetyLimits& l = s.safety;
  for (const std::optional<double>* v : {&l.goal_tolerance_m, &l.deadline_s, &l.corridor_half_width_m,
                                         &l.max_attitude_rad, &l.min_rotor_speed_fraction, &l.saturation_window_s,
                                         &l.recovery_tolerance_m, &l.hold_time_s}) {
    if (v->has_value()) return true;
  }
  return false;
}

}  // namespace shc::campaign

