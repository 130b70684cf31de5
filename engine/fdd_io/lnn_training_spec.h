#pragma once
/// @file
/// The LNN training spec (campaigns/lnn/NAME.toml), read strictly: every key below is required,
/// unknown keys and out-of-range values are errors, all reported at once (file:line:column, key,
/// rule). Paths are relative to the spec file.
///
///     model = "../models/xcell60.toml"   # helicopter model the flights are flown on
///     seed = 20160101                    # [0, 2^63): sensor-noise streams of all flights
///     lambdas = [0.5]                    # effectiveness λ of the training faults, each in [0, 1]
///     bias = 0.0                         # ū of the training faults [normalised], [-1, 1]
///     fault_time_s = 5.0                 # onset [s]
///     duration_s = 20.0                  # flight length [s], > fault_time_s + skip_after_onset_s
///     skip_after_onset_s = 0.5           # transient after onset not used [s]
///     include_healthy_samples = true     # also samples before onset (target = command)
///     healthy_from_s = 1.0               # healthy samples from this time [s]
///     robust_loss = false                # Huber loss instead of plain least squares
///     huber_scale = 0.05                 # Huber scale [normalised servo units], > 0
///     max_iterations = 100               # Ceres iterations per neuron
///
/// Each (actuator, λ) is flown twice with different noise streams: one training and one
/// validation flight (engine/fdd/lnn_training.h); the split is not configurable.
///
/// An optional [calibration] table serves `shc fdd calibrate` on the same file (fault-free
/// flights for the WSSR threshold; all keys optional, defaults shown):
///
///     [calibration]
///     flights = 50            # fault-free flights, [1, 100000]
///     duration_s = 60.0       # per flight [s]
///     false_alarm = 0.01      # target false-detection probability per flight, (0, 1)
///     margin = 1.25           # γ = margin × empirical (1 − p) quantile, >= 1

#include <string>

#include "engine/common/result.h"
#include "engine/fdd/lnn_training.h"

namespace shc::fdd_io {

struct CalibrationSettings {
  int flights = 50;
  double duration_s = 60.0;
  double false_alarm = 0.01;
  double margin = 1.25;
};

struct LnnTrainingSpec {
  std::string path;        ///< the spec file as given
  std::string model_path;  ///< `model`, resolved against the spec's directory
  fdd::LnnTrainingOptions options;
  CalibrationSettings calibration;
};

Result<LnnTrainingSpec> LoadLnnTrainingSpec(const std::string& path);

/// Canonical text of the resolved training options (one "key = value" line each, doubles with 17
/// significant digits; the model is identified separately by its hash) and its FNV-1a hash.
std::string TrainingSpecCanonicalText(const fdd::LnnTrainingOptions& options);
std::string TrainingSpecHash(const fdd::LnnTrainingOptions& options);

}  // namespace shc::fdd_io
