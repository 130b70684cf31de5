#pragma once
/// @file
/// The results store of a campaign (docs/design.md §5–§6): a ResultSink interface that the runner writes
/// FlightRecords to, an in-memory sink for tests, and the SQLite store whose schema is
/// schemas/results.sql (embedded verbatim at build time). Also the order-independent content hash
/// of the flight results and the merge of shards. Batching across threads is in batch_writer.h.
///
/// Error channels: every failure caused by a file or its content (missing, not an shc database,
/// unknown schema version, mismatched campaigns, duplicate flights, an SQLite error) is a Result
/// with Diagnostics naming the file; SHC_CHECK only for misuse of the API.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/common/result.h"
#include "engine/common/schema_version.h"
#include "engine/control/controller_library.h"
#include "engine/shc/flight_record.h"

struct sqlite3;
struct sqlite3_stmt;

namespace shc::io {
class WriterLock;
}

namespace shc::campaign {

/// Schema version written to `PRAGMA user_version`; the only version this build reads
/// (common/schema_version.h has the rule and the migrations).
inline constexpr int kSchemaVersion = kResultsSchemaVersion;
/// `PRAGMA application_id` of an shc results database ("SHC1").
inline constexpr std::int32_t kApplicationId = 0x53484331;

/// The DDL of schemas/results.sql, exactly as the file was when shc was built.
const char* ResultsSchemaSql();

/// Success without a value.
struct Done {};
using Status = Result<Done>;

/// Primary key of a flight row.
struct FlightKey {
  std::int64_t flight_index = 0;
  std::string arm;
  auto operator<=>(const FlightKey&) const = default;
};

/// The `campaign` row: the identity of a campaign.
struct CampaignInfo {
  std::string name;
  std::string spec_text;             ///< the spec file as read
  std::string spec_hash;             ///< hash of the resolved spec
  std::uint64_t seed = 0;            ///< campaign seed
  std::string engine_version;
  std::string git_sha;
  std::string model_hash;
  std::string lnn_hash;
  std::string created_at;            ///< ISO 8601 UTC; "" → the time of SqliteStore::Create
  std::int64_t planned_flights = 0;  ///< flights of the spec (before --shard / --limit)
  std::vector<std::string> arms;
};

/// Diagnostics (naming `file_b`) for every identity field of `b` that differs from `a`: spec_hash,
/// seed, model_hash, lnn_hash, engine_version. Empty if they are the same campaign.
std::vector<Diagnostic> CompareCampaigns(const CampaignInfo& a, const std::string& file_a,
                                         const CampaignInfo& b, const std::string& file_b);

/// Where finished flights go. Rows are staged by Write and become durable together at Commit.
/// Not thread-safe: one writer (BatchWriter's thread) owns a sink.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  /// Stages one row. Fails for a (flight_index, arm) already staged or committed.
  virtual Status Write(const FlightRecord& record) = 0;
  /// Makes every staged row durable at once (one transaction); no-op if nothing is staged.
  virtual Status Commit() = 0;
  /// Keys of the committed rows (what --resume skips). Call only with nothing staged.
  virtual Result<std::set<FlightKey>> CommittedFlights() = 0;
};

/// In-memory sink for tests: committed rows in a map; staged rows dropped by DropStaged().
class MemorySink final : public ResultSink {
 public:
  Status Write(const FlightRecord& record) override;
  Status Commit() override;
  Result<std::set<FlightKey>> CommittedFlights() override;
  /// Forgets the staged rows, as a crash before Commit would.
  void DropStaged() { staged_.clear(); }
  const std::map<FlightKey, FlightRecord>& committed() const { return committed_; }
  int commits() const { return commits_; }

 private:
  std::map<FlightKey, FlightRecord> committed_;
  std::map<FlightKey, FlightRecord> staged_;
  int commits_ = 0;
};

struct StoreOptions {
  /// PRAGMA synchronous = FULL: a committed batch survives power loss, not only kill -9 (NORMAL).
  bool synchronous_full = true;
  /// Only read (hash, report, replay, merge inputs): opened with SQLITE_OPEN_READONLY (immutable
  /// when no writer is live and no -wal is beside it: io::OpenReadOnlyDatabase), so it works
  /// without write permission and leaves no -wal or -shm; no writer lock; Write refused.
  bool read_only = false;
  /// How long to wait for a lock held by another connection [ms].
  int busy_timeout_ms = 10000;
};

/// One campaign's SQLite results database (schemas/results.sql), in WAL mode. A batch is one
/// transaction: Write begins it, Commit ends it; rows not committed when the process dies or the
/// store is destroyed are rolled back, whole. Not thread-safe (one connection, one owner).
///
/// One writer per database: a store that may write holds the database's io::WriterLock for its
/// lifetime (shared by every store of the process on that database), so a second process that
/// tries to write is refused at once, naming the holder.
class SqliteStore final : public ResultSink {
 public:
  /// Creates a new database at `path` with the schema and the campaign row, under the writer
  /// lock: built in a temporary file beside `path` (recorded in the lock file) and renamed to
  /// `path` without replacing anything, so `path` is either absent or a complete database, also
  /// after a kill at any moment. Fails, leaving nothing behind and touching no file it did not
  /// create, if `path` exists, the lock is held by another process, or `path` cannot be created.
  static Result<std::unique_ptr<SqliteStore>> Create(const std::string& path,
                                                     const CampaignInfo& campaign,
                                                     const StoreOptions& options = {});
  /// Opens an existing database (taking the writer lock unless options.read_only). Fails for a
  /// missing file, one that is not a regular file, a file that is not an shc results database
  /// (not SQLite, or no shc application id), a schema version other than kSchemaVersion (newer,
  /// older or unknown), and a lock held by another process, each with a message naming the file.
  static Result<std::unique_ptr<SqliteStore>> Open(const std::string& path,
                                                   const StoreOptions& options = {});
  ~SqliteStore() override;
  SqliteStore(const SqliteStore&) = delete;
  SqliteStore& operator=(const SqliteStore&) = delete;

