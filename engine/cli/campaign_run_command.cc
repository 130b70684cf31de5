// shc campaign run SPEC --db DB: a campaign into its results database, threads or MPI ranks.
//
// Exit codes (docs/design.md §1): 0 success; 2 bad input (spec, options, database of another campaign),
// nothing written; 1 internal failure, including a campaign that finished with `error` rows (the
// database is complete and lists them); 130 when Ctrl-C (SIGINT) or SIGTERM stopped `campaign
// run`: the open batch was committed and `--resume` finishes the campaign.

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
#include "engine/cli/stopping_run.h"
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
  std::string until;  // a stopping rule (engine/campaign/stopping.h) when until_given
  bool until_given = false;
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
  const std::optional<campaign::StoppingSpec> stopping = StoppingOrThrow(c, o.until, o.until_given, slice);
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
  Result<campaign::RunSummary> run = RunCampaignWithStopping(c, context, store.get(), options, stopping);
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

}  // namespace

void RegisterCampaignRunCommand(CLI::App& app) {
  CLI::App* campaign = GetOrAddCampaignCommand(app);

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
  run_cmd->add_option("--until", run->until, "Stop at the first batch boundary where RULE holds, e.g. "
                      "\"halfwidth(P(survive), arm=shc) <= 0.01\" (docs/adaptive.md); replaces [stopping] rule")
      ->each([run](const std::string&) { run->until_given = true; });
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
}

}  // namespace shc::cli
