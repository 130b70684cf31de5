// FDD benchmarks: one EKF step (predict with autodiff Jacobians + Joseph update), one step of the
// joint state-health EKF (18 states, docs/fdd.md §10) and of its diagnoser (filter + band rule),
// one isolation bank step (four modules), and the whole FDD per simulated second (50 diagnoser
// steps). Figures
// go to docs/PERFORMANCE.md. The LQR here is a fixed gain of zero: the FDD cost does not depend
// on it, and the plant/sensor cost is excluded from the diagnoser figures.

#include <benchmark/benchmark.h>

#include "engine/common/random.h"
#include "engine/fdd/diagnoser.h"
#include "engine/fdd/ekf.h"
#include "engine/fdd/isolation.h"
#include "engine/fdd/joint_diagnoser.h"
#include "engine/model/plant.h"
#include "engine/model/sensors.h"
#include "engine/model/trim.h"

namespace {

using namespace shc;

struct Fixture {
  model::HeliParameters params;
  model::TrimResult trim = model::Trim(params, 0.0);
  fdd::SimplifiedModel model{params, trim};
};

const Fixture& Get() {
  static const Fixture f;
  return f;
}

void BM_EkfStep(benchmark::State& state) {
  const Fixture& f = Get();
  fdd::Ekf ekf(f.model, fdd::DefaultEkfOptions(f.params));
  const fdd::MeasurementVector y = f.model.trim_state().head<fdd::kMeasurements>();
  for (auto _ : state) {
    ekf.Predict(f.model.trim_input());
    benchmark::DoNotOptimize(ekf.Update(y));
  }
}
BENCHMARK(BM_EkfStep);

void BM_JointEkfStep(benchmark::State& state) {
  const Fixture& f = Get();
  fdd::JointEkf filter(f.model, fdd::DefaultJointEkfOptions(f.params));
  const fdd::MeasurementVector y = f.model.trim_state().head<fdd::kMeasurements>();
  for (auto _ : state) benchmark::DoNotOptimize(filter.Step(f.model.trim_input(), y));
}
BENCHMARK(BM_JointEkfStep);

void BM_JointDiagnoserStep(benchmark::State& state) {
  const Fixture& f = Get();
  fdd::JointDiagnoser diagnoser(f.model, fdd::DefaultJointDiagnoserOptions(f.params));
  const fdd::MeasurementVector y = f.model.trim_state().head<fdd::kMeasurements>();
  double t = 0.0;
  for (auto _ : state) {
    t += 0.02;
    benchmark::DoNotOptimize(diagnoser.Step(t, f.model.trim_input(), y));
  }
}
BENCHMARK(BM_JointDiagnoserStep);

void BM_IsolationBankStep(benchmark::State& state) {
  const Fixture& f = Get();
  fdd::IsolationBank bank(f.model, fdd::LnnWeights{}, fdd::IsolationOptions{});
  const auto lin = f.model.StepWithJacobians(f.model.trim_state(), f.model.trim_input());
  fdd::State residual = fdd::State::Constant(1e-4);
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bank.Step(t, f.model.trim_state(), f.model.trim_input(), lin.next, residual,
                                       lin.G, fdd::State::Ones(), true));
    t += 0.02;
  }
}
BENCHMARK(BM_IsolationBankStep);

void BM_FddPerSimulatedSecond(benchmark::State& state) {
  const Fixture& f = Get();
  // Measurements of a faulty flight recorded once; the loop times the diagnoser only.
  model::Plant plant(f.params, f.trim.state, f.trim.servos);
  plant.SetFault({.actuator = 0, .kind = model::FaultKind::kAbrupt, .onset_s = 0.2, .effectiveness = 0.6});
  model::SensorModel sensors(f.params.sensors, RandomStream(1, 0, StreamId("sensors")));
  constexpr int kSteps = 50;
  std::vector<fdd::MeasurementVector> y(kSteps);
  for (int k = 0; k < kSteps; ++k) {
    plant.Step(f.trim.servos);
    y[k] = sensors.Measure(plant.state());
  }
  fdd::FaultDiagnoser diagnoser(f.model, fdd::LnnWeights{}, fdd::DefaultDiagnoserOptions(f.params));
  for (auto _ : state) {
    diagnoser.Reset(f.model.trim_state());
    for (int k = 0; k < kSteps; ++k) {
      benchmark::DoNotOptimize(diagnoser.Step(0.02 * (k + 1), f.trim.servos, y[k]));
    }
  }
}
BENCHMARK(BM_FddPerSimulatedSecond)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
