#pragma once
/// @file
/// Dispersions: variant-valued campaign parameters (in the spirit of Drake's
/// common/schema/stochastic.h). Each alternative is sampled by its inverse CDF from one uniform
/// u ∈ (0, 1), so the same code serves Monte Carlo, Latin-hypercube and Sobol coordinates (the
/// design decides where u comes from, engine/campaign/design.h); the nominal flight uses Mean().
///
/// Coordinates: Constant consumes none; Uniform, Normal and TruncatedNormal consume one continuous
/// coordinate; Choice consumes one *stratified* coordinate (discrete factors are stratified, never
/// QMC coordinates, docs/metrics.md §3).
///
/// Validation (error channel 2): Validate() lists every broken rule as a shc::Diagnostic naming
/// "<key>.<field>". Sample() and Mean() assume a valid dispersion.
///
/// Thread-safety: all types are plain values; every function is const and reentrant.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/common/result.h"

namespace shc::campaign {

/// Always `value`.
struct Constant {
  double value = 0.0;
  double Sample(double u) const;
  double Mean() const { return value; }
};

/// Uniform on [min, max): x = min + u (max − min). Requires min < max, both finite.
struct Uniform {
  double min = 0.0;
  double max = 1.0;
  double Sample(double u) const;
  double Mean() const { return 0.5 * (min + max); }
};

/// Normal N(mean, sd²): x = mean + sd Φ⁻¹(u). Requires sd > 0, both finite.
struct Normal {
  double mean = 0.0;
  double sd = 1.0;
  double Sample(double u) const;
  double Mean() const { return mean; }
};

/// Normal N(mean, sd²) conditioned on [min, max] (finite bounds). With α = (min − mean)/sd,
/// β = (max − mean)/sd and Z = Φ(β) − Φ(α):
///   x = mean + sd Φ⁻¹(Φ(α) + u Z),   E[x] = mean + sd (φ(α) − φ(β)) / Z.
/// When [α, β] lies in the upper tail the complementary CDF is used instead (x = mean −
/// sd Φ⁻¹(Q(α) − u (Q(α) − Q(β))), Q = 1 − Φ), so far-tail truncations keep full precision.
/// Requires sd > 0, min < max and Z ≥ kMinTruncatedMass.
struct TruncatedNormal {
  double mean = 0.0;
  double sd = 1.0;
  double min = -1.0;
  double max = 1.0;
  double Sample(double u) const;
  double Mean() const;
  /// Z, the parent normal's probability of [min, max].
  double Mass() const;
};

/// A truncation interval holding less than this share of the parent normal is rejected: such a
/// spec almost always mixes up units or the sd (e.g. mean 0.5, sd 0.01, bounds [0.9, 1]).
inline constexpr double kMinTruncatedMass = 1e-6;

/// One value of a discrete choice: a number (e.g. a bias) or a name (e.g. "collective").
using ChoiceValue = std::variant<double, std::string>;

/// Discrete choice among `values` with relative `weights` (empty weights = equal weights).
/// Inverse CDF: the first index i with u · W < w₀ + … + wᵢ, W = Σ w. Requires at least one
/// value, all values of one type, weights finite, ≥ 0, as many as values and W > 0.
struct Choice {
  std::vector<ChoiceValue> values;
  std::vector<double> weights;

  /// Index of the value selected by u.
  std::size_t SampleIndex(double u) const;
  const ChoiceValue& Sample(double u) const { return values[SampleIndex(u)]; }
  /// Normalised probability of value i.
  double Probability(std::size_t i) const;
  /// Σ pᵢ xᵢ for numeric values; std::nullopt for named values.
  std::optional<double> Mean() const;
  /// The most probable value (the first on ties): the nominal flight's choice.
  const ChoiceValue& Mode() const;
};

/// A dispersed parameter.
using Dispersion = std::variant<Constant, Uniform, Normal, TruncatedNormal, Choice>;

/// Which design coordinate a dispersion consumes.
enum class Coordinate { kNone, kContinuous, kStratified };
Coordinate CoordinateOf(const Dispersion& dispersion);

/// Sample from u ∈ (0, 1): a number, or the chosen value for a Choice.
/// @throws std::logic_error if u ∉ (0, 1).
ChoiceValue Sample(const Dispersion& dispersion, double u);

/// Sample of a numeric dispersion. @throws std::logic_error for a Choice of names or u ∉ (0, 1).
double SampleNumber(const Dispersion& dispersion, double u);

/// The mean; std::nullopt for a Choice of names.
std::optional<double> Mean(const Dispersion& dispersion);

/// The nominal value: Mean() for continuous dispersions, Mode() for a Choice.
ChoiceValue Nominal(const Dispersion& dispersion);

/// Every broken rule of `dispersion`, with keys "<key>.<field>"; empty when valid.
std::vector<Diagnostic> Validate(const Dispersion& dispersion, std::string_view key);

/// Canonical text, e.g. "truncated_normal(mean=0.5, sd=0.2, min=0, max=1)", stored beside the
/// results so a database says how its parameters were drawn. Numbers round-trip exactly.
std::string ToString(const Dispersion& dispersion);

}  // namespace shc::campaign
