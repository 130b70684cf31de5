// shc replay DB --flight I: re-fly one stored flight from its database (the stored spec, model and
// seed) and say whether it matches its row bit for bit. Exit 0 match, 1 mismatch, 2 bad input.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/campaign/record_json.h"
#include "engine/campaign/runner.h"
#include "engine/campaign/spec.h"
#include "engine/campaign/store.h"
#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"
#include "engine/cli/flight_output.h"

namespace shc::cli {
namespace {

struct ReplayOptions {
  std::string db;
  std::int64_t flight = 0;
  std::string arm;
  std::string trace;
  bool trace_given = false;
  std::string spec_dir;
  bool json = false;
};

int RunReplay(const ReplayOptions& o) {
  campaign::StoreOptions read_only;
  read_only.read_only = true;
  Result<std::unique_ptr<campaign::SqliteStore>> opened = campaign::SqliteStore::Open(o.db, read_only);
  if (!opened.ok()) throw InputError(opened.errors());
  campaign::SqliteStore& store = *opened.value();
  const campaign::CampaignInfo& info = store.campaign();

  // The stored spec names its model relative to where it was; look for it in the usual places.
  std::vector<std::string> bases;
  if (!o.spec_dir.empty()) bases.push_back(o.spec_dir);
  bases.push_back(std::filesystem::absolute(o.db).parent_path().string());
  bases.push_back(".");
  bases.push_back(std::string(SHC_DATA_DIR) + "/campaigns");
  std::optional<campaign::Campaign> c;
  std::vector<Diagnostic> why;
  for (const std::string& base : bases) {
    Result<campaign::Campaign> loaded = campaign::LoadCampaignFromText(info.spec_text, o.db + " (stored spec)", base);
    if (loaded.ok() && loaded.value().model_hash == info.model_hash) {
      c = std::move(loaded).value();
      break;
    }
    if (!loaded.ok()) {
      why.insert(why.end(), loaded.errors().begin(), loaded.errors().end());
    } else {
      why.push_back({o.db, 0, 0, "campaign.model",
                     "model found under '" + base + "' has hash " + loaded.value().model_hash +
                         ", the campaign used " + info.model_hash});
    }
  }
  if (!c) {
    why.push_back({o.db, 0, 0, "--spec-dir", "no directory holds the campaign's model; pass --spec-dir DIR"});
    throw InputError(why);
  }
  if (c->spec_hash != info.spec_hash || c->lnn_hash != info.lnn_hash) {
    throw InputError(std::vector<Diagnostic>{
        {o.db, 0, 0, "campaign.spec_hash", "the stored spec resolves to another spec or LNN hash in this build"}});
  }
  std::vector<std::string> inputs = InputsOf(*c);
  inputs.push_back(o.db);
  CheckOutputsOrThrow(TraceTargets(o.trace, o.trace_given), inputs);
  const ArmDefinition arm = ArmOrThrow(o.arm, c->spec);
  Result<std::optional<FlightRecord>> row = store.ReadFlight(o.flight, arm.name);
  if (!row.ok()) throw InputError(row.errors());
  if (!row.value()) {
    throw InputError("--flight", "no committed row for flight " + std::to_string(o.flight) + " arm " + arm.name +
                                     " in " + o.db);
  }
  const FlightRecord& stored = *row.value();
  // The designs the run stored (read only): the replay flies the very controllers of the row.
  std::unique_ptr<campaign::SqliteControllerStore> designs;
  if (c->spec.controller_mode == campaign::ControllerMode::kLmi) designs = SynthesisStoreOrThrow(o.db, true);
  const FlightContext context = ContextOrThrow(*c, designs.get());
  const campaign::Design design = campaign::MakeDesign(c->spec);
  const FlightResult replayed =
      campaign::FlyTask(*c, design, context, o.flight, arm, o.trace.empty() ? 0 : c->spec.traces.every);
  if (designs && !designs->corrupt_designs().empty()) {
    // The flight could only be flown with a design solved again: not a replay of the row.
    std::vector<Diagnostic> corrupt;
    for (const std::string& m : designs->corrupt_designs()) {
      corrupt.push_back({o.db, 0, 0, "synthesis", m + ": replay cannot fly the design the run stored"});
    }
    throw InputError(corrupt);
  }
  WriteTraceFiles(o.trace, replayed);
  const std::vector<std::string> differ = campaign::DifferingFields(stored, replayed.record);
  const bool match = differ.empty() && campaign::ContentHashOfRecords({stored}) ==
                                           campaign::ContentHashOfRecords({replayed.record});
  if (o.json) {
    nlohmann::json j;
    j["match"] = match;
    j["differing_fields"] = differ;
    j["stored"] = campaign::FlightRecordToJson(stored);
    j["replayed"] = campaign::FlightRecordToJson(replayed.record);
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    PrintRecord(replayed.record, false);
    if (match) {
      std::printf("replay of flight %lld arm %s matches its row bit for bit\n", static_cast<long long>(o.flight),
                  arm.name.c_str());
    } else {
      std::printf("replay of flight %lld arm %s DIFFERS from its row in:", static_cast<long long>(o.flight),
                  arm.name.c_str());
      for (const std::string& f : differ) std::printf(" %s", f.c_str());
      std::printf("\n");
    }
  }
  return match ? kExitOk : kExitInternal;
}
}  // namespace

void RegisterReplayCommand(CLI::App& app) {
  auto replay = std::make_shared<ReplayOptions>();
  CLI::App* replay_cmd = app.add_subcommand(
      "replay", "Re-fly one stored flight from its database and say whether it matches its row bit for bit "
                "(exit 0 match, 1 mismatch)");
  replay_cmd->add_option("database", replay->db, "Results database (.sqlite)")->required();
  replay_cmd->add_option("--flight", replay->flight, "Flight index")->required();
  replay_cmd->add_option("--arm", replay->arm, "Arm (default: the campaign's first)");
  replay_cmd->add_option("--trace", replay->trace, "Write the replayed trace as CSV (and its planned sets to FILE.sets.csv)")
      ->each([replay](const std::string&) { replay->trace_given = true; });
  replay_cmd->add_option("--spec-dir", replay->spec_dir, "Directory the stored spec's relative paths start from");
  replay_cmd->add_flag("--json", replay->json, "Print stored and replayed records as JSON");
  replay_cmd->callback([replay] {
    ExitIfNotOk(RunReplay(*replay));
  });
}

}  // namespace shc::cli
