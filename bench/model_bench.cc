// Plant benchmarks: one control period (4 RK4 steps), one derivative evaluation, trim and
// linearisation. Run: build/bench/shc_model_bench  (see docs/PERFORMANCE.md).

#include <benchmark/benchmark.h>

#include "engine/model/airframe.h"
#include "engine/model/linearize.h"
#include "engine/model/plant.h"
#include "engine/model/trim.h"

namespace shc::model {
namespace {

void BM_PlantStep(benchmark::State& state) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 0.0);
  Plant plant(p, t.state, t.servos);
  ServoVector command = t.servos;
  int k = 0;
  for (auto _ : state) {
    command(0) = t.servos(0) + 0.01 * ((k++ & 63) < 32 ? 1 : -1);
    plant.Step(command);
    benchmark::DoNotOptimize(plant.state());
  }
  state.counters["periods/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["sim_s/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * p.integration.control_period_s,
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStep);

void BM_AirframeDerivative(benchmark::State& state) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 5.0);
  for (auto _ : state) benchmark::DoNotOptimize(AirframeDerivative(p, t.state, t.controls));
}
BENCHMARK(BM_AirframeDerivative);

void BM_TrimHover(benchmark::State& state) {
  const HeliParameters p;
  for (auto _ : state) benchmark::DoNotOptimize(Trim(p, 0.0));
}
BENCHMARK(BM_TrimHover)->Unit(benchmark::kMillisecond);

void BM_LinearizeAndReduce(benchmark::State& state) {
  const HeliParameters p;
  const TrimResult t = Trim(p, 0.0);
  for (auto _ : state) benchmark::DoNotOptimize(ReduceToDesign(LinearizeFull(p, t), 0.02));
}
BENCHMARK(BM_LinearizeAndReduce)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace shc::model

BENCHMARK_MAIN();
