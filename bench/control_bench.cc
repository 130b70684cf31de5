// Benchmarks of the anti-windup synthesis and ISBP on the X-Cell 60 hover model.
//   BM_Theorem2Helicopter   one Theorem 2 solve (18 states, 5 inputs) incl. the 1e5-point check
//   BM_Theorem3Helicopter   one Theorem 3 solve with a binding 1 m clearance
//   BM_IsbpChapterCold      ISBP of the seed §7.2 scene with an empty controller library
//   BM_IsbpChapterWarm      the same with the library already holding the design

#include <benchmark/benchmark.h>

#include "engine/control/controller_library.h"
#include "engine/control/helicopter_synthesis.h"
#include "engine/planning/isbp.h"

namespace {

using shc::Vector3d;

const shc::control::HelicopterDesignBasis& Basis() {
  static const shc::control::HelicopterDesignBasis basis =
      shc::control::MakeHoverDesignBasis(shc::model::HeliParameters{});
  return basis;
}

const shc::planning::Polyline& ChapterPath() {
  static const shc::planning::Polyline path(
      {Vector3d(0, 0, 0), Vector3d(8, 8, 13), Vector3d(20, 20, 20)});
  return path;
}

const std::vector<shc::planning::SphereObstacle> kObstacles{{Vector3d(10, 10, 10), 1.0}};

void BM_Theorem2Helicopter(benchmark::State& state) {
  for (auto _ : state) {
    const auto s = shc::control::SynthesizeHelicopter(Basis(), {});
    benchmark::DoNotOptimize(s.result.eta);
    state.counters["csdp_code"] = s.result.solver_code;
    state.counters["eta"] = s.result.eta;
  }
}
BENCHMARK(BM_Theorem2Helicopter)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Theorem3Helicopter(benchmark::State& state) {
  shc::control::HelicopterSynthesisRequest request;
  request.obstacle_clearance_m = 1.0;
  for (auto _ : state) {
    const auto s = shc::control::SynthesizeHelicopter(Basis(), request);
    benchmark::DoNotOptimize(s.result.lambda);
    state.counters["csdp_code"] = s.result.solver_code;
  }
}
BENCHMARK(BM_Theorem3Helicopter)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_IsbpChapterCold(benchmark::State& state) {
  for (auto _ : state) {
    shc::control::ControllerLibrary library(Basis());
    const auto plan = shc::planning::PlanIsbp(ChapterPath(), kObstacles, library, {});
    state.counters["references"] = static_cast<double>(plan.references.size());
    state.counters["solves"] = library.num_solves();
  }
}
BENCHMARK(BM_IsbpChapterCold)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_IsbpChapterWarm(benchmark::State& state) {
  shc::control::ControllerLibrary library(Basis());
  shc::planning::PlanIsbp(ChapterPath(), kObstacles, library, {});  // warm up
  for (auto _ : state) {
    const auto plan = shc::planning::PlanIsbp(ChapterPath(), kObstacles, library, {});
    benchmark::DoNotOptimize(plan.references.size());
    state.counters["references"] = static_cast<double>(plan.references.size());
  }
  state.counters["solves"] = library.num_solves();
}
BENCHMARK(BM_IsbpChapterWarm)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
