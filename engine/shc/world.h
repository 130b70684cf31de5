#pragma once
/// @file
/// The world one flight flies in (docs/world.md): steady wind, Dryden turbulence, the plant's
/// parameters where they differ from the model, sensor biases and noise per channel group. Plant
/// side only: the FDD's model, the LNN weights and the controller designs stay nominal.
///
/// Wind: meteorological convention. `wind_from_deg` is the direction the wind blows from (0 =
/// north, 90 = east, clockwise); the steady wind in NED is
///   W_N = [−S cos ψ_from, −S sin ψ_from, −W_up].
/// Mean-wind axes of the turbulence: u along the direction the wind blows towards (defined by
/// ψ_from also when S = 0), v 90° to its right, w down; R_NW = [û v̂ ŵ] maps them to NED.
/// Turbulence speed V = |W_N − V̄_ground| (V̄_ground = mission displacement / duration), floored by
/// model::kMinTurbulenceAirspeed.
///
/// A still world (World{}: no wind, no turbulence, nominal plant, no biases, the [noise] scale
/// everywhere) is exactly the world of flights before these settings existed: shc::Fly then takes
/// the same code path bit for bit, and the record carries no world object.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/eigen_types.h"
#include "engine/model/parameters.h"

namespace shc {

/// The sensor channel groups of model::Measurement, 3 channels each, in measurement order.
enum class SensorGroup : int { kPosition = 0, kVelocity, kAttitude, kRate };
inline constexpr int kNumSensorGroups = 4;
/// "position", "velocity", "attitude", "rate".
const char* SensorGroupName(int group);

struct World {
  double wind_speed_m_s = 0.0;   ///< steady horizontal wind speed S ≥ 0
  double wind_from_deg = 0.0;    ///< ψ_from, degrees clockwise from north
  double wind_up_m_s = 0.0;      ///< steady vertical wind, positive up (an updraft)
  bool dryden = false;           ///< Dryden turbulence on
  double w20_m_s = 0.0;          ///< wind speed at 20 ft (light 7.7, moderate 15.4, severe 23.2)
  double altitude_m = 10.0;      ///< height above ground for the low-altitude scales
  /// Plant parameters that differ from the model: (dotted name, applied absolute value).
  std::vector<std::pair<std::string, double>> plant;
  /// Constant measurement bias per group, per axis (position m, velocity m/s, attitude rad,
  /// rate rad/s).
  std::array<Vector3d, kNumSensorGroups> sensor_bias{Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero(),
                                                     Vector3d::Zero()};
  /// Noise scale per group; nullopt: the flight's sensor_noise_scale.
  std::array<std::optional<double>, kNumSensorGroups> noise_scale{};

  /// True for the still world (see the file comment).
  bool IsStill() const;
  bool operator==(const World&) const = default;
};

/// W_N [m/s] of the steady wind.
Vector3d SteadyWindNed(const World& world);
/// R_NW: columns û, v̂, ŵ of the mean-wind axes in NED.
Matrix3d MeanWindAxes(const World& world);

/// The model with the world's plant parameters and its steady wind added to the model's own.
/// @throws std::logic_error for a parameter name the model does not have or a value outside its
/// range (the campaign spec validates both before any flight).
model::HeliParameters PlantParameters(const model::HeliParameters& model, const World& world);

}  // namespace shc
