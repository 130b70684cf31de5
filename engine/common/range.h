#pragma once
/// @file
/// The one range type of the project: the rule a numeric input value must satisfy, and its text in
/// diagnostics. Model parameters (model/parameters.h), model files, LNN training specs and campaign
/// specs (their field lists) all state their bounds with it, and io::StrictTomlReader checks them.
///
/// A Range is closed above and closed or open below: v ∈ [min, max] or v ∈ (min, max], v finite.
/// An infinite bound is no bound (Range{}, Range::Any(), Positive(), NonNegative()).
/// Thread-safety: values and pure functions.

#include <cmath>
#include <limits>
#include <string>

namespace shc {

/// Rule a numeric field must satisfy; checked by the loader, reported with the key.
struct Range {
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double min = -kInfinity;
  double max = kInfinity;
  bool min_open = false;  ///< true: value must be > min (else >= min)
  /// false for a model field added after model hashes were published: it defaults to 0, may be
  /// absent from a model file, and is left out of the canonical text (model hash) while it is 0,
  /// so existing models keep their hash and their trained LNN weights.
  bool required = true;
  static constexpr Range Positive() { return {0.0, kInfinity, true}; }
  static constexpr Range NonNegative() { return {0.0, kInfinity, false}; }
  static constexpr Range Closed(double lo, double hi) { return {lo, hi, false}; }
  static constexpr Range Any() { return {-kInfinity, kInfinity, false}; }
  static constexpr Range Optional(double lo, double hi) { return {lo, hi, false, false}; }

  bool has_min() const { return std::isfinite(min); }
  bool has_max() const { return std::isfinite(max); }
  /// Bounded on at least one side.
  bool bounded() const { return has_min() || has_max(); }
};

/// True if `value` satisfies `range`: finite, above min (strictly when min_open) and <= max.
bool InRange(const Range& range, double value);

/// The rule as a phrase after "must be": "in [a, b]", "in (a, b]", "> a", ">= a", "<= b" or "finite".
std::string DescribeRange(const Range& range);

/// Shortest text that reads back to the same double (std::to_chars): 0.1, 1e-16, 3600.
std::string FormatNumber(double value);

}  // namespace shc
