#include "engine/cli/cli_common.h"

#include <chrono>
#include <filesystem>
#include <memory>

#include "engine/campaign/spec.h"
#include "engine/control/controller_library.h"
#include "engine/control/helicopter_synthesis.h"
#include "engine/io/atomic_file.h"
#include "engine/shc/flight.h"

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

FlightContext CampaignFlightContextOrThrow(const campaign::Campaign& c) {
  FlightContext context = MakeFlightContext(c.params, c.lnn);
  if (!context.trim.converged) {
    throw std::runtime_error("hover trim of model '" + c.model_name + "' did not converge");
  }
  if (c.spec.controller_mode == campaign::ControllerMode::kLmi) {
    // One library per process, shared by every flight (thread-safe; solves are serialised by
    // the CSDP lock). The CLI owns the clock: numerical modules read none.
    control::LibraryOptions options;
    options.clock_ms = [] {
      return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
    UseControllerLibrary(&context, std::make_shared<control::ControllerLibrary>(
                                       control::MakeHoverDesignBasis(c.params), options));
  }
  return context;
}

void WriteOutput(const std::string& path, const std::string& content) {
  const std::string error = io::WriteFileAtomically(path, content);
  if (!error.empty()) throw InputError(std::vector<Diagnostic>{{path, 0, 0, "", error}});
}

}  // namespace shc::cli
