#include "analysis/stats/intervals.h"

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/beta.hpp>
#include <boost/math/distributions/normal.hpp>

#include "engine/common/check.h"

namespace shc::stats {
namespace {

void CheckConfidence(double confidence) {
  SHC_CHECK(confidence > 0.0 && confidence < 1.0) << "confidence must be in (0, 1), got "
                                                   << confidence;
}

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

// Standard normal quantile Φ⁻¹(q).
double NormalQuantile(double q) {
  return boost::math::quantile(boost::math::normal_distribution<double>(0.0, 1.0), q);
}

// Beta(a, b) quantile at probability q.
double BetaQuantile(double a, double b, double q) {
  return boost::math::quantile(boost::math::beta_distribution<double>(a, b), q);
}

// Wilson score bound with a signed z: z < 0 gives the lower, z > 0 the upper bound.
double WilsonBound(const Proportion& proportion, double z) {
  const double n = static_cast<double>(proportion.n);
  const double p = static_cast<double>(proportion.k) / n;
  const double z2 = z * z;
  const double denominator = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denominator;
  const double half = std::abs(z) / denominator * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
  // Exact at the edges: the formula gives 0 for k = 0 (lower) and 1 for k = n (upper) in exact
  // arithmetic; pin them so round-off cannot produce -1e-17 or 1 + 1e-16.
  if (z < 0.0 && proportion.k == 0) return 0.0;
  if (z > 0.0 && proportion.k == proportion.n) return 1.0;
  return Clamp01(z < 0.0 ? centre - half : centre + half);
}

// Clopper–Pearson lower bound with tail probability `tail` (α/2 two-sided, α one-sided).
double ClopperPearsonLower(const Proportion& proportion, double tail) {
  if (proportion.k == 0) return 0.0;
  return BetaQuantile(static_cast<double>(proportion.k),
                      static_cast<double>(proportion.n - proportion.k + 1), tail);
}

double ClopperPearsonUpper(const Proportion& proportion, double tail) {
  if (proportion.k == proportion.n) return 1.0;
  return BetaQuantile(static_cast<double>(proportion.k + 1),
                      static_cast<double>(proportion.n - proportion.k), 1.0 - tail);
}

double JeffreysLower(const Proportion& proportion, double tail) {
  if (proportion.k == 0) return 0.0;
  return BetaQuantile(static_cast<double>(proportion.k) + 0.5,
                      static_cast<double>(proportion.n - proportion.k) + 0.5, tail);
}

double JeffreysUpper(const Proportion& proportion, double tail) {
  if (proportion.k == proportion.n) return 1.0;
  return BetaQuantile(static_cast<double>(proportion.k) + 0.5,
                      static_cast<double>(proportion.n - proportion.k) + 0.5, 1.0 - tail);
}

double Lower(const Proportion& proportion, IntervalMethod method, double tail) {
  switch (method) {
    case IntervalMethod::kWilson:
      return WilsonBound(proportion, NormalQuantile(tail));
    case IntervalMethod::kClopperPearson:
      return ClopperPearsonLower(proportion, tail);
    case IntervalMethod::kJeffreys:
      return JeffreysLower(proportion, tail);
  }
  SHC_CHECK(false) << "unknown IntervalMethod";
  return 0.0;
}

double Upper(const Proportion& proportion, IntervalMethod method, double tail) {
  switch (method) {
    case IntervalMethod::kWilson:
      return WilsonBound(proportion, NormalQuantile(1.0 - tail));
    case IntervalMethod::kClopperPearson:
      return ClopperPearsonUpper(proportion, tail);
    case IntervalMethod::kJeffreys:
      return JeffreysUpper(proportion, tail);
  }
  SHC_CHECK(false) << "unknown IntervalMethod";
  return 1.0;
}

}  // namespace

std::optional<double> Proportion::p() const {
  if (n == 0) return std::nullopt;
  return static_cast<double>(k) / static_cast<double>(n);
}

Proportion MakeProportion(std::uint64_t k, std::uint64_t n) {
  SHC_CHECK(k <= n) << "a proportion needs k <= n, got k = " << k << ", n = " << n;
  return Proportion{k, n};
}

const char* ToString(IntervalMethod method) {
  switch (method) {
    case IntervalMethod::kWilson:
      return "wilson";
    case IntervalMethod::kClopperPearson:
      return "clopper_pearson";
    case IntervalMethod::kJeffreys:
      return "jeffreys";
  }
  return "unknown";
}

std::optional<Interval> TwoSidedInterval(const Proportion& proportion, IntervalMethod method,
                                         double confidence) {
  CheckConfidence(confidence);
  SHC_CHECK(proportion.k <= proportion.n) << "k = " << proportion.k << " > n = " << proportion.n;
  if (!proportion.measured()) return std::nullopt;
  const double tail = (1.0 - confidence) / 2.0;
  return Interval{Lower(proportion, method, tail), Upper(proportion, method, tail)};
}

std::optional<Interval> WilsonInterval(const Proportion& proportion, double confidence) {
  return TwoSidedInterval(proportion, IntervalMethod::kWilson, confidence);
}

std::optional<Interval> ClopperPearsonInterval(const Proportion& proportion, double confidence) {
  return TwoSidedInterval(proportion, IntervalMethod::kClopperPearson, confidence);
}

std::optional<Interval> JeffreysInterval(const Proportion& proportion, double confidence) {
  return TwoSidedInterval(proportion, IntervalMethod::kJeffreys, confidence);
}

std::optional<double> LowerBound(const Proportion& proportion, IntervalMethod method,
                                 double confidence) {
  CheckConfidence(confidence);
  SHC_CHECK(proportion.k <= proportion.n) << "k = " << proportion.k << " > n = " << proportion.n;
  if (!proportion.measured()) return std::nullopt;
  return Lower(proportion, method, 1.0 - confidence);
}

std::optional<double> UpperBound(const Proportion& proportion, IntervalMethod method,
                                 double confidence) {
  CheckConfidence(confidence);
  SHC_CHECK(proportion.k <= proportion.n) << "k = " << proportion.k << " > n = " << proportion.n;
  if (!proportion.measured()) return std::nullopt;
  return Upper(proportion, method, 1.0 - confidence);
}

std::optional<double> ZeroFailureUpperBound(std::uint64_t n, double confidence) {
  CheckConfidence(confidence);
  if (n == 0) return std::nullopt;
  return -std::expm1(std::log1p(-confidence) / static_cast<double>(n));
}

std::uint64_t ZeroFailureRunsNeeded(double p, double confidence) {
  CheckConfidence(confidence);
  SHC_CHECK(p > 0.0 && p < 1.0) << "failure probability must be in (0, 1), got " << p;
  const double runs = std::log1p(-confidence) / std::log1p(-p);
  return static_cast<std::uint64_t>(std::ceil(runs));
}

ProportionEstimate Estimate(std::uint64_t k, std::uint64_t n, double confidence) {
  const Proportion proportion = MakeProportion(k, n);
  return ProportionEstimate{proportion, proportion.p(), WilsonInterval(proportion, confidence),
                            ClopperPearsonInterval(proportion, confidence), confidence};
}

}  // namespace shc::stats
