#include "engine/fdd/health_band.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/common/check.h"

namespace shc::fdd {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

HealthBandDetector::HealthBandDetector(const HealthBandOptions& options) : options_(options) {
  SHC_CHECK(options.persistence >= 1 && options.persistence <= kMaxBandPersistence) << options.persistence;
  SHC_CHECK(options.band_sigmas > 0.0) << options.band_sigmas;
  Reset();
}

void HealthBandDetector::Reset() {
  for (auto& window : recent_) window.fill(0.0);
  run_.fill(0);
  run_start_.fill(kNaN);
  count_ = 0;
  isolated_ = -1;
  alarm_time_ = kNaN;
  detect_time_ = kNaN;
  first_exceedance_time_ = kNaN;
  max_persistent_ = 0.0;
}

HealthBandStep HealthBandDetector::Step(double t, const Effectiveness& lambda_hat, const Effectiveness& sigma) {
  HealthBandStep step;
  const int m = options_.persistence;
  const int slot = count_ % m;
  ++count_;
  int candidate = -1;
  for (int i = 0; i < kFailable; ++i) {
    const double d = (1.0 - lambda_hat(i)) / sigma(i);
    // A non-finite deviation counts as leaving the band: a diverging filter is not "healthy".
    const double value = std::isfinite(d) ? d : kInfinity;
    step.deviation(i) = value;
    recent_[i][slot] = value;
    if (count_ >= m) {
      const double window_min = *std::min_element(recent_[i].begin(), recent_[i].begin() + m);
      max_persistent_ = std::max(max_persistent_, window_min);
    }
    if (value > options_.band_sigmas) {
      if (run_[i] == 0) run_start_[i] = t;
      ++run_[i];
      if (std::isnan(first_exceedance_time_)) first_exceedance_time_ = t;
      if (run_[i] >= m && (candidate < 0 || value > step.deviation(candidate))) candidate = i;
    } else {
      run_[i] = 0;
    }
  }
  if (isolated_ < 0 && candidate >= 0) {
    isolated_ = candidate;
    alarm_time_ = run_start_[candidate];
    detect_time_ = t;
  }
  step.detected = isolated_ >= 0;
  step.isolated = isolated_;
  return step;
}

}  // namespace shc::fdd
