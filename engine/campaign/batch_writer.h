#pragma once
/// @file
/// The single writer of a campaign (docs/design.md §5): TBB workers Push finished FlightRecords into a
/// bounded queue; one std::thread drains it into a ResultSink (normally SqliteStore) and commits a
/// batch every `batch_rows` rows or `batch_interval` after the batch's first row, whichever comes
/// first. A row is durable once its batch commits; a kill loses at most the open batch.
///
/// Memory is bounded whatever the campaign size: at most `queue_capacity` records wait in the
/// queue (Push blocks while it is full: back-pressure on the workers) and the writer holds at most
/// one popped chunk. Every pushed record is written exactly once; the order of rows in the sink
/// follows completion order, which the order-independent content hash ignores.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/campaign/store.h"
#include "engine/shc/flight_record.h"

namespace shc::campaign {

struct BatchWriterOptions {
  std::size_t queue_capacity = 1024;  ///< records waiting at most; Push blocks beyond (> 0)
  std::size_t batch_rows = 256;       ///< commit after this many rows (> 0)
  /// Commit at the latest this long after the first row of a batch (> 0), so a slow campaign
  /// still makes its rows durable regularly.
  std::chrono::milliseconds batch_interval{2000};
  /// Called on the writer thread after each successful commit with the rows it committed (for
  /// progress); must not call back into the BatchWriter.
  std::function<void(std::size_t rows)> on_commit;
};

/// Thread-safety: Push may be called from any number of threads at once; Close from one thread,
/// after the producers are done (a Push racing with Close returns false or is written, never lost
/// silently).
class BatchWriter {
 public:
  /// Starts the writer thread. `sink` must outlive the BatchWriter and is used only by its thread.
  explicit BatchWriter(ResultSink* sink, BatchWriterOptions options = {});
  /// Close()s if not closed yet (errors are then lost: call Close to see them).
  ~BatchWriter();
  BatchWriter(const BatchWriter&) = delete;
  BatchWriter& operator=(const BatchWriter&) = delete;

  /// Queues one record, blocking while the queue is full. Returns false (the record is not
  /// written) once the writer has failed or Close has begun.
  bool Push(FlightRecord record);

  /// Writes what is queued, commits the open batch and joins the thread. Returns the first error
  /// of the sink (rows written before it are committed). Idempotent.
  Status Close();

  /// Rows committed so far (any thread).
  std::int64_t committed_rows() const;
  /// True once a Write or Commit of the sink failed.
  bool failed() const;

 private:
  void Run();

  ResultSink* sink_;
  BatchWriterOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::deque<FlightRecord> queue_;
  bool closing_ = false;
  bool failed_ = false;
  std::vector<Diagnostic> errors_;
  std::int64_t committed_rows_ = 0;
  std::thread thread_;
  bool joined_ = false;
};

}  // namespace shc::campaign
