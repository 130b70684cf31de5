// BatchWriter: every row exactly once under concurrent producers, bounded memory (back-pressure),
// time-based commits, failure propagation; kill -9 of a writing process leaves only whole batches.

#include "engine/campaign/batch_writer.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "tests/campaign/store_test_support.h"
#include "tests/support/run_command.h"

namespace shc::campaign {
namespace {

using namespace std::chrono_literals;
using test::MakeRecord;
using test::RawQuery;
using test::TestCampaign;

TEST(BatchWriterTest, ConcurrentProducersWriteEveryRowExactlyOnce) {
  const std::string dir = shc::test::FreshDirectory("batch_concurrent");
  const std::string path = dir + "/a.sqlite";
  constexpr int kProducers = 4;
  constexpr int kPerProducer = 300;
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(path, TestCampaign());
  ASSERT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
  std::atomic<std::int64_t> reported{0};
  BatchWriterOptions options;
  options.queue_capacity = 16;
  options.batch_rows = 37;
  options.on_commit = [&](std::size_t rows) { reported += static_cast<std::int64_t>(rows); };
  std::vector<FlightRecord> all;
  {
    BatchWriter writer(store.value().get(), options);
    std::vector<std::thread> producers;
    for (int p = 0; p < kProducers; ++p) {
      producers.emplace_back([&writer, p] {
        for (int i = 0; i < kPerProducer; ++i) {
          // Interleaved indices, both arms: producers race on neighbouring keys.
          const std::int64_t index = static_cast<std::int64_t>(i) * kProducers + p;
          EXPECT_TRUE(writer.Push(MakeRecord(index, i % 2 == 0 ? "shc" : "no_ftc")));
        }
      });
    }
    for (std::thread& t : producers) t.join();
    Status closed = writer.Close();
    ASSERT_TRUE(closed.ok()) << FormatDiagnostics(closed.errors());
    EXPECT_EQ(writer.committed_rows(), kProducers * kPerProducer);
  }
  EXPECT_EQ(reported.load(), kProducers * kPerProducer);
  for (int p = 0; p < kProducers; ++p) {
    for (int i = 0; i < kPerProducer; ++i) {
      all.push_back(MakeRecord(static_cast<std::int64_t>(i) * kProducers + p, i % 2 == 0 ? "shc" : "no_ftc"));
    }
  }
  EXPECT_EQ(RawQuery(path, "SELECT COUNT(*) FROM flight"), std::to_string(kProducers * kPerProducer));
  EXPECT_EQ(RawQuery(path, "SELECT COUNT(DISTINCT flight_index) FROM flight"), std::to_string(kProducers * kPerProducer));
  EXPECT_EQ(store.value()->ContentHash().value(), ContentHashOfRecords(all));
}

// A sink whose Write waits for a gate: shows that producers block once the queue is full.
class GatedSink : public ResultSink {
 public:
  Status Write(const FlightRecord& record) override {
    std::unique_lock lock(mutex_);
    open_cv_.wait(lock, [&] { return open_; });
    return inner_.Write(record);
  }
  Status Commit() override { return inner_.Commit(); }
  Result<std::set<FlightKey>> CommittedFlights() override { return inner_.CommittedFlights(); }
  void Open() {
    {
      std::lock_guard lock(mutex_);
      open_ = true;
    }
    open_cv_.notify_all();
  }
  MemorySink& inner() { return inner_; }

 private:
  std::mutex mutex_;
  std::condition_variable open_cv_;
  bool open_ = false;
  MemorySink inner_;
};

TEST(BatchWriterTest, ProducersBlockWhenTheQueueIsFull) {
  GatedSink sink;
  BatchWriterOptions options;
  options.queue_capacity = 8;
  options.batch_rows = 4;
  BatchWriter writer(&sink, options);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) {
      if (writer.Push(MakeRecord(i))) ++pushed;
    }
  });
  // The event: the queue is full (fails if the producer never gets there). Then a little longer, in
  // which a producer that did not block would overrun; that wait can hide a bug, never fail a run.
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (pushed.load() < static_cast<int>(options.queue_capacity) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(50ms);
  // At most the queue plus the chunk the writer took (≤ batch_rows) are held: memory is bounded.
  EXPECT_LE(pushed.load(), static_cast<int>(options.queue_capacity + options.batch_rows));
  EXPECT_GE(pushed.load(), static_cast<int>(options.queue_capacity));
  sink.Open();
  producer.join();
  ASSERT_TRUE(writer.Close().ok());
  EXPECT_EQ(pushed.load(), 100);
  EXPECT_EQ(sink.inner().committed().size(), 100u);
  EXPECT_EQ(sink.inner().commits(), 25);  // 100 rows in batches of exactly 4
}

