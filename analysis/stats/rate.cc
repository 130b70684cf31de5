#include "analysis/stats/rate.h"

#include <boost/math/distributions/chi_squared.hpp>

#include "engine/common/check.h"

namespace shc::stats {
namespace {

double ChiSquareQuantile(double degrees_of_freedom, double q) {
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(degrees_of_freedom), q);
}

void CheckRate(const Rate& rate, double confidence) {
  SHC_CHECK(rate.exposure >= 0.0) << "exposure must be >= 0, got " << rate.exposure;
  SHC_CHECK(confidence > 0.0 && confidence < 1.0) << "confidence must be in (0, 1), got "
                                                   << confidence;
}

}  // namespace

std::optional<double> Rate::value() const {
  if (!measured()) return std::nullopt;
  return static_cast<double>(count) / exposure;
}

std::optional<Interval> GarwoodInterval(const Rate& rate, double confidence) {
  CheckRate(rate, confidence);
  if (!rate.measured()) return std::nullopt;
  const double alpha = 1.0 - confidence;
  const double k = static_cast<double>(rate.count);
  const double lower = rate.count == 0 ? 0.0 : ChiSquareQuantile(2.0 * k, alpha / 2.0) / 2.0;
  const double upper = ChiSquareQuantile(2.0 * k + 2.0, 1.0 - alpha / 2.0) / 2.0;
  return Interval{lower / rate.exposure, upper / rate.exposure};
}

std::optional<double> RateUpperBound(const Rate& rate, double confidence) {
  CheckRate(rate, confidence);
  if (!rate.measured()) return std::nullopt;
  const double k = static_cast<double>(rate.count);
  return ChiSquareQuantile(2.0 * k + 2.0, confidence) / 2.0 / rate.exposure;
}

}  // namespace shc::stats
