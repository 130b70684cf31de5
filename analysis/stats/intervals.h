#pragma once
/// @file
/// Binomial proportions and their confidence intervals: Wilson score (the default), Clopper–Pearson
/// (exact, conservative, for certification-style claims) and Jeffreys (equal-tailed Bayesian with a
/// Beta(1/2, 1/2) prior), two-sided and one-sided, plus zero-failure demonstration bounds.
///
/// A proportion with n = 0 is "not measured": it has no estimate and no interval (std::nullopt),
/// never a fake 0. References: Wilson (1927); Clopper & Pearson (1934); Brown, Cai & DasGupta,
/// "Interval estimation for a binomial proportion", Statistical Science 16 (2001) 101–133.
///
/// Thread-safety: every function is pure and reentrant.

#include <cstdint>
#include <optional>

namespace shc::stats {

/// A closed interval [lower, upper] inside [0, 1] (or [-1, 1] for differences).
struct Interval {
  double lower = 0.0;
  double upper = 1.0;
};

/// k successes in n trials. n = 0 means "not measured".
struct Proportion {
  std::uint64_t k = 0;  ///< Number of successes (events), k <= n.
  std::uint64_t n = 0;  ///< Number of trials; 0 = not measured.

  /// True when there is at least one trial.
  bool measured() const { return n > 0; }
  /// The point estimate k / n, or std::nullopt when n = 0.
  std::optional<double> p() const;
};

/// Builds {k, n}. @throws std::logic_error if k > n.
Proportion MakeProportion(std::uint64_t k, std::uint64_t n);

/// The interval constructions offered.
enum class IntervalMethod { kWilson, kClopperPearson, kJeffreys };

/// Human-readable name: "wilson", "clopper_pearson", "jeffreys".
const char* ToString(IntervalMethod method);

/// Two-sided Wilson score interval at `confidence` (in (0, 1)), z = Φ⁻¹(1 − α/2), α = 1 − confidence:
///   centre = (p̂ + z²/2n) / (1 + z²/n),
///   half   = z / (1 + z²/n) · sqrt(p̂(1 − p̂)/n + z²/4n²).
/// @returns std::nullopt when n = 0. @throws std::logic_error if confidence ∉ (0, 1).
std::optional<Interval> WilsonInterval(const Proportion& proportion, double confidence = 0.95);

/// Two-sided Clopper–Pearson ("exact") interval:
///   lower = B⁻¹(α/2; k, n − k + 1)  (0 when k = 0),
///   upper = B⁻¹(1 − α/2; k + 1, n − k)  (1 when k = n),
/// with B⁻¹ the Beta quantile (Boost.Math). Equals Boost's
/// binomial_distribution::find_{lower,upper}_bound_on_p(n, k, α/2).
std::optional<Interval> ClopperPearsonInterval(const Proportion& proportion,
                                               double confidence = 0.95);

/// Two-sided Jeffreys interval: Beta(k + 1/2, n − k + 1/2) quantiles at α/2 and 1 − α/2, with the
/// lower bound set to 0 when k = 0 and the upper to 1 when k = n (Brown, Cai & DasGupta 2001).
std::optional<Interval> JeffreysInterval(const Proportion& proportion, double confidence = 0.95);

/// Two-sided interval by `method`.
std::optional<Interval> TwoSidedInterval(const Proportion& proportion, IntervalMethod method,
                                         double confidence = 0.95);

/// One-sided lower confidence bound L with P(p ≥ L) ≥ confidence: the two-sided formula with α in
/// place of α/2 (Wilson: z = Φ⁻¹(confidence); Clopper–Pearson: B⁻¹(1 − confidence; k, n − k + 1)).
/// Example: 1000/1000 gives Clopper–Pearson 0.05^(1/1000) = 0.9970 at 95 %.
std::optional<double> LowerBound(const Proportion& proportion, IntervalMethod method,
                                 double confidence = 0.95);

/// One-sided upper confidence bound U with P(p ≤ U) ≥ confidence.
/// Example: 0/299 gives Clopper–Pearson 1 − 0.05^(1/299) = 0.00997 at 95 %.
std::optional<double> UpperBound(const Proportion& proportion, IntervalMethod method,
                                 double confidence = 0.95);

/// Zero-failure bound "0 of n ⇒ p ≤ x at `confidence`": the one-sided Clopper–Pearson upper bound
/// for k = 0, x = 1 − (1 − confidence)^(1/n), evaluated as −expm1(ln(1 − confidence)/n).
/// @returns std::nullopt when n = 0.
std::optional<double> ZeroFailureUpperBound(std::uint64_t n, double confidence = 0.95);

/// Runs needed so that zero failures demonstrate p_fail ≤ p at `confidence`:
///   n = ⌈ln(1 − confidence) / ln(1 − p)⌉  → 299 (p = 1e-2), 2995 (1e-3), 29 956 (1e-4) at 95 %.
/// @throws std::logic_error if p ∉ (0, 1) or confidence ∉ (0, 1).
std::uint64_t ZeroFailureRunsNeeded(double p, double confidence = 0.95);

/// Everything the report prints for one rate: {k, n, p, Wilson, Clopper–Pearson}; the optionals are
/// empty together when n = 0.
struct ProportionEstimate {
  Proportion proportion;
  std::optional<double> p;
  std::optional<Interval> wilson;
  std::optional<Interval> clopper_pearson;
  double confidence = 0.95;
};

/// Builds a ProportionEstimate for k of n at `confidence`. @throws std::logic_error if k > n.
ProportionEstimate Estimate(std::uint64_t k, std::uint64_t n, double confidence = 0.95);

}  // namespace shc::stats
