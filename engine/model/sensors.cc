#include "engine/model/sensors.h"

namespace shc::model {

Measurement MeasureExact(const AirframeState& x) {
  Measurement y;
  y.segment<3>(0) = x.segment<3>(kPosition.start);
  y.segment<3>(3) = x.segment<3>(kVelocity.start);
  y.segment<3>(6) = EulerFromQuaternion(x.segment<4>(kQuaternion.start));
  y.segment<3>(9) = x.segment<3>(kBodyRate.start);
  return y;
}

Measurement MeasurementSigma(const SensorParameters& s) {
  Measurement sigma;
  sigma << s.position_sigma_m, s.position_sigma_m, s.position_sigma_m, s.velocity_sigma_m_s,
      s.velocity_sigma_m_s, s.velocity_sigma_m_s, s.attitude_sigma_rad, s.attitude_sigma_rad,
      s.attitude_sigma_rad, s.rate_sigma_rad_s, s.rate_sigma_rad_s, s.rate_sigma_rad_s;
  return sigma;
}

SensorModel::SensorModel(const SensorParameters& sensors, const RandomStream& stream)
    : sigma_(MeasurementSigma(sensors)), stream_(stream) {}

Measurement SensorModel::Measure(const AirframeState& x) {
  Measurement y = MeasureExact(x);
  for (int i = 0; i < kNumMeasurements; ++i) y(i) += sigma_(i) * stream_.Normal();
  return y;
}

}  // namespace shc::model
