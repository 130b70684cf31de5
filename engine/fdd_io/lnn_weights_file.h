#pragma once
/// @file
/// The LNN weights file (schemas/lnn-weights.schema.json): versioned JSON of the four linear
/// neurons a = W p + b (engine/fdd/lnn.h) with their provenance (model hash, training-spec hash,
/// seed, engine version) and training figures (RMSE and sample counts).
///
/// Writing is canonical: fixed key order, two-space indentation, every double printed with 17
/// significant digits (round-trips exactly), so the same content always gives the same bytes and
/// the file's FNV-1a hash identifies the weights. Reading is strict: every key required, unknown
/// keys rejected, W exactly 6 finite numbers, all four actuators, the format version this build
/// reads; each violation is a Diagnostic naming the file, the key and the rule.
///
/// Thread-safety: pure functions.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/common/result.h"
#include "engine/fdd/lnn.h"
#include "engine/fdd/lnn_training.h"

namespace shc::fdd_io {

inline constexpr const char* kLnnWeightsFormat = "shc-lnn-weights";
inline constexpr int kLnnWeightsFormatVersion = 1;

/// Contents of a weights file.
struct LnnWeightsFile {
  int format_version = kLnnWeightsFormatVersion;
  std::string model_hash;          ///< model::ModelHash of the model the flights were flown on
  std::string training_spec_hash;  ///< TrainingSpecHash of the resolved training options
  std::uint64_t seed = 0;          ///< seed of the training flights
  std::string engine_version;      ///< kEngineVersion of the build that trained
  int flights = 0;                 ///< training + validation flights flown
  int lost_flights = 0;            ///< flights that ended early (their samples up to the loss used)
  fdd::LnnWeights weights;
  std::array<fdd::LnnActuatorReport, fdd::kFailable> report{};  ///< `converged` is not stored
};

/// Canonical JSON text (ends with a newline).
/// @throws std::logic_error if a number is not finite or a hash is not 16 hex digits.
std::string LnnWeightsToJson(const LnnWeightsFile& file);

/// FNV-1a hash (16 hex digits) of the canonical text: the identity of a weights file.
std::string LnnWeightsHash(const LnnWeightsFile& file);

/// Strict parse of `text`; `file_name` is used in the diagnostics only.
Result<LnnWeightsFile> ParseLnnWeights(std::string_view text, const std::string& file_name);

/// Reads and parses `path`; if `expected_model_hash` is non-empty, a file trained for another
/// model is rejected ("weights were trained for model <hash>, this model is <hash>").
Result<LnnWeightsFile> LoadLnnWeightsFile(const std::string& path,
                                          const std::string& expected_model_hash = "");

}  // namespace shc::fdd_io
