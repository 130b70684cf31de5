#pragma once
/// @file
/// Training of the linear neurons (seed §3.1, Eq. E104): fly hover flights with a fault on each
/// failable actuator, collect (p, u) pairs — p the six per-equation estimates of Eq. (3), u the
/// true manipulated variable (the plant's faulted, clipped command) — and fit a = W p + b per
/// actuator by linear least squares
///     min_{W,b} Σ_k ρ((W p_k + b − u_k)²)
/// with Ceres (ρ = identity, or Huber with scale `huber_scale` as the robust option). The
/// closed-form solution (column-pivoting QR of [p 1]) is exposed for the equality test.
///
/// Each case (actuator, λ) is flown twice with different sensor-noise streams: index 2c for
/// training and 2c + 1 for validation. Deterministic: same setup and options, same weights.
/// No I/O: the CLI writes the JSON (engine/fdd_io).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/fdd/fdd_flight.h"
#include "engine/fdd/lnn.h"

namespace shc::fdd {

struct LnnTrainingOptions {
  std::vector<double> effectiveness = {0.5};  ///< λ values flown per actuator (seed: 0.5)
  double bias = 0.0;                          ///< ū of the training faults
  double duration_s = 20.0;
  double fault_time_s = 5.0;
  double skip_after_onset_s = 0.5;            ///< transient not used for training
  bool include_healthy_samples = true;        ///< also samples before onset (target = v)
  double healthy_from_s = 1.0;
  std::uint64_t seed = 20160101;
  bool robust_loss = false;
  double huber_scale = 0.05;                  ///< [normalised servo units]
  int max_iterations = 100;
};

struct LnnSample {
  LnnInput p = LnnInput::Zero();
  double target = 0.0;
};

/// Samples of actuator `actuator` from one trace of FlyFddFlight (rows with t in the windows
/// of `options`, relative to the fault onset `fault_time_s`).
std::vector<LnnSample> SamplesFromTrace(const std::vector<FddTraceRow>& trace, int actuator,
                                        const LnnTrainingOptions& options);

/// Closed-form least squares for (W, b); sets `rank_deficient` if [p 1] loses rank.
struct ClosedFormFit {
  LinearNeuron neuron;
  bool rank_deficient = false;
};
ClosedFormFit FitNeuronClosedForm(std::span<const LnnSample> samples);

struct NeuronFit {
  LinearNeuron neuron;
  bool converged = false;
  int iterations = 0;
  double final_cost = 0.0;
};
/// Ceres fit (DENSE_QR, Levenberg–Marquardt), optionally with a Huber loss.
NeuronFit FitNeuronCeres(std::span<const LnnSample> samples, bool robust, double huber_scale,
                         int max_iterations);

/// Root mean square of W p + b − u over the samples (0 for none).
double Rmse(const LinearNeuron& neuron, std::span<const LnnSample> samples);

struct LnnActuatorReport {
  int train_samples = 0;
  int validation_samples = 0;
  double train_rmse = 0.0;
  double validation_rmse = 0.0;
  bool converged = false;
};

struct LnnTrainingResult {
  LnnWeights weights;
  std::array<LnnActuatorReport, kFailable> report{};
  int flights = 0;
  int lost_flights = 0;   ///< flights that ended early (their samples up to the loss are used)
};

/// Flies the training and validation flights on `setup` and fits every actuator's neuron.
LnnTrainingResult TrainLnn(const FddFlightSetup& setup, const LnnTrainingOptions& options);

}  // namespace shc::fdd
