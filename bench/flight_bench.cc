// One 60-s SHC flight (seed §7.1 scene: hover, left servo λ = 0.6 at 20 s, arm shc, LMI
// controller library + ISBP), with the controller library cold (new library: the healthy and the
// post-fault designs are solved in the flight) and warm (designs cached). See docs/PERFORMANCE.md.

#include <memory>

#include <benchmark/benchmark.h>

#include "engine/control/controller_library.h"
#include "engine/control/helicopter_synthesis.h"
#include "engine/fdd/lnn.h"
#include "engine/shc/flight.h"

namespace shc {
namespace {

FlightSpec PaperSevenOne(const FlightContext& context) {
  FlightSpec s;
  s.fdd = fdd::DefaultDiagnoserOptions(context.params);
  s.duration_s = 60.0;
  s.fault.actuator = 0;
  s.fault.kind = model::FaultKind::kAbrupt;
  s.fault.effectiveness = 0.6;
  s.fault.onset_s = 20.0;
  return s;
}

// Trained-weight-like identification is not needed for the cost: the default weights exercise the
// same code paths (λ̂ differs, so the post-fault bucket differs).
void BM_ShcFlightColdLibrary(benchmark::State& state) {
  const model::HeliParameters params;
  FlightContext context = MakeFlightContext(params, fdd::LnnWeights{});
  const control::HelicopterDesignBasis basis = control::MakeHoverDesignBasis(params);
  const FlightSpec spec = PaperSevenOne(context);
  for (auto _ : state) {
    UseControllerLibrary(&context, std::make_shared<control::ControllerLibrary>(basis));
    benchmark::DoNotOptimize(Fly(context, spec, Arm::kShc));
  }
}
BENCHMARK(BM_ShcFlightColdLibrary)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ShcFlightWarmLibrary(benchmark::State& state) {
  const model::HeliParameters params;
  FlightContext context = MakeFlightContext(params, fdd::LnnWeights{});
  UseControllerLibrary(&context, std::make_shared<control::ControllerLibrary>(control::MakeHoverDesignBasis(params)));
  const FlightSpec spec = PaperSevenOne(context);
  Fly(context, spec, Arm::kShc);  // warm the library
  for (auto _ : state) benchmark::DoNotOptimize(Fly(context, spec, Arm::kShc));
}
BENCHMARK(BM_ShcFlightWarmLibrary)->Unit(benchmark::kMillisecond)->Iterations(5);

// The same flight in a world (docs/world.md): 5 m/s from the north-east, moderate Dryden
// turbulence, a dispersed mass and c.g. and sensor biases: the per-flight trim in the world, the
// filter step and the wind each period. Compare with BM_ShcFlightWarmLibrary (issue 11: <= 1.1x).
FlightSpec InAWorld(FlightSpec s) {
  s.world.wind_speed_m_s = 5.0;
  s.world.wind_from_deg = 45.0;
  s.world.dryden = true;
  s.world.w20_m_s = 15.4;
  s.world.plant = {{"body.mass_kg", 8.5}, {"body.cg_offset_x_m", 0.01}};
  s.world.sensor_bias[0] = Vector3d(0.1, -0.1, 0.0);
  return s;
}

void BM_ShcFlightWarmLibraryWorld(benchmark::State& state) {
  const model::HeliParameters params;
  FlightContext context = MakeFlightContext(params, fdd::LnnWeights{});
  UseControllerLibrary(&context, std::make_shared<control::ControllerLibrary>(control::MakeHoverDesignBasis(params)));
  const FlightSpec spec = InAWorld(PaperSevenOne(context));
  Fly(context, spec, Arm::kShc);  // warm the library with this flight's designs
  for (auto _ : state) benchmark::DoNotOptimize(Fly(context, spec, Arm::kShc));
}
BENCHMARK(BM_ShcFlightWarmLibraryWorld)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_LqrFlight(benchmark::State& state) {
  const model::HeliParameters params;
  const FlightContext context = MakeFlightContext(params, fdd::LnnWeights{});
  const FlightSpec spec = PaperSevenOne(context);
  for (auto _ : state) benchmark::DoNotOptimize(Fly(context, spec, Arm::kShc));
}
BENCHMARK(BM_LqrFlight)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_LqrFlightWorld(benchmark::State& state) {
  const model::HeliParameters params;
  const FlightContext context = MakeFlightContext(params, fdd::LnnWeights{});
  const FlightSpec spec = InAWorld(PaperSevenOne(context));
  for (auto _ : state) benchmark::DoNotOptimize(Fly(context, spec, Arm::kShc));
}
BENCHMARK(BM_LqrFlightWorld)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
}  // namespace shc

BENCHMARK_MAIN();
