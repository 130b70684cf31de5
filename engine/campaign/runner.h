#pragma once
/// @file
/// The campaign runner (docs/design.md §5): flies every (flight index, arm) of a campaign on a TBB worker
/// pool and hands the records to one BatchWriter (one writer thread, batched transactions).
///
/// Work: the tasks are the flights of the slice (see Slice) × the spec's arms, visited by
/// tbb::parallel_for over an index range, so nothing per task is materialised; memory is bounded
/// by the writer's queue (Push blocks when it is full: back-pressure) whatever the campaign size.
/// The set of committed keys read for --resume is the only structure that grows with the
/// campaign (a few tens of bytes per committed row).
///
/// Determinism: each task samples its own FlightSpec with SampleFlight (a pure function of the
/// spec and the index) and Fly is a pure function of (context, spec, arm), so the rows — and the
/// content hash — do not depend on the thread count, the shard split or the completion order.
///
/// Failures: any exception thrown while sampling or flying one task becomes a row with outcome
/// `error` and the exception's message; the campaign goes on. A row whose applied parameters
/// (read back from the FlightSpec and from the record's ground truth) differ from the sampled ones
/// is also stored as `error` (docs/metrics.md §4).
///
/// Interruption: when `*stop` becomes true the workers start no new task, the writer commits
/// what finished and RunCampaign returns with `interrupted` set; rerun with resume to finish.

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/campaign/batch_writer.h"
#include "engine/campaign/spec.h"
#include "engine/campaign/store.h"
#include "engine/common/result.h"
#include "engine/shc/flight.h"

namespace shc::campaign {

/// A deterministic slice of a campaign: shard `index` of `count` (1-based) holds the flights
/// with flight_index % count == index − 1 (round robin, so every shard sees every stratum), among
/// the first `limit` flights of the spec (all if absent).
struct Slice {
  int index = 1;
  int count = 1;
  std::optional<std::int64_t> limit;
};

/// Every broken rule of a slice for a spec of `flights` flights (keys "--shard", "--limit").
std::vector<Diagnostic> ValidateSlice(const Slice& slice, std::int64_t flights);
/// The flight indices of a slice, in increasing order: flight_index(p) for p ∈ [0, size).
std::int64_t SliceSize(const Slice& slice, std::int64_t flights);
std::int64_t SliceFlight(const Slice& slice, std::int64_t position);
/// Whether flight `flight_index` belongs to the slice (the inverse of SliceFlight).
bool InSlice(const Slice& slice, std::int64_t flights, std::int64_t flight_index);

struct Progress {
  std::int64_t done = 0;      ///< tasks finished in this run (flown, not skipped)
  std::int64_t total = 0;     ///< tasks this run has to fly (after --resume skips)
  std::int64_t skipped = 0;   ///< tasks already committed (--resume)
  double elapsed_s = 0.0;
  std::map<std::string, std::int64_t> outcomes;  ///< tally by outcome name
};

struct RunOptions {
  int threads = 0;            ///< worker threads (0: TBB's default, all cores)
  bool resume = false;        ///< skip keys the sink has committed (else a committed key is an error)
  Slice slice;
  /// Set by a signal handler; workers start no new task once it is true.
  const std::atomic<bool>* stop = nullptr;
  /// Called at most every `progress_interval_s` from one worker thread, and once at the end.
  std::function<void(const Progress&)> on_progress;
  double progress_interval_s = 0.5;
  BatchWriterOptions writer;
  /// Where retained traces go: the SQLite file of the sink (traces are written through a second
  /// connection, see runner.cc). "" with a trace policy other than none: traces are dropped.
  std::string trace_database;
  /// Flies one task instead of FlyTask (same arguments, same result): the MPI driver
  /// (mpi_runner.h) sends the task to another rank from here. Called concurrently from the
  /// worker threads; tbb::this_task_arena::current_thread_index() names the calling thread's
  /// slot in [0, threads). Empty: FlyTask in this process.
  std::function<FlightResult(std::int64_t index, const ArmDefinition& arm, int trace_every)> fly_task;
};

struct RunSummary {
  std::int64_t tasks = 0;       ///< (flight, arm) pairs of the slice
  std::int64_t skipped = 0;     ///< already committed (resume)
  std::int64_t flown = 0;       ///< flown and handed to the writer in this run
  std::int64_t committed = 0;   ///< rows committed by the writer in this run
  std::int64_t traces = 0;      ///< flights whose trace was retained
  std::map<std::string, std::int64_t> outcomes;
  std::vector<FlightKey> errors;  ///< tasks whose outcome is `error`
  bool interrupted = false;
  double elapsed_s = 0.0;
};

/// Runs the slice of `campaign` into `sink`. Returns diagnostics for an invalid slice and for a
/// failure of the sink (rows committed before it stay committed); numerical trouble and
/// exceptions in flights are rows, not errors.
Result<RunSummary> RunCampaign(const Campaign& campaign, const FlightContext& context, ResultSink* sink,
                               const RunOptions& options);

/// The checks `campaign run` would meet, without flying (`campaign check`): the path geometry as
/// the planner builds it, the design as RunCampaign builds it, and each of the first
/// `max_flights` flights sampled as a task samples it, its FlightSpec checked against the rules of
/// the flight (finite values; a fault inside [0, duration_s) with λ in [0, 1] and bias in [−1, 1]).
/// An exception or a broken rule becomes a diagnostic naming the flight (at most 10 are listed).
struct DryRunResult {
  std::int64_t sampled = 0;  ///< flights sampled: min(spec.flights, max_flights)
  std::vector<Diagnostic> errors;
};
DryRunResult DryRun(const Campaign& campaign, std::int64_t max_flights);

/// One task, exactly as the runner flies it (also used by `shc fly` and `shc replay`): samples
/// flight `index`, flies it in `arm`, fills parameters_json, checks applied == sampled and
/// catches exceptions into an `error` row. `trace_every` > 0 records a decimated trace.
FlightResult FlyTask(const Campaign& campaign, const Design& design, const FlightContext& context,
                     std::int64_t index, const ArmDefinition& arm, int trace_every);

/// FlyTask for an explicit FlightSpec (shc fly --fault ...): `sampled_json` is what was asked.
FlightResult FlySpec(const FlightContext& context, const FlightSpec& flight, const std::string& sampled_json,
                     const ArmDefinition& arm);

/// Whether a trace of this record is kept under `traces`.
bool RetainTrace(const TraceSpec& traces, const FlightRecord& record);

/// The trace as long-format (signal, t, value) rows, the layout of the `trace` table.
struct TraceSample {
  const char* signal;
  double t_s;
  double value;
};
std::vector<TraceSample> TraceSamples(const std::vector<TraceRow>& trace);
/// CSV with one column per signal (t_s first).
std::string TraceCsv(const std::vector<TraceRow>& trace);
/// CSV of a traced flight's planned references and sets (PlannedSet), one row per reference:
/// plan, t_s, index, centre (cx, cy, cz) [m], the reachable slice's shape (r_xx … r_zz, upper
/// triangle) [1/m²], the invariant projection's centre (ix, iy, iz) [m] and shape (s_xx … s_zz).
std::string PlannedSetsCsv(const std::vector<PlannedSet>& sets);

}  // namespace shc::campaign
