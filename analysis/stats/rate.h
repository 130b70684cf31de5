#pragma once
/// @file
/// Event rates per unit of exposure (false alarms or losses per flight hour): a Poisson count k
/// over exposure T with the exact (Garwood 1936) interval
///   lower = χ²(α/2; 2k) / 2T  (0 when k = 0),   upper = χ²(1 − α/2; 2k + 2) / 2T,
/// and the one-sided upper bound χ²(confidence; 2k + 2) / 2T (k = 0: −ln(1 − confidence)/T, the
/// "rule of three" 2.996/T at 95 %). T = 0 means "not measured".
///
/// Thread-safety: every function is pure and reentrant.

#include <cstdint>
#include <optional>

#include "analysis/stats/intervals.h"

namespace shc::stats {

/// k events over an exposure (e.g. flight hours).
struct Rate {
  std::uint64_t count = 0;  ///< Number of events k.
  double exposure = 0.0;    ///< Exposure T > 0 (unit of the rate's denominator); 0 = not measured.

  bool measured() const { return exposure > 0.0; }
  /// k / T, or std::nullopt when T = 0.
  std::optional<double> value() const;
};

/// Garwood two-sided interval for the rate. @returns std::nullopt when T = 0.
/// @throws std::logic_error if T < 0 or confidence ∉ (0, 1).
std::optional<Interval> GarwoodInterval(const Rate& rate, double confidence = 0.95);

/// One-sided upper confidence bound of the rate. @returns std::nullopt when T = 0.
std::optional<double> RateUpperBound(const Rate& rate, double confidence = 0.95);

}  // namespace shc::stats
