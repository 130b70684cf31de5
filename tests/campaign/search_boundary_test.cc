// The boundary search on real flights (docs/adaptive.md §2): hover, left servo, onset 10 s, arm
// no_ftc. The bisection's λ* against a brute-force grid of single flights at Δλ = 0.005 with the
// same seed, over the whole λ support [0, 1].

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "engine/campaign/search_run.h"
#include "engine/campaign/stopping.h"

namespace shc::campaign {
namespace {

constexpr double kGridStep = 0.005;

TEST(BoundarySearch, BisectionAgreesWithABruteForceGridInHover) {
  std::string text = "[campaign]\nname = \"b\"\nseed = 11\nflights = 10\narms = [\"no_ftc\"]\nduration_s = 20.0\n"
                     "model = \"" + std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml\"\n"
                     "[scene]\npath = [[0.0, 0.0, 0.0]]\n[fault]\nactuator = \"left\"\n"
                     "time_s = { dist = \"uniform\", min = 2.0, max = 15.0 }\n"
                     "lambda = { dist = \"uniform\", min = 0.0, max = 1.0 }\n"
                     "[search]\nmode = \"boundary\"\nonsets_s = [10.0]\nlambda_tolerance = 0.005\n";
  Result<Campaign> loaded = LoadCampaignFromText(text, "b.toml", "");
  ASSERT_TRUE(loaded.ok()) << FormatDiagnostics(loaded.errors());
  const Campaign& c = loaded.value();
  const FlightContext context = MakeFlightContext(c.params, c.lnn);
  ASSERT_TRUE(context.trim.converged);
  const Design design = MakeDesign(c.spec);
  const SearchRunner runner(c, FlySearchFlight(c, design, context), 2);
  const std::vector<BoundaryResult> boundaries = runner.Boundaries();
  ASSERT_EQ(boundaries.size(), 1u);
  const BisectionResult& bisection = boundaries[0].per_seed[0];
  ASSERT_TRUE(bisection.bracketed);

  // The grid: the boundary is the lowest grid λ from which every higher grid λ survives; the
  // transition lies in (λ_g − Δλ, λ_g], whose midpoint is compared.
  SearchPoint point = NominalPoint(c.spec, 0);
  point.onset_s = 10.0;
  point.seed = runner.Seed(0);
  const int steps = static_cast<int>(std::lround(1.0 / kGridStep));
  int lowest_survivor = steps + 1, transitions = 0;
  bool previous = false;
  for (int i = steps; i >= 0; --i) {
    point.lambda = i * kGridStep;
    const bool survived = Survived(runner.Fly(point, "no_ftc"));
    if (i < steps && survived != previous) ++transitions;
    previous = survived;
    if (survived && lowest_survivor == i + 1) lowest_survivor = i;
  }
  const double grid = (lowest_survivor - 0.5) * kGridStep;
  std::printf("hover, left, onset 10 s, no_ftc, seed %llu: bisection lambda* = %.6f (bracket [%.6f, %.6f], %zu flights); "
              "grid (step %.3f, %d flights): survives from %.3f, boundary %.4f; %d survival changes on the grid\n",
              static_cast<unsigned long long>(point.seed), bisection.boundary, bisection.low, bisection.high,
              bisection.evaluations.size(), kGridStep, steps + 1, lowest_survivor * kGridStep, grid, transitions);
  EXPECT_NEAR(bisection.boundary, grid, 0.005);
}

}  // namespace
}  // namespace shc::campaign
