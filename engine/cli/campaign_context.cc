#include "engine/cli/campaign_context.h"

#include <chrono>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/cli/cli_common.h"
#include "engine/common/version.h"
#include "engine/control/helicopter_synthesis.h"

namespace shc::cli {

campaign::Campaign LoadOrThrow(const std::string& path) {
  Result<campaign::Campaign> c = campaign::LoadCampaign(path);
  if (!c.ok()) throw InputError(c.errors());
  return std::move(c).value();
}

std::vector<std::string> InputsOf(const campaign::Campaign& c) {
  return {c.spec.file, c.spec.model_path, c.spec.lnn_weights_path};
}

campaign::CampaignInfo InfoOf(const campaign::Campaign& c) {
  campaign::CampaignInfo info;
  info.name = c.spec.name;
  info.spec_text = c.spec.text;
  info.spec_hash = c.spec_hash;
  info.seed = c.spec.seed;
  info.engine_version = kEngineVersion;
  info.git_sha = kGitRevision;
  info.model_hash = c.model_hash;
  info.lnn_hash = c.lnn_hash;
  info.planned_flights = c.spec.flights;
  for (const ArmDefinition& a : c.spec.arms) info.arms.push_back(a.name);
  return info;
}

// The flight context without the controller library (a failed trim is a runtime_error: exit 1).
FlightContext BaseContextOrThrow(const campaign::Campaign& c) {
  FlightContext context = MakeFlightContext(c.params, c.lnn);
  if (!context.trim.converged) {
    throw std::runtime_error("hover trim of model '" + c.model_name + "' did not converge");
  }
  return context;
}

// In `lmi` mode: one library per process, shared by every flight (thread-safe; solves are
// serialised by the CSDP lock), persisted in `store` if given (the results database's synthesis
// table). The CLI owns the clock: numerical modules read none.
void AddControllerLibrary(FlightContext* context, const campaign::Campaign& c, control::ControllerStore* store) {
  if (c.spec.controller_mode != campaign::ControllerMode::kLmi) return;
  control::LibraryOptions options;
  options.clock_ms = [] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
  };
  UseControllerLibrary(context, std::make_shared<control::ControllerLibrary>(
                                    control::MakeHoverDesignBasis(c.params), options, store));
}

FlightContext ContextOrThrow(const campaign::Campaign& c, control::ControllerStore* store) {
  FlightContext context = BaseContextOrThrow(c);
  AddControllerLibrary(&context, c, store);
  return context;
}

std::unique_ptr<campaign::SqliteStore> OpenSameCampaignOrThrow(const std::string& db, const campaign::CampaignInfo& info,
                                                               const std::string& spec_path) {
  Result<std::unique_ptr<campaign::SqliteStore>> opened = campaign::SqliteStore::Open(db);
  if (!opened.ok()) throw InputError(opened.errors());
  std::vector<Diagnostic> differ = campaign::CompareCampaigns(opened.value()->campaign(), db, info, spec_path);
  if (!differ.empty()) throw InputError(differ);
  return std::move(opened).value();
}

// The synthesis table of the results database `db` as the library's store.
std::unique_ptr<campaign::SqliteControllerStore> SynthesisStoreOrThrow(const std::string& db, bool read_only) {
  Result<std::unique_ptr<campaign::SqliteControllerStore>> opened =
      campaign::SqliteControllerStore::Open(db, read_only);
  if (!opened.ok()) throw InputError(opened.errors());
  return std::move(opened).value();
}

}  // namespace shc::cli
