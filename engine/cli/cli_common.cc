#include "engine/cli/cli_common.h"

#include <filesystem>

#include "engine/io/atomic_file.h"

namespace shc::cli {

std::string DefaultModelPath() {
  const std::string relative = "campaigns/models/xcell60.toml";
  std::error_code ec;
  if (std::filesystem::exists(relative, ec)) return relative;
  return std::string(SHC_DATA_DIR) + "/" + relative;
}

io::ModelFile LoadModelOrThrow(const std::string& path) {
  Result<io::ModelFile> r = io::LoadModelFile(path);
  if (!r.ok()) throw InputError(r.errors());
  return std::move(r).value();
}

void WriteOutput(const std::string& path, const std::string& content) {
  const std::string error = io::WriteFileAtomically(path, content);
  if (!error.empty()) throw InputError(std::vector<Diagnostic>{{path, 0, 0, "", error}});
}

}  // namespace shc::cli
