#pragma once
/// @file
/// The MPI driver of a campaign (`mpirun -np N shc campaign run SPEC --db OUT --mpi`,
/// docs/SCALING.md). Compiled only with SHC_WITH_MPI (library shc_campaign_mpi); no MPI header is
/// included here.
///
/// Scheme: dynamic hand-out, one SQLite writer. Rank 0 runs the ordinary RunCampaign (runner.h)
/// with one TBB thread per rank and RunOptions::fly_task = RemoteFlyTask: the thread in arena
/// slot 0 flies its task in rank 0, the thread in slot s sends its task to rank s and waits for
/// the serialized FlightResult (record and trace). A rank asks for its next task only when it
/// finished the last one (TBB gives the waiting thread the next index), so cheap flights
/// (lost_control ends early) do not leave ranks idle: a chunk is one (flight, arm) task. Every row
/// goes through rank 0's BatchWriter into the one database, so --resume, --shard, --limit,
/// traces, progress, SIGINT and the content hash are exactly those of the single-process run.
///
/// Failure: when a rank dies, mpirun ends the job; the batches rank 0 committed stay committed
/// and the same command with --resume (under MPI or not, any N) flies only what is missing.

#include <cstdint>
#include <functional>

#include "engine/campaign/runner.h"

namespace shc::campaign {

/// The MPI environment of this process: MPI_Init_thread (MPI_THREAD_SERIALIZED; every MPI call
/// of shc is made under one mutex) in the constructor, MPI_Finalize in the destructor. Throws
/// std::runtime_error if MPI cannot give that thread level. One per process.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  int rank_ = 0;
  int size_ = 1;
};

/// Rank 0: the RunOptions::fly_task of an MPI run over `ranks` ranks (run it with
/// RunOptions::threads = ranks). `campaign` and `context` must outlive the run.
std::function<FlightResult(std::int64_t index, const ArmDefinition& arm, int trace_every)> RemoteFlyTask(
    const Campaign& campaign, const FlightContext& context, int ranks);

/// Rank 0: tells ranks 1 .. ranks−1 that there is no more work (ServeFlights returns). Call it
/// exactly once per run, also when rank 0 fails before or during the run.
void StopWorkers(int ranks);

/// Ranks > 0: flies the tasks rank 0 sends until StopWorkers. `prepare` is called before the first
/// task (it loads the campaign and builds the context; never if rank 0 stops before any task)
/// and must return pointers that stay valid until ServeFlights returns. Returns the tasks flown.
struct WorkerSetup {
  const Campaign* campaign = nullptr;
  const FlightContext* context = nullptr;
};
std::int64_t ServeFlights(const std::function<WorkerSetup()>& prepare);

/// The wire form of a FlightResult (every field, doubles bit for bit) and back; exposed for tests.
std::string SerializeFlightResult(const FlightResult& result);
FlightResult DeserializeFlightResult(const std::string& bytes);

}  // namespace shc::campaign
