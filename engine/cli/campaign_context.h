#pragma once
// What several commands need from a campaign spec (campaign run, fly, replay, synth, fdd
// calibrate): the strict load, the flight context with the controller library of `lmi` mode, the
// results database's synthesis table as the library's store, and the campaign row's identity.
// Errors in the input are InputError (exit 2); a failed hover trim is a runtime_error.

#include <memory>
#include <string>
#include <vector>

#include "engine/campaign/spec.h"
#include "engine/campaign/store.h"
#include "engine/control/controller_library.h"
#include "engine/shc/flight.h"

namespace shc::cli {

/// The campaign spec at `path`, every error reported at once.
campaign::Campaign LoadOrThrow(const std::string& path);

/// The files `c` was read from (spec, model, LNN weights if any): what no output may replace.
std::vector<std::string> InputsOf(const campaign::Campaign& c);

/// The identity of `c` for the campaign row of its results database.
campaign::CampaignInfo InfoOf(const campaign::Campaign& c);

/// The flight context without the controller library (hover trim, design and FDD models).
FlightContext BaseContextOrThrow(const campaign::Campaign& c);

/// In `lmi` mode, adds one controller library shared by every flight of the process (thread-safe;
/// solves serialised by the CSDP lock), persisted in `store` if not null (`store` must outlive the
/// context). The library's clock for synthesis_ms is the CLI's. No-op in `lqr` mode.
void AddControllerLibrary(FlightContext* context, const campaign::Campaign& c, control::ControllerStore* store);

/// BaseContextOrThrow + AddControllerLibrary.
FlightContext ContextOrThrow(const campaign::Campaign& c, control::ControllerStore* store = nullptr);

/// The existing results database `db`, refused (InputError naming `db`) if it belongs to another
/// campaign than `info` (spec, model, LNN weights, engine version: campaign::CompareCampaigns).
std::unique_ptr<campaign::SqliteStore> OpenSameCampaignOrThrow(const std::string& db, const campaign::CampaignInfo& info,
                                                               const std::string& spec_path);

/// The synthesis table of the results database `db` as a library store (read_only: Save ignored).
std::unique_ptr<campaign::SqliteControllerStore> SynthesisStoreOrThrow(const std::string& db, bool read_only);

}  // namespace shc::cli
