#pragma once
/// @file
/// Noisy measurements of position (NED), body velocity, Euler attitude and body rates:
///   y = [p_N (3) | v_B (3) | φ θ ψ (3) | p q r (3)] + ν,  ν ~ N(0, diag(σ²))
/// The 12 channels match the chapter's R (seed §7.1). Noise comes from a counter-based stream
/// seeded per flight (engine/common/random.h): never a global generator.

#include "engine/common/eigen_types.h"
#include "engine/common/random.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"

namespace shc::model {

inline constexpr int kNumMeasurements = 12;
using Measurement = Vector<kNumMeasurements>;

/// Noise-free measurement of an airframe state.
Measurement MeasureExact(const AirframeState& x);
/// Standard deviations σ of the 12 channels.
Measurement MeasurementSigma(const SensorParameters& sensors);

class SensorModel {
 public:
  SensorModel(const SensorParameters& sensors, const RandomStream& stream);
  /// One noisy measurement; advances the stream by 12 normal draws.
  Measurement Measure(const AirframeState& x);
  const Measurement& sigma() const { return sigma_; }

 private:
  Measurement sigma_;
  RandomStream stream_;
};

}  // namespace shc::model