  const std::string& path() const { return path_; }
  const CampaignInfo& campaign() const { return campaign_; }

  Status Write(const FlightRecord& record) override;
  Status Commit() override;
  Result<std::set<FlightKey>> CommittedFlights() override;

  /// Every committed row, ordered by (flight_index, arm). Memory grows with the campaign: tests
  /// and small databases only.
  Result<std::vector<FlightRecord>> ReadFlights();
  /// One committed row, std::nullopt if absent (replay).
  Result<std::optional<FlightRecord>> ReadFlight(std::int64_t flight_index, const std::string& arm);
  /// ContentHash of this database's committed flight rows.
  Result<std::string> ContentHash();

 private:
  friend class SqliteControllerStore;
  SqliteStore(std::string path, std::shared_ptr<io::WriterLock> lock, sqlite3* db, StoreOptions options);
  Status Prepare();
  Status LoadCampaign();
  Diagnostic Error(const std::string& what) const;

  std::string path_;
  std::shared_ptr<io::WriterLock> lock_;  // null for a read-only store; released after db_ closes
  sqlite3* db_ = nullptr;
  StoreOptions options_;
  CampaignInfo campaign_;
  std::int64_t campaign_id_ = 0;
  sqlite3_stmt* insert_ = nullptr;
  bool in_transaction_ = false;
};

/// The `synthesis` table of a results database as the controller library's persistent store
/// (control::ControllerStore): a campaign solves each distinct LMI once across processes, shards
/// and resumes, and `shc replay` flies a stored flight with the very designs the run used (a
/// re-solve can differ in the last bits).
///
/// Row: the library key, the bucket as integers in units of 1e-4 (λ̂, ū, clearance; clearance −1 =
/// no obstacle), the model hash (from the key), the LMI objective (NULL unless the design is
/// verified), the certificate margins (JSON) and the whole entry (control::SerializeEntry) in
/// matrices_json. A row is written once (INSERT OR IGNORE: the first design of a key wins).
///
/// Uses its own connection (WAL lets it write between the BatchWriter's short batches, waiting up
/// to StoreOptions::busy_timeout_ms for a lock). Thread-safe: one mutex around the connection.
/// Load never fails loudly: a missing, unreadable or unparsable row is "not stored" and the library
/// solves; a failed Save is kept as error() for the caller to report (the flight goes on), and a
/// row that is present but does not parse as its key's design is listed by corrupt_designs() (a
/// campaign run says it solved it again; replay refuses, since it cannot fly the stored design).
class SqliteControllerStore final : public control::ControllerStore {
 public:
  /// Opens the existing results database at `path` (Open's checks). `read_only`: Save is ignored
  /// (replay must not change the database it checks against).
  static Result<std::unique_ptr<SqliteControllerStore>> Open(const std::string& path, bool read_only,
                                                             const StoreOptions& options = {});
  ~SqliteControllerStore() override;
  SqliteControllerStore(const SqliteControllerStore&) = delete;
  SqliteControllerStore& operator=(const SqliteControllerStore&) = delete;

  std::optional<std::string> Load(const std::string& key) override;
  void Save(const control::LibraryEntry& entry, const std::string& serialized) override;

  /// Rows in the table now.
  Result<std::int64_t> Rows();
  /// The first failure of Save, "" if none.
  std::string error() const;
  /// One message per stored row that Load found corrupt (naming the database, the table and the
  /// key); empty if none.
  std::vector<std::string> corrupt_designs() const;

 private:
  SqliteControllerStore(std::string path, std::unique_ptr<SqliteStore> store, bool read_only);

  std::string path_;
  std::unique_ptr<SqliteStore> store_;  // owns the connection (identity and version checked)
  bool read_only_;
  mutable std::mutex mutex_;
  std::string error_;
  std::vector<std::string> corrupt_;
};

/// Content hash of the flight results of the database at `path`: 16 hex digits of FNV-1a 64
/// over a versioned header with the column names, then every row in (flight_index, arm) order,
/// every column but campaign_id, synthesis_ms and wall_ms. Values are encoded canonically by
/// type: NULL as a tag alone, INTEGER as 8 bytes, REAL by its exact IEEE-754 bits, TEXT with its
/// length (NaN counts as NULL and −0.0 as 0, as SQLite stores them). So the hash depends on the results only, not on insertion order, batch size, thread
/// count, shard split or wall-clock cost. Not cryptographic: it detects accidental differences.
Result<std::string> ContentHash(const std::string& path);

/// The same hash computed from records in memory (any order); equals ContentHash of a database
/// holding exactly these rows.
std::string ContentHashOfRecords(std::vector<FlightRecord> records);

struct MergeSummary {
  int inputs = 0;
  std::int64_t flights = 0;   ///< rows in the output
  std::string content_hash;   ///< ContentHash of the output
};

/// Merges shard databases into a new database `output`. Refuses (all reasons at once, each naming
/// its file): no inputs, an output that exists or is an input, an input given twice, an input
/// Open refuses, campaigns that differ (CompareCampaigns against the first input) and a
/// (flight_index, arm) present in two inputs. The output is built in a temporary file beside it and
/// renamed at the end, so on any error no output (and no temporary) remains. Copies the campaign
/// row of the first input, every flight and trace row, and the union of synthesis and lnn_model.
Result<MergeSummary> Merge(const std::vector<std::string>& inputs, const std::string& output);

}  // namespace shc::campaign
