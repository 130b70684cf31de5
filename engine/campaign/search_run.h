#pragma once
/// @file
/// `shc campaign search` flown (docs/adaptive.md §2): the worst case per stratum (OptimiseDerivativeFree
/// over the spec's search coordinates, the objective a record field averaged over k seeds) and the
/// boundary λ*(onset) per stratum, arm and onset (BisectBoundary per seed, the k seeds giving a band).
///
/// Determinism: the optimiser calls the objective sequentially in its own order; inside one call
/// the k seeds × arms flights run on a TBB arena of `threads` workers into slots indexed by
/// (seed, arm), and the boundary's bisections run in parallel into slots indexed by (stratum, arm,
/// onset, seed). Every flight is a pure function of its SearchPoint and arm, so the results are
/// bit-identical for any thread count.
///
/// Every flight flown is kept (SearchFlight) with its origin: the stratum, the iteration (the
/// objective call, or the bisection step) and the point, so the caller can list and replay it.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/campaign/search.h"
#include "engine/campaign/search_flights.h"
#include "engine/campaign/spec.h"

namespace shc::campaign {

/// One flight a search flew.
struct SearchFlight {
  int actuator = 0;
  int iteration = 0;        ///< objective call (worst case) or bisection step (boundary)
  SearchPoint point;
  std::string arm;
  FlightRecord record;
};

struct WorstCaseResult {
  int actuator = 0;
  std::vector<std::string> coordinates;
  OptimumResult optimum;    ///< x in the order of `coordinates`
  SearchPoint worst;        ///< the best point found, seed index 0
  std::vector<SearchFlight> flights;
};

struct BoundaryResult {
  int actuator = 0;
  std::string arm;
  double onset_s = 0.0;
  std::vector<BisectionResult> per_seed;  ///< one bisection per seed j < k
  std::vector<std::uint64_t> seeds;
  std::vector<SearchFlight> flights;
};

/// What a search point gives in an arm: a flight (FlySearchFlight) or, in tests, an analytic
/// stand-in. Called concurrently; must be a pure function of its arguments.
using SearchFlightFunction = std::function<FlightRecord(const SearchPoint& point, const std::string& arm)>;

/// The record of `point` flown in `arm`, exactly as `shc fly --flight 0 --fault ... --seed` flies
/// it. `campaign`, `design` and `context` must outlive the function; `arm` is one of the spec's arms.
SearchFlightFunction FlySearchFlight(const Campaign& campaign, const Design& design, const FlightContext& context);

/// Runs searches: construct once per spec, share between threads.
class SearchRunner {
 public:
  /// `threads` ≥ 1 workers (0: TBB's default). The campaign must outlive the runner.
  SearchRunner(const Campaign& campaign, SearchFlightFunction fly, int threads);

  /// fly(point, arm).
  FlightRecord Fly(const SearchPoint& point, const std::string& arm) const { return fly_(point, arm); }

  /// The worst case of stratum `actuator` under spec.adaptive.search (mode worst_case).
  WorstCaseResult WorstCase(int actuator) const;

  /// The boundaries of every stratum × arm × onset of spec.adaptive.search (mode boundary).
  std::vector<BoundaryResult> Boundaries() const;

  /// The seed of seed index j: FlightSeed(campaign seed, j).
  std::uint64_t Seed(std::int64_t j) const;

 private:
  const Campaign& campaign_;
  SearchFlightFunction fly_;
  int threads_;
};

}  // namespace shc::campaign
