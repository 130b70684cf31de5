#include "analysis/stats/weighted.h"

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/normal.hpp>

#include "engine/common/check.h"

namespace shc::stats {

std::optional<WeightedEstimate> SelfNormalisedEstimate(const std::vector<WeightedOutcome>& outcomes,
                                                       double confidence) {
  SHC_CHECK(confidence > 0.0 && confidence < 1.0) << "confidence must be in (0, 1)";
  double sum_w = 0.0, sum_w2 = 0.0, sum_wy = 0.0;
  for (const WeightedOutcome& o : outcomes) {
    SHC_CHECK(std::isfinite(o.weight) && o.weight >= 0.0) << "a likelihood ratio must be finite and >= 0";
    sum_w += o.weight;
    sum_w2 += o.weight * o.weight;
    if (o.event) sum_wy += o.weight;
  }
  if (outcomes.empty() || !(sum_w > 0.0)) return std::nullopt;
  WeightedEstimate e;
  e.n = outcomes.size();
  e.estimate = sum_wy / sum_w;
  double residual = 0.0;
  for (const WeightedOutcome& o : outcomes) {
    const double r = (o.event ? 1.0 : 0.0) - e.estimate;
    residual += o.weight * o.weight * r * r;
  }
  e.variance = residual / (sum_w * sum_w);
  e.kish_ess = sum_w * sum_w / sum_w2;
  const double p = e.estimate;
  e.effective_trials = e.variance > 0.0 ? p * (1.0 - p) / e.variance : e.kish_ess;
  // Wilson's score interval at (p̂, n*), n* real-valued.
  const double z = boost::math::quantile(boost::math::normal_distribution<double>(0.0, 1.0), 0.5 + 0.5 * confidence);
  const double n = e.effective_trials, z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = z / denominator * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  e.interval = {std::clamp(centre - half, 0.0, 1.0), std::clamp(centre + half, 0.0, 1.0)};
  return e;
}

}  // namespace shc::stats
