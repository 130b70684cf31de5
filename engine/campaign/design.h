#pragma once
/// @file
/// Sampling designs: where each flight's design coordinates u ∈ (0, 1) come from. A flight's point
/// is a pure function of (design, campaign seed, flight index, N, dims), independent of thread
/// count, shard split and completion order.
///
/// Continuous coordinates (one per Uniform/Normal/TruncatedNormal dispersion, most important first):
/// - kMonteCarlo: u_d = d-th Uniform() of RandomStream(seed, flight, StreamId("design")).
/// - kLatinHypercube (McKay, Beckman & Conover 1979): u_d = (π_d(i) + ξ_{i,d}) / N, with π_d a
///   uniformly random permutation of {0, …, N−1} per dimension (Fisher–Yates driven by
///   RandomStream(seed, d, StreamId("design.lhs"))) and the jitter ξ_{i,d} the d-th Uniform() of
///   RandomStream(seed, i, StreamId("design.lhs.jitter")). The permutations are precomputed once per
///   campaign (4 bytes × N per dimension); after that any flight's point is O(dims).
/// - kSobol (Joe & Kuo 2008 direction numbers, Boost.Random): point i of the unscrambled sequence,
///   counting the origin as point 0 so that the first 2^m flights form a (t, m, s)-net (Owen,
///   "On dropping the first Sobol' point", 2022), reached in O(64·dims) by Gray-code seeking; then
///   a Cranley–Patterson rotation u = (x + s_d) mod 1 done exactly in 64-bit integer arithmetic, the
///   shift s_d the d-th Bits() of RandomStream(seed, 0, StreamId("design.sobol.shift")). At most
///   kMaxSobolDimensions dimensions. Independent replicates (RQMC error bars) = different seeds.
///
/// Stratified coordinates (one per discrete Choice: actuator, fault kind, fault-free share, …) are
/// never QMC coordinates. Under every design they use systematic sampling over a seeded
/// permutation of the flights: u_{i,f} = (σ_f(i) + o_f) / N, with σ_f a random permutation and
/// o_f ∈ (0, 1) one offset per factor, both from RandomStream(seed, f, StreamId("design.strata")).
/// The N values {(j + o_f)/N} are then an evenly spaced grid, so a Choice with probabilities p_c
/// receives ⌊N p_c⌋ or ⌈N p_c⌉ flights: the counts match N·p_c to within 1 per category, exactly
/// and not just in expectation. The permutation σ_f decorrelates factors from each other and from
/// the flight index (so `--limit` prefixes stay mixed). Balance holds per factor; for balance over
/// a cross product (actuator × kind) use one Choice over the product.
///
/// Large campaigns (N > kMaxShuffledFlights): every permutation above (π_d and σ_f) is instead
/// Kensler's hashed permutation ("Correlated Multi-Jittered Sampling", Pixar Technical Memo 13-01,
/// 2013, §3 `permute`): a bijection of {0, …, N−1} built from invertible 32-bit mixing steps on the
/// next power of two with cycle walking, keyed by the top 32 bits of the next Bits() of the same
/// stream. It is evaluated per flight in O(1) expected time and memory, so the memory and time
/// spent on the design are bounded by the flights flown (`--limit 1` of 2³¹ flights costs nothing),
/// while the exact stratification of LHS and of the Choice grid still holds (it only needs a
/// bijection). Campaigns of up to kMaxShuffledFlights flights keep the Fisher–Yates tables (at most
/// 4 MiB per coordinate, milliseconds to build), so their points are unchanged.
///
/// All coordinates are clamped into [2⁻⁵⁴, 1 − 2⁻⁵³] so that they lie strictly inside (0, 1).
///
/// Thread-safety: a constructed Design is immutable; PointFor() is const and may be called from
/// any number of threads.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/common/names.h"
#include "engine/common/result.h"

namespace shc::campaign {

/// The designs a campaign spec can name ("mc", "lhs", "sobol").
enum class DesignKind { kMonteCarlo, kLatinHypercube, kSobol };
/// The designs' names (common/names.h), as a spec writes them.
inline constexpr std::array<NamedValue<DesignKind>, 3> kDesignKindNames{{
    {DesignKind::kMonteCarlo, "mc"},
    {DesignKind::kLatinHypercube, "lhs"},
    {DesignKind::kSobol, "sobol"},
}};

const char* ToString(DesignKind kind);
std::optional<DesignKind> ParseDesignKind(std::string_view name);

/// Above this many flights permutations are hashed (Kensler), not precomputed tables.
inline constexpr std::uint64_t kMaxShuffledFlights = std::uint64_t{1} << 20;

/// Boost's default Sobol table (Joe–Kuo, polynomials < 2¹⁶) supports this many dimensions.
inline constexpr int kMaxSobolDimensions = 3667;

/// How many coordinates of each kind a flight needs.
struct DesignDims {
  int continuous = 0;  ///< One per continuous dispersion, in order of importance.
  int stratified = 0;  ///< One per discrete Choice.
};

/// The coordinates of one flight, each in (0, 1).
struct FlightPoint {
  std::vector<double> continuous;  ///< Size DesignDims::continuous.
  std::vector<double> stratified;  ///< Size DesignDims::stratified.
};

/// Every broken rule of a design request (N ≥ 1, N < 2³² for lhs and for stratified factors,
/// dims ≥ 0, Sobol dims ≤ kMaxSobolDimensions); empty when valid. Keys are "design.*".
std::vector<Diagnostic> ValidateDesign(DesignKind kind, std::uint64_t num_flights,
                                       DesignDims dims);

/// A campaign's design with its per-campaign precomputation (LHS and strata permutations, Sobol
/// shifts). Construct once, share between threads.
class Design {
 public:
  /// @throws std::logic_error if ValidateDesign() reports anything (validate the spec first).
  Design(DesignKind kind, std::uint64_t seed, std::uint64_t num_flights, DesignDims dims);

  /// The coordinates of flight `flight_index` ∈ [0, N). @throws std::logic_error if out of range.
  FlightPoint PointFor(std::uint64_t flight_index) const;

  DesignKind kind() const { return kind_; }
  std::uint64_t seed() const { return seed_; }
  std::uint64_t num_flights() const { return num_flights_; }
  DesignDims dims() const { return dims_; }

 private:
  std::vector<double> ContinuousFor(std::uint64_t flight_index) const;

  DesignKind kind_;
  std::uint64_t seed_;
  std::uint64_t num_flights_;
  DesignDims dims_;
  /// A permutation of {0, …, N−1}: a Fisher–Yates table, or (N > kMaxShuffledFlights) a hash key.
  struct Permutation {
    std::vector<std::uint32_t> table;
    std::uint32_t key = 0;
    std::uint64_t operator()(std::uint64_t i, std::uint64_t n) const;
  };
  std::vector<Permutation> lhs_permutation_;     // [dimension]: flight → stratum
  std::vector<Permutation> strata_permutation_;  // [factor]: flight → grid slot
  std::vector<double> strata_offset_;                           // [factor]
  std::vector<std::uint64_t> sobol_shift_;                      // [dimension], units of 2⁻⁶⁴
};

/// One-shot form: Design(kind, seed, N, dims).PointFor(flight_index). Costs the design's O(N)
/// precomputation per call for lhs and stratified factors; loops over flights should build one
/// Design instead. Same bits as the Design member.
FlightPoint PointFor(DesignKind kind, std::uint64_t seed, std::uint64_t flight_index,
                     std::uint64_t num_flights, DesignDims dims);

}  // namespace shc::campaign
