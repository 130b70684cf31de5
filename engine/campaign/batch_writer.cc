#include "engine/campaign/batch_writer.h"

#include <utility>

#include "engine/common/check.h"

namespace shc::campaign {

BatchWriter::BatchWriter(ResultSink* sink, BatchWriterOptions options)
    : sink_(sink), options_(std::move(options)) {
  SHC_CHECK(sink_ != nullptr) << "BatchWriter needs a sink";
  SHC_CHECK(options_.queue_capacity > 0) << "queue_capacity must be > 0";
  SHC_CHECK(options_.batch_rows > 0) << "batch_rows must be > 0";
  SHC_CHECK(options_.batch_interval.count() > 0) << "batch_interval must be > 0";
  thread_ = std::thread([this] { Run(); });
}

BatchWriter::~BatchWriter() { Close(); }

bool BatchWriter::Push(FlightRecord record) {
  std::unique_lock lock(mutex_);
  not_full_.wait(lock, [&] { return queue_.size() < options_.queue_capacity || failed_ || closing_; });
  if (failed_ || closing_) return false;
  queue_.push_back(std::move(record));
  lock.unlock();
  not_empty_.notify_one();
  return true;
}

Status BatchWriter::Close() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  not_empty_.notify_all();
  not_full_.notify_all();
  if (!joined_) {
    thread_.join();
    joined_ = true;
  }
  std::lock_guard lock(mutex_);
  if (!errors_.empty()) return errors_;
  return Done{};
}

std::int64_t BatchWriter::committed_rows() const {
  std::lock_guard lock(mutex_);
  return committed_rows_;
}

bool BatchWriter::failed() const {
  std::lock_guard lock(mutex_);
  return failed_;
}

void BatchWriter::Run() {
  using Clock = std::chrono::steady_clock;
  std::vector<FlightRecord> chunk;
  std::size_t in_batch = 0;         // rows written to the sink and not yet committed
  Clock::time_point batch_deadline;  // commit due at this time if in_batch > 0
  bool failed = false;

  auto fail = [&](const std::vector<Diagnostic>& errors) {
    failed = true;
    std::lock_guard lock(mutex_);
    if (!failed_) errors_ = errors;
    failed_ = true;
    queue_.clear();  // nobody will write them; unblock producers
    not_full_.notify_all();
  };
  auto commit = [&] {
    if (in_batch == 0) return;
    Status s = sink_->Commit();
    if (!s.ok()) {
      fail(s.errors());
      return;
    }
    {
      std::lock_guard lock(mutex_);
      committed_rows_ += static_cast<std::int64_t>(in_batch);
    }
    if (options_.on_commit) options_.on_commit(in_batch);
    in_batch = 0;
  };

  while (true) {
    bool done = false;
    {
      std::unique_lock lock(mutex_);
      auto ready = [&] { return !queue_.empty() || closing_; };
      if (in_batch > 0) not_empty_.wait_until(lock, batch_deadline, ready);
      else not_empty_.wait(lock, ready);
      // Never take more than completes the current batch, so the writer holds ≤ batch_rows.
      const std::size_t room = options_.batch_rows - in_batch;
      while (!queue_.empty() && chunk.size() < room) {
        chunk.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      done = closing_ && queue_.empty();
    }
    not_full_.notify_all();
    for (FlightRecord& record : chunk) {
      if (failed) break;
      Status s = sink_->Write(record);
      if (!s.ok()) {
        fail(s.errors());
        break;
      }
      if (in_batch++ == 0) batch_deadline = Clock::now() + options_.batch_interval;
    }
    chunk.clear();
    if (in_batch >= options_.batch_rows || (in_batch > 0 && Clock::now() >= batch_deadline) || done ||
        failed) {
      commit();  // on failure, the rows written before it are still committed
    }
    if (done) break;
    if (failed) {
      // Keep draining (and dropping) until Close, so that Push never blocks forever.
      std::unique_lock lock(mutex_);
      not_empty_.wait(lock, [&] { return closing_; });
      break;
    }
  }
}

}  // namespace shc::campaign
