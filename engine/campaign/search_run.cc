#include "engine/campaign/search_run.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "engine/campaign/runner.h"
#include "engine/campaign/stopping.h"
#include "engine/common/check.h"

namespace shc::campaign {
namespace {

// The mean of `values`, NaN if any is NaN (a field not measured in one seed is not measured).
double Average(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

}  // namespace

SearchFlightFunction FlySearchFlight(const Campaign& campaign, const Design& design, const FlightContext& context) {
  return [&campaign, &design, &context](const SearchPoint& point, const std::string& arm) {
    const FlightSpec flight = SearchFlightSpec(campaign.spec, design, point);
    const auto it = std::find_if(campaign.spec.arms.begin(), campaign.spec.arms.end(),
                                 [&arm](const ArmDefinition& a) { return a.name == arm; });
    SHC_CHECK(it != campaign.spec.arms.end()) << "arm " << arm << " is not one of the spec's arms";
    return FlySpec(context, flight, AppliedParametersJson(flight), *it).record;
  };
}

SearchRunner::SearchRunner(const Campaign& campaign, SearchFlightFunction fly, int threads)
    : campaign_(campaign), fly_(std::move(fly)),
      threads_(threads > 0 ? threads : tbb::this_task_arena::max_concurrency()) {}

std::uint64_t SearchRunner::Seed(std::int64_t j) const { return FlightSeed(campaign_.spec.seed, j); }

WorstCaseResult SearchRunner::WorstCase(int actuator) const {
  const SearchSpec& s = campaign_.spec.adaptive.search;
  SHC_CHECK(s.present && s.mode == SearchMode::kWorstCase) << "the spec has no worst-case [search]";
  WorstCaseResult result;
  result.actuator = actuator;
  result.coordinates = s.coordinates;
  SearchBox box;
  for (const std::string& key : s.coordinates) {
    const auto support = SearchSupport(CoordinateDispersion(campaign_.spec, key));
    SHC_CHECK(support.has_value()) << key << " is not dispersed (validated by the spec)";
    box.lower.push_back(support->first);
    box.upper.push_back(support->second);
  }
  std::vector<std::string> arms{s.arm};
  if (!s.versus.empty()) arms.push_back(s.versus);
  const std::size_t seeds = static_cast<std::size_t>(s.seeds);
  tbb::task_arena arena(threads_);
  int iteration = 0;
  auto objective = [&](const std::vector<double>& x) {
    SearchPoint point = NominalPoint(campaign_.spec, actuator);
    for (std::size_t i = 0; i < x.size(); ++i) SetCoordinate(s.coordinates[i], x[i], &point);
    std::vector<SearchFlight> flown(seeds * arms.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, flown.size(), [&](std::size_t slot) {
        SearchFlight& f = flown[slot];
        f.actuator = actuator;
        f.iteration = iteration;
        f.point = point;
        f.point.seed = Seed(static_cast<std::int64_t>(slot / arms.size()));
        f.arm = arms[slot % arms.size()];
        f.record = Fly(f.point, f.arm);
      });
    });
    std::vector<std::vector<double>> values(arms.size());
    for (std::size_t slot = 0; slot < flown.size(); ++slot) {
      values[slot % arms.size()].push_back(RecordFieldValue(flown[slot].record, s.objective));
    }
    result.flights.insert(result.flights.end(), flown.begin(), flown.end());
    ++iteration;
    return arms.size() == 1 ? Average(values[0]) : Average(values[0]) - Average(values[1]);
  };
  OptimizerOptions options;
  options.evaluations = static_cast<int>(s.evaluations);
  options.global_share = s.global_share;
  options.x_tolerance = s.x_tolerance;
  options.maximise = s.maximise;
  result.optimum = OptimiseDerivativeFree(objective, box, options);
  result.worst = NominalPoint(campaign_.spec, actuator);
  for (std::size_t i = 0; i < result.optimum.x.size(); ++i) {
    SetCoordinate(s.coordinates[i], result.optimum.x[i], &result.worst);
  }
  return result;
}

std::vector<BoundaryResult> SearchRunner::Boundaries() const {
  const SearchSpec& s = campaign_.spec.adaptive.search;
  SHC_CHECK(s.present && s.mode == SearchMode::kBoundary) << "the spec has no boundary [search]";
  const auto support = SearchSupport(campaign_.spec.fault.lambda);
  SHC_CHECK(support.has_value()) << "fault.lambda is not dispersed (validated by the spec)";
  std::vector<BoundaryResult> results;
  for (int actuator : s.actuators) {
    for (const std::string& arm : s.arms) {
      for (double onset : s.onsets_s) {
        BoundaryResult r;
        r.actuator = actuator;
        r.arm = arm;
        r.onset_s = onset;
        r.per_seed.resize(static_cast<std::size_t>(s.seeds));
        for (std::int64_t j = 0; j < s.seeds; ++j) r.seeds.push_back(Seed(j));
        results.push_back(r);
      }
    }
  }
  const std::size_t seeds = static_cast<std::size_t>(s.seeds);
  std::vector<std::vector<SearchFlight>> flown(results.size() * seeds);
  tbb::task_arena arena(threads_);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, flown.size(), [&](std::size_t slot) {
      BoundaryResult& r = results[slot / seeds];
      const std::size_t j = slot % seeds;
      SearchPoint point = NominalPoint(campaign_.spec, r.actuator);
      point.onset_s = r.onset_s;
      point.seed = r.seeds[j];
      int step = 0;
      auto survives = [&](double lambda) {
        SearchFlight f{r.actuator, step++, point, r.arm, {}};
        f.point.lambda = lambda;
        f.record = Fly(f.point, r.arm);
        flown[slot].push_back(f);
        return Survived(f.record);
      };
      r.per_seed[j] = BisectBoundary(survives, support->first, support->second, s.lambda_tolerance);
    });
  });
  for (std::size_t slot = 0; slot < flown.size(); ++slot) {
    std::vector<SearchFlight>& into = results[slot / seeds].flights;
    into.insert(into.end(), flown[slot].begin(), flown[slot].end());
  }
  return results;
}

}  // namespace shc::campaign