TEST(BatchWriterTest, CommitsAfterTheIntervalWithoutFillingABatch) {
  MemorySink sink;
  BatchWriterOptions options;
  options.batch_rows = 1000;
  options.batch_interval = 30ms;
  BatchWriter writer(&sink, options);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(writer.Push(MakeRecord(i)));
  const auto deadline = std::chrono::steady_clock::now() + 5s;  // generous for a loaded machine
  while (writer.committed_rows() < 3 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(writer.committed_rows(), 3);
  ASSERT_TRUE(writer.Close().ok());
  EXPECT_TRUE(writer.Close().ok()) << "Close is idempotent";
}

TEST(BatchWriterTest, ASinkErrorStopsTheWriterAndIsReported) {
  const std::string dir = shc::test::FreshDirectory("batch_error");
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Create(dir + "/a.sqlite", TestCampaign());
  ASSERT_TRUE(store.ok());
  BatchWriterOptions options;
  options.batch_rows = 2;
  BatchWriter writer(store.value().get(), options);
  ASSERT_TRUE(writer.Push(MakeRecord(1)));
  ASSERT_TRUE(writer.Push(MakeRecord(1)));  // duplicate: a runner bug the store refuses
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!writer.failed() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_TRUE(writer.failed());
  EXPECT_FALSE(writer.Push(MakeRecord(2)));
  Status closed = writer.Close();
  ASSERT_FALSE(closed.ok());
  EXPECT_NE(FormatDiagnostics(closed.errors()).find("flight 1 (shc) is already stored"), std::string::npos);
  EXPECT_EQ(store.value()->CommittedFlights().value().size(), 1u) << "rows before the error are committed";
}

// A child process writes batches of kBatch consecutive flights through a BatchWriter and reports
// each commit on a pipe; the parent kills it with SIGKILL at a moment that varies per round, then
// checks that only whole batches remain, the database is intact, and a resume completes it.
TEST(BatchWriterTest, KillDashNineLeavesOnlyWholeCommittedBatches) {
  constexpr std::size_t kBatch = 25;
  constexpr std::int64_t kFlights = 200000;        // far more than the child gets to write
  constexpr int kCommitsBeforeKill[] = {2, 5, 9};  // three kills at different moments
  constexpr int kExtraDelayUs[] = {0, 700, 2300};  // and at different phases of a batch
  const std::string dir = shc::test::FreshDirectory("batch_kill");
  const std::string path = dir + "/a.sqlite";
  { ASSERT_TRUE(SqliteStore::Create(path, TestCampaign()).ok()); }

  std::int64_t previous = 0;
  for (int round = 0; round < 3; ++round) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::close(fds[0]);
      Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
      if (!store.ok()) ::_exit(3);
      Result<std::set<FlightKey>> done = store.value()->CommittedFlights();
      if (!done.ok()) ::_exit(4);
      BatchWriterOptions options;
      options.batch_rows = kBatch;
      options.on_commit = [fd = fds[1]](std::size_t) {
        const char byte = 'c';
        if (::write(fd, &byte, 1) != 1) ::_exit(5);
      };
      BatchWriter writer(store.value().get(), options);
      for (std::int64_t i = 0; i < kFlights; ++i) {
        if (done.value().count(FlightKey{i, "shc"}) == 0) writer.Push(MakeRecord(i));
      }
      (void)writer.Close();
      ::_exit(0);
    }
    ::close(fds[1]);
    int commits = 0;
    char byte;
    while (commits < kCommitsBeforeKill[round] && ::read(fds[0], &byte, 1) == 1) ++commits;
    ASSERT_EQ(commits, kCommitsBeforeKill[round]) << "the child stopped early";
    ::usleep(static_cast<useconds_t>(kExtraDelayUs[round]));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "round " << round;
    ::close(fds[0]);

    EXPECT_EQ(RawQuery(path, "PRAGMA integrity_check"), "ok");
    Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
    ASSERT_TRUE(store.ok()) << FormatDiagnostics(store.errors());
    const std::set<FlightKey> keys = store.value()->CommittedFlights().value();
    const auto count = static_cast<std::int64_t>(keys.size());
    EXPECT_EQ(count % static_cast<std::int64_t>(kBatch), 0) << "a partial batch survived the kill";
    EXPECT_GE(count, previous + static_cast<std::int64_t>(kCommitsBeforeKill[round] * kBatch));
    EXPECT_EQ(keys.empty() ? -1 : keys.rbegin()->flight_index, count - 1) << "flights 0..count-1, no gaps";
    std::vector<FlightRecord> expected;
    for (std::int64_t i = 0; i < count; ++i) expected.push_back(MakeRecord(i));
    EXPECT_EQ(store.value()->ContentHash().value(), ContentHashOfRecords(expected)) << "rows intact";
    previous = count;
  }

  // Resume: write what is missing of the first `total` flights; the hash is that of a clean run.
  const std::int64_t total = previous + 40;
  {
    Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path);
    ASSERT_TRUE(store.ok());
    const std::set<FlightKey> done = store.value()->CommittedFlights().value();
    BatchWriter writer(store.value().get(), {});
    for (std::int64_t i = 0; i < total; ++i) {
      if (done.count(FlightKey{i, "shc"}) == 0) {
        ASSERT_TRUE(writer.Push(MakeRecord(i)));
      }
    }
    ASSERT_TRUE(writer.Close().ok());
  }
  std::vector<FlightRecord> expected;
  for (std::int64_t i = 0; i < total; ++i) expected.push_back(MakeRecord(i));
  EXPECT_EQ(ContentHash(path).value(), ContentHashOfRecords(expected));
}

}  // namespace
}  // namespace shc::campaign
