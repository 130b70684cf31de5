#include "engine/shc/world.h"

#include <cmath>
#include <numbers>

#include "engine/common/check.h"
#include "engine/model/parameter_path.h"

namespace shc {

const char* SensorGroupName(int group) {
  static const char* const kNames[] = {"position", "velocity", "attitude", "rate"};
  SHC_CHECK(group >= 0 && group < kNumSensorGroups) << group;
  return kNames[group];
}

bool World::IsStill() const { return *this == World{}; }

Vector3d SteadyWindNed(const World& world) {
  const double from = world.wind_from_deg * std::numbers::pi / 180.0;
  return Vector3d(-world.wind_speed_m_s * std::cos(from), -world.wind_speed_m_s * std::sin(from),
                  -world.wind_up_m_s);
}

Matrix3d MeanWindAxes(const World& world) {
  const double to = world.wind_from_deg * std::numbers::pi / 180.0 + std::numbers::pi;
  Matrix3d r;
  r << std::cos(to), -std::sin(to), 0.0,
       std::sin(to), std::cos(to), 0.0,
       0.0, 0.0, 1.0;
  return r;
}

model::HeliParameters PlantParameters(const model::HeliParameters& model, const World& world) {
  model::HeliParameters p = model;
  for (const auto& [name, value] : world.plant) {
    const std::optional<model::ParameterRef> ref = model::FindParameter(&p, name);
    SHC_CHECK(ref.has_value()) << "no model parameter '" << name << "'";
    SHC_CHECK(model::InRange(ref->range, value)) << name << " = " << value << " must be "
                                                 << model::DescribeRange(ref->range);
    *ref->value = value;
  }
  const Vector3d wind = SteadyWindNed(world);
  p.environment.wind_north_m_s += wind(0);
  p.environment.wind_east_m_s += wind(1);
  p.environment.wind_down_m_s += wind(2);
  return p;
}

}  // namespace shc
