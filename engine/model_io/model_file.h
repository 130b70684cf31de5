#pragma once
/// @file
/// Loads a helicopter model file (campaigns/models/NAME.toml) into model::HeliParameters, strictly:
/// every key of every section is required, unknown keys are errors, every value is range-checked;
/// all violations are reported together (file:line:column: key: rule).

#include <string>

#include "engine/common/result.h"
#include "engine/model/parameters.h"

namespace shc::model_io {

/// The model file's contents: parameters plus its [model] name.
struct ModelFile {
  std::string path;
  std::string name;
  model::HeliParameters params;
};

Result<ModelFile> LoadModelFile(const std::string& path);

/// The TOML text of `params` in the layout LoadModelFile reads (used to write the shipped file
/// and by tests).
std::string ModelToToml(const std::string& name, const model::HeliParameters& params);

}  // namespace shc::model_io
