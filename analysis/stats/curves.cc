#include "analysis/stats/curves.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"

namespace shc::stats {

std::vector<ConvergencePoint> ConvergenceCurve(const std::vector<bool>& outcomes,
                                               std::span<const std::uint64_t> checkpoints,
                                               double confidence) {
  std::vector<ConvergencePoint> curve;
  curve.reserve(checkpoints.size());
  std::uint64_t k = 0;
  std::uint64_t consumed = 0;
  for (const std::uint64_t n : checkpoints) {
    SHC_CHECK(n > consumed && n <= outcomes.size())
        << "checkpoints must increase strictly within [1, " << outcomes.size() << "], got " << n
        << " after " << consumed;
    for (; consumed < n; ++consumed) k += outcomes[consumed] ? 1 : 0;
    const Proportion proportion{k, n};
    curve.push_back(
        ConvergencePoint{proportion, *proportion.p(), *WilsonInterval(proportion, confidence)});
  }
  return curve;
}

std::vector<std::uint64_t> LogSpacedCheckpoints(std::uint64_t total, int per_decade,
                                                std::uint64_t first) {
  SHC_CHECK(per_decade >= 1) << "per_decade must be >= 1, got " << per_decade;
  std::vector<std::uint64_t> checkpoints;
  if (total == 0) return checkpoints;
  first = std::clamp<std::uint64_t>(first, 1, total);
  const double step = std::pow(10.0, 1.0 / per_decade);
  for (double x = static_cast<double>(first); x < static_cast<double>(total); x *= step) {
    const auto n = static_cast<std::uint64_t>(std::llround(x));
    if (checkpoints.empty() || n > checkpoints.back()) checkpoints.push_back(n);
  }
  if (checkpoints.empty() || checkpoints.back() < total) checkpoints.push_back(total);
  return checkpoints;
}

RocCurve ComputeRoc(std::span<const double> negative_scores,
                    std::span<const double> positive_scores) {
  auto sorted_descending = [](std::span<const double> scores) {
    std::vector<double> sorted(scores.begin(), scores.end());
    SHC_CHECK(std::none_of(sorted.begin(), sorted.end(), [](double s) { return std::isnan(s); }))
        << "NaN score";
    std::sort(sorted.begin(), sorted.end(), std::greater<>());
    return sorted;
  };
  const std::vector<double> negatives = sorted_descending(negative_scores);
  const std::vector<double> positives = sorted_descending(positive_scores);
  const std::uint64_t n_negative = negatives.size();
  const std::uint64_t n_positive = positives.size();

  std::vector<double> thresholds;
  thresholds.reserve(negatives.size() + positives.size());
  std::merge(negatives.begin(), negatives.end(), positives.begin(), positives.end(),
             std::back_inserter(thresholds), std::greater<>());
  thresholds.erase(std::unique(thresholds.begin(), thresholds.end()), thresholds.end());

  RocCurve roc;
  roc.points.reserve(thresholds.size());
  std::uint64_t false_alarms = 0;
  std::uint64_t detections = 0;
  double area = 0.0;
  double previous_fpr = 0.0;
  double previous_tpr = 0.0;
  for (const double threshold : thresholds) {
    while (false_alarms < n_negative && negatives[false_alarms] >= threshold) ++false_alarms;
    while (detections < n_positive && positives[detections] >= threshold) ++detections;
    roc.points.push_back(RocPoint{threshold, Proportion{false_alarms, n_negative},
                                  Proportion{detections, n_positive}});
    if (n_negative > 0 && n_positive > 0) {
      const double fpr = static_cast<double>(false_alarms) / static_cast<double>(n_negative);
      const double tpr = static_cast<double>(detections) / static_cast<double>(n_positive);
      area += (fpr - previous_fpr) * (tpr + previous_tpr) / 2.0;
      previous_fpr = fpr;
      previous_tpr = tpr;
    }
  }
  if (n_negative > 0 && n_positive > 0) roc.auc = area;
  return roc;
}

}  // namespace shc::stats
