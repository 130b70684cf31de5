// shc campaign check | shc campaign run | shc fly | shc replay
//
// Exit codes (docs/design.md §1): 0 success; 2 bad input (spec, options, database of another campaign),
// nothing written; 1 internal failure, including a campaign that finished with `error` rows (the
// database is complete and lists them); 130 when Ctrl-C (SIGINT) or SIGTERM stopped `campaign
// run`: the open batch was committed and `--resume` finishes the campaign. `shc replay` exits 0
// when the re-flown flight matches its row bit for bit and 1 when it does not.

#include <chrono>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/campaign/record_json.h"
#include "engine/campaign/runner.h"
#include "engine/campaign/spec.h"
#include "engine/campaign/store.h"
#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"
#include "engine/cli/flight_plot.h"
#include "engine/control/controller_library.h"
#include "engine/control/helicopter_synthesis.h"
#include "engine/common/version.h"
#if SHC_WITH_MPI
#include "engine/campaign/mpi_runner.h"
#endif

namespace shc::cli {
namespace {

constexpr int kExitInterrupted = 130;  // 128 + SIGINT, the shell's convention

std::atomic<bool> g_stop{false};
extern "C" void OnStopSignal(int) { g_stop.store(true); }

// SIGINT and SIGTERM set g_stop while it lives (from the start of `campaign run`, so a signal
// during the set-up is honoured too: before the database exists nothing is written, after it the
// runner flies nothing and the database is resumable).
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// A signal before the database was created: nothing is written, exit 130.
void ExitIfStoppedBeforeDatabase() {
  if (!g_stop.load()) return;
  std::fputs("interrupted before the first flight; no database was written\n", stderr);
  std::fflush(nullptr);
  std::exit(kExitInterrupted);
}

CLI::App* GetOrAddCampaignCommand(CLI::App& app) {
  const std::vector<CLI::App*> found =
      app.get_subcommands([](CLI::App* sub) { return sub->get_name() == "campaign"; });
  if (!found.empty()) return found.front();
  CLI::App* campaign = app.add_subcommand("campaign", "Run, check, hash and merge fault campaigns");
  campaign->require_subcommand(1);
  return campaign;
}

// The spec's arm of that name, else the shipped arm; "" = the spec's first.
ArmDefinition ArmOrThrow(const std::string& name, const campaign::CampaignSpec& spec) {
  if (name.empty()) return spec.arms.front();
  for (const ArmDefinition& a : spec.arms) {
    if (a.name == name) return a;
  }
  if (std::optional<ArmDefinition> shipped = ShippedArm(name)) return *shipped;
  std::string names;
  for (const ArmDefinition& a : spec.arms) names += (names.empty() ? "" : ", ") + a.name;
  throw InputError("--arm", "must be an arm of the spec (" + names +
                                ") or shipped (shc, reconfig_only, no_ftc, oracle_fdd) (got '" + name + "')");
}

std::string FormatDuration(double s) {
  char buffer[32];
  if (!(s >= 0.0) || s > 1e7) return "?";
  const long total = static_cast<long>(s + 0.5);
  if (total >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", total / 3600, (total / 60) % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", total / 60, total % 60);
  }
  return buffer;
}

// ---- campaign check ----------------------------------------------------------------------------

struct CheckOptions {
  std::string spec;
};

// `check` samples this many flights at most (about a second); a larger campaign's later flights
// come from the same dispersions and design, whose rules were all checked above.
constexpr std::int64_t kMaxDryRunFlights = 100000;

void RunCheck(const CheckOptions& o) {
  const campaign::Campaign c = LoadOrThrow(o.spec);
  // What `run` meets before its first flight, and each flight's sampled parameters.
  const campaign::DryRunResult dry = campaign::DryRun(c, kMaxDryRunFlights);
  if (!dry.errors.empty()) throw InputError(dry.errors);
  (void)BaseContextOrThrow(c);  // the hover trim: exit 1 if it does not converge, as in `run`
  const campaign::DesignDims dims = campaign::DimsOf(c.spec);
  nlohmann::json j;
  j["resolved"] = nlohmann::json::parse(campaign::ResolvedSpecJson(c.spec));
  j["spec_hash"] = c.spec_hash;
  j["model_hash"] = c.model_hash;
  j["model_name"] = c.model_name;
  j["lnn_hash"] = c.lnn_hash;
  j["lnn_weights"] = c.default_lnn ? "default (untrained) weights" : c.spec.lnn_weights_path;
  j["design_dims"] = {{"continuous", dims.continuous}, {"stratified", dims.stratified}};
  j["tasks"] = c.spec.flights * static_cast<std::int64_t>(c.spec.arms.size());
  std::printf("%s\n", j.dump(2).c_str());
  std::fprintf(stderr, "%s: valid (%lld flights x %zu arms, spec hash %s; flights 0..%lld sampled without flying)\n",
               o.spec.c_str(), static_cast<long long>(c.spec.flights), c.spec.arms.size(), c.spec_hash.c_str(),
               static_cast<long long>(dry.sampled - 1));
}

// ---- campaign run ------------------------------------------------------------------------------

struct RunCliOptions {
  std::string spec;
  std::string db;
  int threads = 0;
  bool resume = false;
  std::string shard;
  std::string limit;  // an integer in [1, flights] when has_limit
  bool has_limit = false;
  bool progress = false;
  std::string batch_rows = "256";
  bool mpi = false;
};

campaign::Slice ParseSlice(const RunCliOptions& o) {
  campaign::Slice slice;
  if (!o.shard.empty()) {
    const auto slash = o.shard.find('/');
    bool ok = slash != std::string::npos;
    try {
      std::size_t used = 0;
      if (ok) {
        slice.index = std::stoi(o.shard.substr(0, slash), &used);
        ok = used == slash;
        slice.count = std::stoi(o.shard.substr(slash + 1), &used);
        ok = ok && used == o.shard.size() - slash - 1;
      }
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) throw InputError("--shard", "must be i/N, e.g. 2/3 (got '" + o.shard + "')");
  }
  // --limit 0 is refused (exit 2), not read as "no limit": a run of zero flights would leave a
  // database that holds nothing, and "all flights" is said by leaving --limit out.
  if (o.has_limit) {
    slice.limit = ParseIntegerOrThrow(o.limit, "--limit", 1, std::numeric_limits<std::int64_t>::max());
  }
  return slice;
}

void PrintProgress(const campaign::Progress& p, bool tty) {
  const double rate = p.elapsed_s > 0 ? static_cast<double>(p.done) / p.elapsed_s : 0.0;
  const double eta = rate > 0 ? static_cast<double>(p.total - p.done) / rate : -1.0;
  std::string tally;
  for (const auto& [name, n] : p.outcomes) tally += " " + name + " " + std::to_string(n);
  std::fprintf(stderr, "%s%lld/%lld flights (%.1f%%)  %.1f /s  ETA %s %s%s", tty ? "\r\033[K" : "",
               static_cast<long long>(p.done), static_cast<long long>(p.total),
               p.total > 0 ? 100.0 * static_cast<double>(p.done) / static_cast<double>(p.total) : 100.0, rate,
               FormatDuration(eta).c_str(), tally.c_str(), tty ? "" : "\n");
  std::fflush(stderr);
}

// `mpi_ranks` > 0: rank 0 of an MPI run over that many ranks (RunRunMpi).
int RunRun(const RunCliOptions& o, int mpi_ranks = 0) {
  if (o.mpi && mpi_ranks == 0) {
    throw InputError("--mpi", "this shc was built without MPI (SHC_WITH_MPI=OFF); install libopenmpi-dev and "
                              "rebuild, or run without --mpi (--shard i/N splits a campaign by hand)");
  }
  const StopSignals signals;
  // Everything that can be wrong with the input is checked before a database (or its lock file)
  // exists. The database is an output: not "", not a device or directory, not an input.
  CheckOutputsOrThrow({{"--db", o.db}}, {o.spec});
  const campaign::Campaign c = LoadOrThrow(o.spec);
  CheckOutputsOrThrow({{"--db", o.db}}, InputsOf(c));
  const campaign::Slice slice = ParseSlice(o);
  std::vector<Diagnostic> bad = campaign::ValidateSlice(slice, c.spec.flights);
  if (o.mpi && o.threads != 0) {
    bad.push_back({"", 0, 0, "--threads", "must be 0 with --mpi: each rank flies one flight at a time (one rank per core)"});
  }
  if (o.threads < 0 || o.threads > 1024) bad.push_back({"", 0, 0, "--threads", "must be in [0, 1024]"});
  const auto batch_rows = static_cast<std::size_t>(ParseIntegerOrThrow(o.batch_rows, "--batch-rows", 1, 1000000));
  if (!bad.empty()) throw InputError(bad);
  // One writer per database, before anything is written and held to the end: a second run on
  // it is refused here, at once, naming the holder.
  const std::shared_ptr<io::WriterLock> lock = LockDatabaseOrThrow(o.db);
  std::error_code ec;
  const bool exists = std::filesystem::exists(o.db, ec);
  if (exists && !o.resume) {
    throw InputError(std::vector<Diagnostic>{
        {o.db, 0, 0, "--db", "already exists; pass --resume to continue that campaign, or choose a new path"}});
  }
  const campaign::CampaignInfo info = InfoOf(c);
  std::unique_ptr<campaign::SqliteStore> store;
  if (exists) store = OpenSameCampaignOrThrow(o.db, info, o.spec);
  FlightContext context = BaseContextOrThrow(c);  // before Create: a failed trim leaves no file
  if (!store) ExitIfStoppedBeforeDatabase();
  if (!store) {
    Result<std::unique_ptr<campaign::SqliteStore>> created = campaign::SqliteStore::Create(o.db, info);
    if (!created.ok()) throw InputError(created.errors());
    store = std::move(created).value();
  }
  // Designs solved once per campaign database: a resumed run, a shard and a replay reuse them.
  std::unique_ptr<campaign::SqliteControllerStore> designs;
  if (c.spec.controller_mode == campaign::ControllerMode::kLmi) designs = SynthesisStoreOrThrow(o.db, false);
  AddControllerLibrary(&context, c, designs.get());

  const bool tty = ::isatty(STDERR_FILENO) != 0;
  campaign::RunOptions options;
  options.threads = o.threads;
  options.resume = o.resume;
  options.slice = slice;
  options.stop = &g_stop;
  options.writer.batch_rows = batch_rows;
  options.trace_database = o.db;
#if SHC_WITH_MPI
  if (mpi_ranks > 0) {
    options.threads = mpi_ranks;  // arena slot s flies on rank s
    options.fly_task = campaign::RemoteFlyTask(c, context, mpi_ranks);
  }
#endif
  if (tty || o.progress) {
    options.on_progress = [tty](const campaign::Progress& p) { PrintProgress(p, tty); };
    options.progress_interval_s = tty ? 0.5 : 5.0;
  }
  Result<campaign::RunSummary> run = campaign::RunCampaign(c, context, store.get(), options);
  if (options.on_progress && tty) std::fputc('\n', stderr);
  if (!run.ok()) {
    std::fputs(FormatDiagnostics(run.errors()).c_str(), stderr);
    return kExitInternal;
  }
  const campaign::RunSummary& s = run.value();
  if (designs && !designs->error().empty()) {
    std::fprintf(stderr, "warning: %s (later runs and replays solve that design again)\n", designs->error().c_str());
  }
  if (designs) {
    for (const std::string& corrupt : designs->corrupt_designs()) {
      std::fprintf(stderr, "warning: %s: solved again for this run (the row is left as it is; replay refuses it)\n",
                   corrupt.c_str());
    }
  }
  std::string tally;
  for (const auto& [name, n] : s.outcomes) tally += " " + name + " " + std::to_string(n);
  std::fprintf(stderr, "%s: %lld of %lld tasks flown in %.1f s (%lld already committed), %lld traces;%s\n",
               o.db.c_str(), static_cast<long long>(s.flown), static_cast<long long>(s.tasks), s.elapsed_s,
               static_cast<long long>(s.skipped), static_cast<long long>(s.traces), tally.c_str());
  if (s.interrupted) {
    std::fprintf(stderr,
                 "interrupted: every finished flight is committed; run the same command with --resume "
                 "to fly the remaining %lld\n",
                 static_cast<long long>(s.tasks - s.skipped - s.flown));
    return kExitInterrupted;
  }
  if (!s.errors.empty()) {
    std::fprintf(stderr, "%zu flights ended with outcome 'error' (see the message column), e.g.:\n",
                 s.errors.size());
    for (std::size_t i = 0; i < s.errors.size() && i < 10; ++i) {
      std::fprintf(stderr, "  flight %lld arm %s\n", static_cast<long long>(s.errors[i].flight_index),
                   s.errors[i].arm.c_str());
    }
    return kExitInternal;
  }
  return kExitOk;
}

// ---- fly ---------------------------------------------------------------------------------------

struct FlyOptions {
  std::string spec;
  std::string arm;
  std::string fault;
  std::string seed;  // when has_seed: an integer in [0, 2^64 - 1]
  bool has_seed = false;
  std::int64_t flight = 0;
  std::string trace;
  std::string plot;
  bool trace_given = false;
  bool plot_given = false;
  bool json = false;
};

// "left:0.6@6.4" or "left:0.6@6.4,bias=0.1" → an abrupt fault; "none" → fault-free. The onset must
// fall inside the flight: a fault at or after `duration_s` (1e9, inf) never starts, and the row would
// be a faulty flight that flew fault-free.
model::ActuatorFault ParseFault(const std::string& text, double duration_s) {
  char duration[32];
  std::snprintf(duration, sizeof duration, "%g", duration_s);
  const std::string rule = "must be ACTUATOR:LAMBDA@TIME[,bias=B] with ACTUATOR one of left, right, back, "
                           "tail, LAMBDA in [0, 1], TIME in [0, " + std::string(duration) +
                           ") s (the spec's duration_s), B in [-1, 1] (e.g. left:0.6@6.4), or none (got '" +
                           text + "')";
  model::ActuatorFault f;
  if (text == "none") return f;
  const auto colon = text.find(':'), at = text.find('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon) throw InputError("--fault", rule);
  const std::optional<model::Actuator> actuator = model::ActuatorFromName(text.substr(0, colon));
  if (!actuator || static_cast<int>(*actuator) >= model::kNumFailableActuators) throw InputError("--fault", rule);
  f.actuator = static_cast<int>(*actuator);
  f.kind = model::FaultKind::kAbrupt;
  try {
    std::size_t used = 0;
    const std::string lambda = text.substr(colon + 1, at - colon - 1);
    f.effectiveness = std::stod(lambda, &used);
    if (used != lambda.size()) throw std::invalid_argument(lambda);
    std::string rest = text.substr(at + 1);
    const auto comma = rest.find(',');
    const std::string time = rest.substr(0, comma);
    f.onset_s = std::stod(time, &used);
    if (used != time.size()) throw std::invalid_argument(time);
    if (comma != std::string::npos) {
      const std::string option = rest.substr(comma + 1);
      if (option.rfind("bias=", 0) != 0) throw std::invalid_argument(option);
      f.bias = std::stod(option.substr(5), &used);
      if (used != option.size() - 5) throw std::invalid_argument(option);
    }
  } catch (const std::exception&) {
    throw InputError("--fault", rule);
  }
  if (!(f.effectiveness >= 0.0 && f.effectiveness <= 1.0) || !(f.onset_s >= 0.0 && f.onset_s < duration_s) ||
      !(f.bias >= -1.0 && f.bias <= 1.0)) {
    throw InputError("--fault", rule);
  }
  return f;
}

void PrintRecord(const FlightRecord& r, bool json) {
  if (json) {
    std::printf("%s\n", campaign::FlightRecordToJson(r).dump(2).c_str());
    return;
  }
  auto opt = [](const std::optional<double>& v) {
    return v ? std::to_string(*v) : std::string("-");
  };
  std::printf("flight %lld arm %s seed %llu\n", static_cast<long long>(r.flight_index), r.arm.c_str(),
              static_cast<unsigned long long>(r.seed));
  std::printf("  fault      actuator %s kind %s t %s lambda %s bias %s\n", model::ActuatorIndexName(r.fault_actuator),
              r.fault_kind.c_str(),
              opt(r.t_fault).c_str(), opt(r.fault_lambda).c_str(), opt(r.fault_bias).c_str());
  std::printf("  outcome    %s%s%s after %.2f s\n", FlightOutcomeName(r.outcome), r.message.empty() ? "" : ": ",
              r.message.c_str(), r.flight_time_s);
  std::printf("  fdd        detected %s t_alarm %s t_detect %s delay %s false_alarm %s\n",
              r.detected ? "yes" : "no", opt(r.t_alarm).c_str(), opt(r.t_detect).c_str(),
              opt(r.detection_delay_s).c_str(), r.false_alarm ? "yes" : "no");
  std::printf("  isolation  actuator %s t %s lambda_hat %s bias_hat %s\n", model::ActuatorIndexName(r.isolated_actuator),
              opt(r.t_isolate).c_str(), opt(r.lambda_hat).c_str(), opt(r.bias_hat).c_str());
  std::printf("  ftc        max tracking error %s m, final position error %s m, saturated %.2f s\n",
              opt(r.max_tracking_error_m).c_str(), opt(r.final_position_error_m).c_str(), r.time_saturated_s);
  std::printf("  cost       %.1f ms (synthesis %.1f ms)\n", r.wall_ms, r.synthesis_ms);
}

// `--trace FILE`: the time series in FILE and, when the flight's controllers carry certified sets
// (lmi mode), the planned references with their reachable and invariant sets in SetsPath(FILE).
std::string SetsPath(const std::string& trace) {
  const std::string suffix = ".csv";
  const bool csv = trace.size() > suffix.size() && trace.compare(trace.size() - suffix.size(), suffix.size(), suffix) == 0;
  return (csv ? trace.substr(0, trace.size() - suffix.size()) : trace) + ".sets.csv";
}

void WriteTraceFiles(const std::string& trace, const FlightResult& result) {
  if (trace.empty()) return;
  WriteOutput(trace, campaign::TraceCsv(result.trace));
  if (result.sets.empty()) return;
  WriteOutput(SetsPath(trace), campaign::PlannedSetsCsv(result.sets));
  std::fprintf(stderr, "trace: %s; planned references and sets: %s\n", trace.c_str(), SetsPath(trace).c_str());
}

// The --trace files (FILE and FILE.sets.csv) and the --plot file, if given (even as "").
std::vector<io::OutputTarget> TraceTargets(const std::string& trace, bool trace_given) {
  if (!trace_given) return {};
  return {{"--trace", trace}, {"--trace (planned sets)", trace.empty() ? trace : SetsPath(trace)}};
}

void RunFly(const FlyOptions& o) {
  const campaign::Campaign c = LoadOrThrow(o.spec);
  std::vector<io::OutputTarget> outputs = TraceTargets(o.trace, o.trace_given);
  if (o.plot_given) outputs.push_back({"--plot", o.plot});
  CheckOutputsOrThrow(outputs, InputsOf(c));
  const ArmDefinition arm = ArmOrThrow(o.arm, c.spec);
  if (o.flight < 0 || o.flight >= c.spec.flights) {
    throw InputError("--flight", "must be in [0, " + std::to_string(c.spec.flights - 1) + "] (got " +
                                     std::to_string(o.flight) + ")");
  }
  std::optional<model::ActuatorFault> fault;
  if (!o.fault.empty()) fault = ParseFault(o.fault, c.spec.duration_s);
  std::optional<std::uint64_t> seed;
  if (o.has_seed) seed = ParseUnsignedOrThrow(o.seed, "--seed");
  const FlightContext context = ContextOrThrow(c);
  const campaign::Design design = campaign::MakeDesign(c.spec);
  campaign::SampledFlight sampled = campaign::SampleFlight(c.spec, design, o.flight);
  FlightSpec& flight = sampled.flight;
  if (fault) flight.fault = *fault;
  if (seed) flight.seed = *seed;
  // With overrides the parameters asked for are the overridden ones.
  const std::string asked = (fault || seed) ? campaign::AppliedParametersJson(flight) : sampled.sampled_json;
  flight.trace_every = o.trace.empty() && o.plot.empty() ? 0 : c.spec.traces.every;
  const FlightResult result = campaign::FlySpec(context, flight, asked, arm);
  WriteTraceFiles(o.trace, result);
  if (!o.plot.empty()) WriteFlightPlot(result, flight.scene, flight.fdd.detector.threshold, o.plot);
  PrintRecord(result.record, o.json);
}

// ---- replay ------------------------------------------------------------------------------------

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

#if SHC_WITH_MPI
// Every rank runs this. Rank 0 is the campaign run (and the one SQLite writer); the others fly
// what it sends them (mpi_runner.h). An InputError on rank 0 stops the workers before any task.
int RunRunMpi(const RunCliOptions& o) {
  campaign::MpiSession session;
  if (session.rank() != 0) {
    // Rank 0 alone decides when to stop. srun (after `scancel --signal=TERM JOBID`) and mpirun
    // deliver SIGTERM/SIGINT to every rank: a worker that died of it would abort the job while rank
    // 0 still waits for its flight; ignoring it, the worker finishes that flight and rank 0 commits
    // it, then sends the stop (exit 130 for the job).
    std::signal(SIGINT, SIG_IGN);
    std::signal(SIGTERM, SIG_IGN);
    std::optional<campaign::Campaign> c;
    std::optional<FlightContext> context;
    campaign::ServeFlights([&] {
      c = LoadOrThrow(o.spec);
      context = ContextOrThrow(*c);
      return campaign::WorkerSetup{&*c, &*context};
    });
    return kExitOk;
  }
  struct StopGuard {
    int ranks;
    ~StopGuard() { campaign::StopWorkers(ranks); }
  } stop_workers{session.size()};
  return RunRun(o, session.size());
}
#endif

// CLI11 callbacks return nothing; a non-zero code of a finished command (every resource of the
// command already released) leaves through std::exit, which flushes stdio.
void ExitIfNotOk(int code) {
  if (code == kExitOk) return;
  std::fflush(nullptr);
  std::exit(code);
}

}  // namespace

void RegisterCampaignCommands(CLI::App& app) {
  CLI::App* campaign = GetOrAddCampaignCommand(app);

  auto check = std::make_shared<CheckOptions>();
  CLI::App* check_cmd = campaign->add_subcommand(
      "check", "Validate a campaign spec (and its model) and print the resolved spec with every default as JSON");
  check_cmd->add_option("spec", check->spec, "Campaign spec (TOML)")->required();
  check_cmd->callback([check] { RunCheck(*check); });

  auto run = std::make_shared<RunCliOptions>();
  CLI::App* run_cmd = campaign->add_subcommand(
      "run", "Fly a campaign into a results database. Exit 0 done, 1 internal failure or error rows, "
             "2 bad input (no database written), 130 interrupted (resume with --resume)");
  run_cmd->add_option("spec", run->spec, "Campaign spec (TOML)")->required();
  run_cmd->add_option("--db", run->db, "Results database (SQLite) to create, or to continue with --resume")
      ->required();
  run_cmd->add_option("--threads", run->threads, "Worker threads (0: all cores)")->default_val(0);
  run_cmd->add_flag("--resume", run->resume, "Continue an existing database: skip committed (flight, arm) rows");
  run_cmd->add_option("--shard", run->shard,
                      "Run shard i of N (1-based): the flights with flight_index % N == i - 1");
  run_cmd->add_option("--limit", run->limit, "Run only the first N flights of the spec (N >= 1)")
      ->each([run](const std::string&) { run->has_limit = true; });
  run_cmd->add_flag("--progress", run->progress, "Progress on stderr even when it is not a terminal");
  run_cmd->add_option("--batch-rows", run->batch_rows, "Rows per committed transaction, in [1, 1000000]")
      ->default_val("256");
  run_cmd->add_flag("--mpi", run->mpi,
                    "Run under mpirun/srun: rank 0 writes --db, the other ranks fly the tasks it hands out "
                    "(docs/SCALING.md)");
  run_cmd->callback([run] {
#if SHC_WITH_MPI
    if (run->mpi) {
      ExitIfNotOk(RunRunMpi(*run));
      return;
    }
#endif
    ExitIfNotOk(RunRun(*run));
  });

  auto fly = std::make_shared<FlyOptions>();
  CLI::App* fly_cmd = app.add_subcommand("fly", "Fly one flight of a campaign spec and print its record");
  fly_cmd->add_option("spec", fly->spec, "Campaign spec (TOML)")->required();
  fly_cmd->add_option("--arm", fly->arm, "Arm: one of the spec's, or shipped (shc, reconfig_only, no_ftc, oracle_fdd); default: the spec's first");
  fly_cmd->add_option("--fault", fly->fault, "Override the fault: ACTUATOR:LAMBDA@T[,bias=B] (abrupt) or none");
  fly_cmd->add_option("--seed", fly->seed, "Override the flight seed, an integer in [0, 2^64 - 1]")
      ->each([fly](const std::string&) { fly->has_seed = true; });
  fly_cmd->add_option("--flight", fly->flight, "Flight index of the spec to fly")->default_val(0);
  fly_cmd->add_option("--trace", fly->trace, "Write the decimated trace (traces.every) as CSV, and the planned references with their reachable and invariant sets (lmi mode) to FILE.sets.csv")
      ->each([fly](const std::string&) { fly->trace_given = true; });
  fly_cmd->add_option("--plot", fly->plot, "Draw the chapter's figures (FDD, path projections) as SVG (gnuplot)")
      ->each([fly](const std::string&) { fly->plot_given = true; });
  fly_cmd->add_flag("--json", fly->json, "Print the record as JSON");
  fly_cmd->callback([fly] { RunFly(*fly); });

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
