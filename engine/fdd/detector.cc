#include "engine/fdd/detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/common/check.h"

namespace shc::fdd {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

double Wssr(const State& residual, const State& variance, double floor) {
  double sum = 0.0;
  for (int i = 0; i < kStates; ++i) sum += residual(i) * residual(i) / std::max(variance(i), floor);
  return sum;
}

WssrDetector::WssrDetector(const DetectorOptions& options) : options_(options) {
  SHC_CHECK(options.persistence >= 1 && options.persistence <= kMaxPersistence) << options.persistence;
  SHC_CHECK(options.threshold > 0.0) << options.threshold;
  SHC_CHECK(options.variance_floor > 0.0) << options.variance_floor;
  Reset();
}

void WssrDetector::Reset() {
  recent_.fill(0.0);
  count_ = 0;
  run_ = 0;
  detected_ = false;
  alarm_time_ = kNaN;
  detect_time_ = kNaN;
  first_exceedance_time_ = kNaN;
  run_start_ = kNaN;
  max_wssr_ = 0.0;
  max_persistent_ = 0.0;
}

DetectorStep WssrDetector::Step(double t, const State& residual, const State& filter_variance) {
  const State& variance = options_.use_filter_variance ? filter_variance : options_.residual_variance;
  DetectorStep step;
  step.wssr = Wssr(residual, variance, options_.variance_floor);
  // A non-finite WSSR counts as an exceedance: a diverging filter is not "no fault".
  const bool finite = std::isfinite(step.wssr);
  const double value = finite ? step.wssr : std::numeric_limits<double>::infinity();

  const int m = options_.persistence;
  recent_[count_ % m] = value;
  ++count_;
  max_wssr_ = std::max(max_wssr_, value);
  if (count_ >= m) {
    double window_min = recent_[0];
    for (int i = 1; i < m; ++i) window_min = std::min(window_min, recent_[i]);
    max_persistent_ = std::max(max_persistent_, window_min);
  }

  step.exceeded = value > options_.threshold;
  if (step.exceeded) {
    if (run_ == 0) run_start_ = t;
    ++run_;
    if (std::isnan(first_exceedance_time_)) first_exceedance_time_ = t;
    if (!detected_) alarm_time_ = run_start_;
    if (!detected_ && run_ >= m) {
      detected_ = true;
      detect_time_ = t;
    }
  } else {
    run_ = 0;
  }
  step.detected = detected_;
  return step;
}

double CalibrateThreshold(std::span<const double> persistent_maxima, double false_alarm_probability,
                          double margin) {
  SHC_CHECK(!persistent_maxima.empty());
  SHC_CHECK(false_alarm_probability > 0.0 && false_alarm_probability < 1.0) << false_alarm_probability;
  SHC_CHECK(margin >= 1.0) << margin;
  std::vector<double> sorted(persistent_maxima.begin(), persistent_maxima.end());
  std::sort(sorted.begin(), sorted.end());
  const double n = static_cast<double>(sorted.size());
  const double rank = std::ceil((1.0 - false_alarm_probability) * (n + 1.0));
  const int index = std::clamp(static_cast<int>(rank) - 1, 0, static_cast<int>(sorted.size()) - 1);
  return sorted[index] * margin;
}

}  // namespace shc::fdd
