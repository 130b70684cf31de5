#include "engine/campaign/search_flights.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>

#include "engine/common/check.h"
#include "engine/model/actuators.h"
#include "engine/model/state.h"

namespace shc::campaign {
namespace {

// Visits the record for field `name`: whether it exists and is numeric, and its value.
struct FieldFinder {
  const std::string& name;
  bool numeric = false;
  double value = std::numeric_limits<double>::quiet_NaN();
  template <class T>
  void Field(const char* field, T* member, const FieldInfo&) {
    if (name != field) return;
    using U = std::remove_const_t<T>;
    if constexpr (std::is_same_v<U, double>) {
      numeric = true;
      value = *member;
    } else if constexpr (std::is_same_v<U, std::optional<double>>) {
      numeric = true;
      if (member->has_value()) value = **member;
    } else if constexpr (std::is_same_v<U, int> || std::is_same_v<U, std::int64_t>) {
      numeric = true;
      value = static_cast<double>(*member);
    }
  }
};

std::string Round(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

}  // namespace

std::optional<std::pair<double, double>> SearchSupport(const Dispersion& dispersion) {
  if (const auto* u = std::get_if<Uniform>(&dispersion)) return std::make_pair(u->min, u->max);
  if (const auto* t = std::get_if<TruncatedNormal>(&dispersion)) return std::make_pair(t->min, t->max);
  return std::nullopt;
}

const Dispersion& CoordinateDispersion(const CampaignSpec& spec, const std::string& key) {
  if (key == "fault.lambda") return spec.fault.lambda;
  if (key == "fault.time_s") return spec.fault.time_s;
  SHC_CHECK(key == "fault.bias") << "not a search coordinate: " << key;
  return spec.fault.bias;
}

void SetCoordinate(const std::string& key, double value, SearchPoint* point) {
  if (key == "fault.lambda") {
    point->lambda = value;
  } else if (key == "fault.time_s") {
    point->onset_s = value;
  } else {
    SHC_CHECK(key == "fault.bias") << "not a search coordinate: " << key;
    point->bias = value;
  }
}

SearchPoint NominalPoint(const CampaignSpec& spec, int actuator) {
  SearchPoint p;
  p.actuator = actuator;
  p.lambda = Mean(spec.fault.lambda).value_or(1.0);
  p.onset_s = Mean(spec.fault.time_s).value_or(0.0);
  p.bias = Mean(spec.fault.bias).value_or(0.0);
  p.seed = FlightSeed(spec.seed, 0);
  return p;
}

FlightSpec SearchFlightSpec(const CampaignSpec& spec, const Design& design, const SearchPoint& point) {
  FlightSpec flight = SampleFlight(spec, design, 0).flight;
  // As `shc fly --fault` builds it (ParseFault in engine/cli/fly_command.cc).
  model::ActuatorFault fault;
  fault.actuator = point.actuator;
  fault.kind = model::FaultKind::kAbrupt;
  fault.effectiveness = point.lambda;
  fault.onset_s = point.onset_s;
  fault.bias = point.bias;
  flight.fault = fault;
  flight.seed = point.seed;
  flight.trace_every = 0;
  return flight;
}

bool IsNumericRecordField(const std::string& name) {
  FieldFinder finder{name};
  const FlightRecord record;
  record.Visit(&finder);
  return finder.numeric;
}

double RecordFieldValue(const FlightRecord& record, const std::string& name) {
  FieldFinder finder{name};
  record.Visit(&finder);
  SHC_CHECK(finder.numeric) << name << " is not a numeric record field";
  return finder.value;
}

std::string ReplayCommand(const std::string& spec_path, const SearchPoint& point, const std::string& arm) {
  return "shc fly " + spec_path + " --flight 0 --arm " + arm + " --fault " +
         model::ActuatorIndexName(point.actuator) + ":" + Round(point.lambda) + "@" + Round(point.onset_s) +
         ",bias=" + Round(point.bias) + " --seed " + std::to_string(point.seed);
}

}  // namespace shc::campaign
