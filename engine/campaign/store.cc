#include "engine/campaign/store.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string_view>
#include <utility>
#include <variant>

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "engine/campaign/flight_row.h"
#include "engine/common/results_schema.h"
#include "engine/common/check.h"
#include "engine/common/hash.h"
#include "engine/common/schema_version.h"
#include "engine/io/read_only_database.h"
#include "engine/io/utc_time.h"
#include "engine/io/writer_lock.h"

namespace shc::campaign {
namespace {

namespace fs = std::filesystem;

// The flight columns, the row codec and the hash encoding are FlightRecord::Visit's (flight_row.h).

// ---- small sqlite helpers -----------------------------------------------------------------------

std::vector<Diagnostic> Errors(const std::string& file, const std::string& rule,
                               const std::string& key = "") {
  return {Diagnostic{file, 0, 0, key, rule}};
}

// "" on success, else SQLite's message.
std::string Exec(sqlite3* db, const char* sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
  if (rc == SQLITE_OK) return "";
  std::string out = message != nullptr ? message : sqlite3_errmsg(db);
  sqlite3_free(message);
  return out;
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      error_ = sqlite3_errmsg(db);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return stmt_ != nullptr; }
  const std::string& error() const { return error_; }
  sqlite3_stmt* get() const { return stmt_; }
  // SQLITE_ROW, SQLITE_DONE or an error (then error() is set).
  int Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc != SQLITE_ROW && rc != SQLITE_DONE) error_ = sqlite3_errmsg(db_);
    return rc;
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string error_;
};

bool QueryInt(sqlite3* db, const char* sql, std::int64_t* out, std::string* error) {
  Statement s(db, sql);
  if (!s.ok()) {
    *error = s.error();
    return false;
  }
  if (s.Step() != SQLITE_ROW) {
    *error = s.error().empty() ? std::string("no result") : s.error();
    return false;
  }
  *out = sqlite3_column_int64(s.get(), 0);
  return true;
}

std::string ColumnText(sqlite3_stmt* s, int i) {
  const unsigned char* text = sqlite3_column_text(s, i);
  return text == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(text),
                                                       static_cast<std::size_t>(sqlite3_column_bytes(s, i)));
}

std::string NowUtc() { return io::UtcNow(); }

// Only for a database this process created (a temporary of Create or Merge): never another's.
void RemoveDatabaseFiles(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
}

// Creates `path` as a new empty file (O_EXCL: fails if anything is there). "" on success.
std::string CreateExclusive(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return std::string("cannot create ") + path + ": " + std::strerror(errno);
  ::close(fd);
  return "";
}

// Renames `from` to `to` unless `to` exists (then EEXIST), with the directory entry made durable.
// "" on success.
std::string RenameNoReplace(const std::string& from, const std::string& to) {
  int rc = ::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE);
  if (rc != 0 && (errno == EINVAL || errno == ENOSYS)) {  // a file system without it: link is exclusive too
    rc = ::link(from.c_str(), to.c_str());
    if (rc == 0) ::unlink(from.c_str());
  }
  if (rc != 0) {
    return errno == EEXIST ? std::string("already exists: a results database is never overwritten")
                           : std::string("cannot rename ") + from + ": " + std::strerror(errno);
  }
  const fs::path dir = fs::path(to).parent_path();
  const int dir_fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return "";
}

// The schema and the campaign row, in one transaction. "" on success.
std::string CreateSchema(sqlite3* db, const CampaignInfo& c) {
  std::string error = Exec(db, "BEGIN IMMEDIATE");
  if (!error.empty()) return error;
  error = Exec(db, ResultsSchemaSql());
  if (error.empty()) {
    Statement s(db,
                "INSERT INTO campaign (id, name, spec_text, spec_hash, seed, engine_version, "
                "git_sha, model_hash, lnn_hash, created_at, planned_flights, arms) "
                "VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)");
    if (!s.ok()) {
      error = s.error();
    } else {
      const std::string created_at = c.created_at.empty() ? NowUtc() : c.created_at;
      const std::string arms = nlohmann::json(c.arms).dump();
      const std::string* texts[] = {&c.name, &c.spec_text, &c.spec_hash};
      for (int k = 0; k < 3; ++k) sqlite3_bind_text(s.get(), k + 1, texts[k]->c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(s.get(), 4, std::bit_cast<std::int64_t>(c.seed));
      const std::string* more[] = {&c.engine_version, &c.git_sha, &c.model_hash, &c.lnn_hash, &created_at};
      for (int k = 0; k < 5; ++k) sqlite3_bind_text(s.get(), k + 5, more[k]->c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_int64(s.get(), 10, c.planned_flights);
      sqlite3_bind_text(s.get(), 11, arms.c_str(), -1, SQLITE_TRANSIENT);
      if (s.Step() != SQLITE_DONE) error = s.error();
    }
  }
  if (!error.empty()) {
    Exec(db, "ROLLBACK");
    return error;
  }
  return Exec(db, "COMMIT");
}

Result<std::string> HashDatabase(sqlite3* db, const std::string& file) {
  Statement s(db, "SELECT " + FlightColumnList(/*hashed_only=*/true) + " FROM flight ORDER BY flight_index, arm");
  if (!s.ok()) return Errors(file, s.error());
  const int columns = sqlite3_column_count(s.get());
  ContentHasher hasher;
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    for (int i = 0; i < columns; ++i) {
      switch (sqlite3_column_type(s.get(), i)) {
        case SQLITE_NULL: hasher.Null(); break;
        case SQLITE_INTEGER: hasher.Integer(sqlite3_column_int64(s.get(), i)); break;
        case SQLITE_FLOAT: hasher.Real(sqlite3_column_double(s.get(), i)); break;
        case SQLITE_TEXT: hasher.Text(ColumnText(s.get(), i)); break;
        default: {
          const void* blob = sqlite3_column_blob(s.get(), i);
          const int size = sqlite3_column_bytes(s.get(), i);
          hasher.Blob(std::string_view(static_cast<const char*>(blob), static_cast<std::size_t>(size)));
        }
      }
    }
    hasher.EndRow();
  }
  if (rc != SQLITE_DONE) return Errors(file, s.error());
  return hasher.Finish();
}

}  // namespace

const char* ResultsSchemaSql() { return shc::internal::kResultsSchemaSql; }

std::vector<Diagnostic> CompareCampaigns(const CampaignInfo& a, const std::string& file_a,
                                         const CampaignInfo& b, const std::string& file_b) {
  std::vector<Diagnostic> out;
  auto compare = [&](const char* key, const std::string& va, const std::string& vb) {
    if (va != vb) {
      out.push_back(Diagnostic{file_b, 0, 0, std::string("campaign.") + key,
                               "differs from " + file_a + " ('" + vb + "' vs '" + va +
                                   "'): not the same campaign"});
    }
  };
  compare("spec_hash", a.spec_hash, b.spec_hash);
  compare("seed", std::to_string(a.seed), std::to_string(b.seed));
  compare("model_hash", a.model_hash, b.model_hash);
  compare("lnn_hash", a.lnn_hash, b.lnn_hash);
  compare("engine_version", a.engine_version, b.engine_version);
  return out;
}

// ---- MemorySink ---------------------------------------------------------------------------------

Status MemorySink::Write(const FlightRecord& record) {
  FlightKey key{record.flight_index, record.arm};
  if (committed_.count(key) != 0 || staged_.count(key) != 0) {
    return Errors("", "flight " + std::to_string(key.flight_index) + " (" + key.arm + ") is already stored");
  }
  staged_.emplace(std::move(key), record);
  return Done{};
}

Status MemorySink::Commit() {
  if (staged_.empty()) return Done{};
  committed_.merge(staged_);
  staged_.clear();
  ++commits_;
  return Done{};
}

Result<std::set<FlightKey>> MemorySink::CommittedFlights() {
  SHC_CHECK(staged_.empty()) << "CommittedFlights with " << staged_.size() << " rows staged";
  std::set<FlightKey> keys;
  for (const auto& [key, record] : committed_) keys.insert(key);
  return keys;
}

// ---- SqliteStore --------------------------------------------------------------------------------

SqliteStore::SqliteStore(std::string path, std::shared_ptr<io::WriterLock> lock, sqlite3* db, StoreOptions options)
    : path_(std::move(path)), lock_(std::move(lock)), db_(db), options_(options) {}

SqliteStore::~SqliteStore() {
  if (in_transaction_) Exec(db_, "ROLLBACK");
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
}

Diagnostic SqliteStore::Error(const std::string& what) const { return Diagnostic{path_, 0, 0, "", what}; }

namespace {

// The schema and the campaign row in the new file `temp` (created by this process), closed
// again, so that only `temp` itself remains (closing the last WAL connection removes -wal and
// -shm). "" on success.
std::string BuildDatabase(const std::string& temp, const CampaignInfo& campaign, const StoreOptions& options) {
  std::string error = CreateExclusive(temp);
  if (!error.empty()) return error;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(temp.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    error = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return error;
  }
  sqlite3_busy_timeout(db, options.busy_timeout_ms);
  error = Exec(db, "PRAGMA journal_mode = WAL");  // not inside a transaction
  if (error.empty()) error = Exec(db, options.synchronous_full ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
  if (error.empty()) error = CreateSchema(db, campaign);
  if (sqlite3_close(db) != SQLITE_OK && error.empty()) error = "cannot close the new database";
  return error;
}

}  // namespace

Result<std::unique_ptr<SqliteStore>> SqliteStore::Create(const std::string& path,
                                                         const CampaignInfo& campaign,
                                                         const StoreOptions& options) {
  SHC_CHECK(!options.read_only) << "Create needs write access";
  if (path.empty()) return Errors(path, "the database path is empty");
  // The lock first: the existence check and the creation below cannot race another shc.
  Result<std::shared_ptr<io::WriterLock>> lock = io::WriterLock::Acquire(path);
  if (!lock.ok()) return lock.errors();
  std::error_code ec;
  if (fs::exists(fs::symlink_status(path, ec))) return Errors(path, "already exists: a results database is never overwritten");
  // Built under a temporary name recorded in the lock file and renamed into place whole: a kill
  // at any moment leaves `path` absent (the next writer removes the recorded temporary) or complete.
  const std::string temp = lock.value()->BeginCreate();
  std::string error = BuildDatabase(temp, campaign, options);
  if (error.empty()) error = RenameNoReplace(temp, path);
  if (!error.empty()) {
    RemoveDatabaseFiles(temp);  // created by this call (O_EXCL), never anyone else's
    lock.value()->EndCreate();
    return Errors(path, error.rfind("already exists", 0) == 0 ? error : "cannot create the results database: " + error);
  }
  lock.value()->EndCreate();
  return Open(path, options);
}

Result<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& path, const StoreOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return Errors(path, "no such file");
  if (fs::is_directory(path, ec)) return Errors(path, "is a directory, not a results database");
  if (!fs::is_regular_file(path, ec)) return Errors(path, "is not a regular file, not a results database");
  std::shared_ptr<io::WriterLock> lock;
  sqlite3* db = nullptr;
  if (options.read_only) {
    std::string error;
    db = io::OpenReadOnlyDatabase(path, &error);
    if (db == nullptr) return Errors(path, error);
  } else {
    // Before anything could be written: a second writer is refused here, at once.
    Result<std::shared_ptr<io::WriterLock>> acquired = io::WriterLock::Acquire(path);
    if (!acquired.ok()) return acquired.errors();
    lock = std::move(acquired).value();
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      const std::string error = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close(db);
      return Errors(path, "cannot open: " + error);
    }
  }
  std::unique_ptr<SqliteStore> store(new SqliteStore(path, std::move(lock), db, options));
  sqlite3_busy_timeout(db, options.busy_timeout_ms);

  // Identity before anything that could write to a file that is not ours.
  std::int64_t application_id = 0;
  std::string error;
  if (!QueryInt(db, "PRAGMA application_id", &application_id, &error)) {
    return Errors(path, "not an shc results database (" + error + ")");
  }
  if (application_id != kApplicationId) {
    return Errors(path, "not an shc results database (application_id " + std::to_string(application_id) +
                            ", expected " + std::to_string(kApplicationId) + ")");
  }
  std::int64_t version = 0;
  if (!QueryInt(db, "PRAGMA user_version", &version, &error)) return Errors(path, "cannot read the schema version: " + error);
  const std::string version_problem = SchemaVersionProblem(version, path);
  if (!version_problem.empty()) return Errors(path, version_problem, "user_version");
  if (!options.read_only) {
    error = Exec(db, "PRAGMA journal_mode = WAL");
    if (error.empty()) error = Exec(db, options.synchronous_full ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
    if (error.empty()) error = Exec(db, "PRAGMA foreign_keys = ON");
    if (!error.empty()) return Errors(path, "cannot configure the database: " + error);
  }
  Status loaded = store->LoadCampaign();
  if (!loaded.ok()) return loaded.errors();
  if (!options.read_only) {
    Status prepared = store->Prepare();
    if (!prepared.ok()) return prepared.errors();
  }
  return store;
}

Status SqliteStore::LoadCampaign() {
  Statement s(db_,
              "SELECT id, name, spec_text, spec_hash, seed, engine_version, git_sha, model_hash, "
              "lnn_hash, created_at, planned_flights, arms FROM campaign");
  if (!s.ok()) return std::vector<Diagnostic>{Error("cannot read the campaign row: " + s.error())};
  int rows = 0;
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    ++rows;
    sqlite3_stmt* q = s.get();
    campaign_id_ = sqlite3_column_int64(q, 0);
    campaign_.name = ColumnText(q, 1);
    campaign_.spec_text = ColumnText(q, 2);
    campaign_.spec_hash = ColumnText(q, 3);
    campaign_.seed = std::bit_cast<std::uint64_t>(sqlite3_column_int64(q, 4));
    campaign_.engine_version = ColumnText(q, 5);
    campaign_.git_sha = ColumnText(q, 6);
    campaign_.model_hash = ColumnText(q, 7);
    campaign_.lnn_hash = ColumnText(q, 8);
    campaign_.created_at = ColumnText(q, 9);
    campaign_.planned_flights = sqlite3_column_int64(q, 10);
    const nlohmann::json arms = nlohmann::json::parse(ColumnText(q, 11), nullptr, false);
    campaign_.arms.clear();
    bool arms_ok = arms.is_array();
    if (arms_ok) {
      for (const auto& a : arms) {
        if (!a.is_string()) arms_ok = false;
        else campaign_.arms.push_back(a.get<std::string>());
      }
    }
    if (!arms_ok) return std::vector<Diagnostic>{Diagnostic{path_, 0, 0, "campaign.arms", "must be a JSON array of names"}};
  }
  if (rc != SQLITE_DONE) return std::vector<Diagnostic>{Error("cannot read the campaign row: " + s.error())};
  if (rows != 1) {
    return std::vector<Diagnostic>{Diagnostic{path_, 0, 0, "campaign",
                                              "must hold exactly one row (has " + std::to_string(rows) + ")"}};
  }
  return Done{};
}

Status SqliteStore::Prepare() {
  const std::string sql = FlightInsertSql();
  if (sqlite3_prepare_v3(db_, sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &insert_, nullptr) != SQLITE_OK) {
    return std::vector<Diagnostic>{Error(std::string("cannot prepare the flight insert: ") + sqlite3_errmsg(db_))};
  }
  return Done{};
}

Status SqliteStore::Write(const FlightRecord& record) {
  SHC_CHECK(!options_.read_only) << "Write on a read-only store " << path_;
  const std::string row = "flight " + std::to_string(record.flight_index) + " (" + record.arm + ")";
  // A NaN is stored as NULL (flight_row.h), which a NOT NULL column refuses: say which and why.
  const std::vector<SqlValue> values = FlightRowValues(record);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (FlightColumns()[i].not_null && std::holds_alternative<std::monostate>(values[i])) {
      return std::vector<Diagnostic>{Diagnostic{path_, 0, 0, "flight." + FlightColumns()[i].name, row + ": is NaN"}};
    }
  }
  if (!in_transaction_) {
    const std::string error = Exec(db_, "BEGIN IMMEDIATE");
    if (!error.empty()) return std::vector<Diagnostic>{Error("cannot begin a batch: " + error)};
    in_transaction_ = true;
  }
  sqlite3_bind_int64(insert_, 1, campaign_id_);
  BindFlightRow(insert_, 2, values);
  const int rc = sqlite3_step(insert_);
  const int extended = sqlite3_extended_errcode(db_);
  const std::string message = sqlite3_errmsg(db_);
  sqlite3_reset(insert_);
  sqlite3_clear_bindings(insert_);
  if (rc == SQLITE_DONE) return Done{};
  if (extended == SQLITE_CONSTRAINT_PRIMARYKEY) {
    return std::vector<Diagnostic>{Error(row + " is already stored")};
  }
  return std::vector<Diagnostic>{Error("cannot store " + row + ": " + message)};
}

Status SqliteStore::Commit() {
  if (!in_transaction_) return Done{};
  const std::string error = Exec(db_, "COMMIT");
  if (!error.empty()) return std::vector<Diagnostic>{Error("cannot commit the batch: " + error)};
  in_transaction_ = false;
  return Done{};
}

Result<std::set<FlightKey>> SqliteStore::CommittedFlights() {
  SHC_CHECK(!in_transaction_) << "CommittedFlights during an open batch of " << path_;
  Statement s(db_, "SELECT flight_index, arm FROM flight");
  if (!s.ok()) return std::vector<Diagnostic>{Error(s.error())};
  std::set<FlightKey> keys;
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) keys.insert(FlightKey{sqlite3_column_int64(s.get(), 0), ColumnText(s.get(), 1)});
  if (rc != SQLITE_DONE) return std::vector<Diagnostic>{Error(s.error())};
  return keys;
}

Result<std::vector<FlightRecord>> SqliteStore::ReadFlights() {
  Statement s(db_, "SELECT " + FlightColumnList() + " FROM flight ORDER BY flight_index, arm");
  if (!s.ok()) return std::vector<Diagnostic>{Error(s.error())};
  std::vector<FlightRecord> out;
  int rc;
  while ((rc = s.Step()) == SQLITE_ROW) {
    Result<FlightRecord> r = ReadFlightRow(s.get(), path_);
    if (!r.ok()) return r.errors();
    out.push_back(std::move(r).value());
  }
  if (rc != SQLITE_DONE) return std::vector<Diagnostic>{Error(s.error())};
  return out;
}

Result<std::optional<FlightRecord>> SqliteStore::ReadFlight(std::int64_t flight_index, const std::string& arm) {
  Statement s(db_, "SELECT " + FlightColumnList() + " FROM flight WHERE flight_index = ?1 AND arm = ?2");
  if (!s.ok()) return std::vector<Diagnostic>{Error(s.error())};
  sqlite3_bind_int64(s.get(), 1, flight_index);
  sqlite3_bind_text(s.get(), 2, arm.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = s.Step();
  if (rc == SQLITE_DONE) return std::optional<FlightRecord>{};
  if (rc != SQLITE_ROW) return std::vector<Diagnostic>{Error(s.error())};
  Result<FlightRecord> r = ReadFlightRow(s.get(), path_);
  if (!r.ok()) return r.errors();
  return std::optional<FlightRecord>(std::move(r).value());
}

Result<std::string> SqliteStore::ContentHash() {
  // A row whose required value is NULL (possible only in a file whose schema was edited) is
  // refused, as merge and replay refuse it, rather than hashed as if it were a result.
  for (const char* table : {"campaign", "flight"}) {
    const std::string tampered = io::NullInRequiredColumns(db_, ResultsSchemaSql(), table);
    if (!tampered.empty()) return Errors(path_, tampered, table);
  }
  return HashDatabase(db_, path_);
}

// ---- content hash -------------------------------------------------------------------------------

Result<std::string> ContentHash(const std::string& path) {
  StoreOptions options;
  options.read_only = true;
  Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(path, options);
  if (!store.ok()) return store.errors();
  return store.value()->ContentHash();
}

std::string ContentHashOfRecords(std::vector<FlightRecord> records) {
  std::sort(records.begin(), records.end(), [](const FlightRecord& a, const FlightRecord& b) {
    return FlightKey{a.flight_index, a.arm} < FlightKey{b.flight_index, b.arm};
  });
  ContentHasher hasher;
  const std::vector<FlightColumn>& columns = FlightColumns();
  for (const FlightRecord& r : records) {
    const std::vector<SqlValue> values = FlightRowValues(r);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (columns[i].hashed) hasher.Value(values[i]);
    }
    hasher.EndRow();
  }
  return hasher.Finish();
}

// ---- merge --------------------------------------------------------------------------------------

namespace {

// Copies one attached input ("src") into main, or only records duplicates if `copy` is false.
// Appends a diagnostic per duplicate (up to kMaxListed per input).
std::string MergeOne(sqlite3* db, std::int64_t campaign_id, int file_no,
                     const std::vector<std::string>& inputs, bool copy, std::vector<Diagnostic>* errors) {
  // Enough duplicate keys to see the pattern; the count says the rest.
  constexpr int kMaxListed = 5;
  const std::string& file = inputs[static_cast<std::size_t>(file_no)];
  std::string error = Exec(db, "BEGIN IMMEDIATE");
  if (!error.empty()) return error;
  {
    Statement dup(db,
                  "SELECT s.flight_index, s.arm, o.file_no FROM src.flight AS s JOIN temp.origin AS o "
                  "ON o.flight_index = s.flight_index AND o.arm = s.arm ORDER BY s.flight_index, s.arm");
    if (!dup.ok()) error = dup.error();
    int listed = 0, total = 0, rc;
    while (error.empty() && (rc = dup.Step()) == SQLITE_ROW) {
      ++total;
      if (listed < kMaxListed) {
        ++listed;
        const auto other = static_cast<std::size_t>(sqlite3_column_int64(dup.get(), 2));
        errors->push_back(Diagnostic{file, 0, 0, "flight",
                                     "flight " + std::to_string(sqlite3_column_int64(dup.get(), 0)) + " (" +
                                         ColumnText(dup.get(), 1) + ") is also in " + inputs[other] +
                                         ": merge refuses duplicate flights"});
      }
    }
    if (error.empty() && !dup.error().empty()) error = dup.error();
    if (total > listed) {
      errors->push_back(Diagnostic{file, 0, 0, "flight",
                                   "... and " + std::to_string(total - listed) + " more duplicate flights"});
    }
    if (total > 0) copy = false;
  }
  if (error.empty()) {
    Statement origin(db, "INSERT OR IGNORE INTO temp.origin SELECT flight_index, arm, ?1 FROM src.flight");
    if (!origin.ok()) error = origin.error();
    else {
      sqlite3_bind_int(origin.get(), 1, file_no);
      if (origin.Step() != SQLITE_DONE) error = origin.error();
    }
  }
  if (error.empty() && copy) {
    Statement flights(db, "INSERT INTO main.flight (campaign_id, " + FlightColumnList() + ") SELECT ?1, " +
                              FlightColumnList() + " FROM src.flight");
    if (!flights.ok()) error = flights.error();
    else {
      sqlite3_bind_int64(flights.get(), 1, campaign_id);
      if (flights.Step() != SQLITE_DONE) error = flights.error();
    }
    for (const char* sql : {"INSERT INTO main.trace (flight_index, arm, signal, t_s, value) "
                            "SELECT flight_index, arm, signal, t_s, value FROM src.trace",
                            "INSERT OR IGNORE INTO main.synthesis SELECT * FROM src.synthesis",
                            "INSERT OR IGNORE INTO main.lnn_model SELECT * FROM src.lnn_model"}) {
      if (error.empty()) error = Exec(db, sql);
    }
  }
  if (!error.empty()) {
    Exec(db, "ROLLBACK");
    return error;
  }
  return Exec(db, "COMMIT");
}

}  // namespace

Result<MergeSummary> Merge(const std::vector<std::string>& inputs, const std::string& output) {
  std::vector<Diagnostic> errors;
  std::error_code ec;
  if (inputs.empty()) errors.push_back(Diagnostic{"", 0, 0, "inputs", "at least one input database is required"});
  if (output.empty()) errors.push_back(Diagnostic{"", 0, 0, "-o", "an output path is required"});
  else if (fs::exists(output, ec)) {
    errors.push_back(Diagnostic{output, 0, 0, "-o", "already exists: merge never overwrites (remove it first)"});
  }
  std::vector<CampaignInfo> campaigns(inputs.size());
  std::vector<bool> opened(inputs.size(), false);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (inputs[i] == inputs[j] || fs::equivalent(inputs[i], inputs[j], ec)) {
        errors.push_back(Diagnostic{inputs[i], 0, 0, "inputs", "is given twice (also as " + inputs[j] + ")"});
      }
    }
    StoreOptions options;
    options.read_only = true;
    Result<std::unique_ptr<SqliteStore>> store = SqliteStore::Open(inputs[i], options);
    if (!store.ok()) {
      errors.insert(errors.end(), store.errors().begin(), store.errors().end());
      continue;
    }
    campaigns[i] = store.value()->campaign();
    opened[i] = true;
  }
  for (std::size_t i = 1; i < inputs.size(); ++i) {
    if (!opened[0] || !opened[i]) continue;
    const std::vector<Diagnostic> d = CompareCampaigns(campaigns[0], inputs[0], campaigns[i], inputs[i]);
    errors.insert(errors.end(), d.begin(), d.end());
  }
  if (!errors.empty()) return errors;

  static std::atomic<int> counter{0};
  const std::string tmp = output + ".merge-tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  sqlite3* db = nullptr;
  bool created = false;  // only a temporary this call created is ever removed
  auto fail = [&](const std::string& what) -> Result<MergeSummary> {
    sqlite3_close(db);
    if (created) RemoveDatabaseFiles(tmp);
    if (!what.empty()) errors.push_back(Diagnostic{output, 0, 0, "", "merge failed: " + what});
    return errors;
  };
  if (const std::string e = CreateExclusive(tmp); !e.empty()) return fail(e);
  created = true;
  if (sqlite3_open_v2(tmp.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) {
    return fail(db != nullptr ? sqlite3_errmsg(db) : "out of memory");
  }
  std::string error = CreateSchema(db, campaigns[0]);
  if (error.empty()) error = Exec(db, "CREATE TEMP TABLE origin (flight_index INTEGER, arm TEXT, file_no INTEGER, "
                                      "PRIMARY KEY (flight_index, arm))");
  std::int64_t campaign_id = 0;
  if (error.empty()) QueryInt(db, "SELECT id FROM campaign", &campaign_id, &error);
  for (std::size_t i = 0; i < inputs.size() && error.empty(); ++i) {
    Statement attach(db, "ATTACH DATABASE ?1 AS src");
    if (!attach.ok()) {
      error = attach.error();
      break;
    }
    // Read-only (immutable where safe): an input is never written and gets no -wal or -shm.
    const std::string uri = io::ReadOnlyDatabaseUri(inputs[i]);
    sqlite3_bind_text(attach.get(), 1, uri.c_str(), -1, SQLITE_TRANSIENT);
    if (attach.Step() != SQLITE_DONE) {
      error = inputs[i] + ": cannot attach: " + attach.error();
      break;
    }
    error = MergeOne(db, campaign_id, static_cast<int>(i), inputs, errors.empty(), &errors);
    const std::string detach = Exec(db, "DETACH DATABASE src");
    if (error.empty()) error = detach;
  }
  if (!error.empty() || !errors.empty()) return fail(error);

  Result<std::string> hash = HashDatabase(db, output);
  if (!hash.ok()) {
    errors = hash.errors();
    return fail("");
  }
  std::int64_t flights = 0;
  if (!QueryInt(db, "SELECT COUNT(*) FROM flight", &flights, &error)) return fail(error);
  if (sqlite3_close(db) != SQLITE_OK) return fail("cannot close the temporary database");
  db = nullptr;
  if (const std::string e = RenameNoReplace(tmp, output); !e.empty()) return fail(e);
  MergeSummary summary;
  summary.inputs = static_cast<int>(inputs.size());
  summary.flights = flights;
  summary.content_hash = hash.value();
  return summary;
}

// ---- the synthesis table --------------------------------------------------------------------------

namespace {

// Bucket value in units of 1e-4 (the key prints them with 4 decimals); −1 for "no obstacle".
std::int64_t BucketUnits(double v) { return std::isfinite(v) ? std::llround(v * 1e4) : -1; }

// "model=<hash>;..." → "<hash>".
std::string ModelHashOfKey(const std::string& key) {
  constexpr std::string_view kPrefix = "model=";
  if (key.rfind(kPrefix, 0) != 0) return "";
  const std::size_t end = key.find(';');
  return key.substr(kPrefix.size(), end == std::string::npos ? std::string::npos : end - kPrefix.size());
}

}  // namespace

SqliteControllerStore::SqliteControllerStore(std::string path, std::unique_ptr<SqliteStore> store,
                                             bool read_only)
    : path_(std::move(path)), store_(std::move(store)), read_only_(read_only) {}

SqliteControllerStore::~SqliteControllerStore() = default;

Result<std::unique_ptr<SqliteControllerStore>> SqliteControllerStore::Open(const std::string& path,
                                                                           bool read_only,
                                                                           const StoreOptions& options) {
  StoreOptions o = options;
  o.read_only = read_only;
  Result<std::unique_ptr<SqliteStore>> opened = SqliteStore::Open(path, o);
  if (!opened.ok()) return opened.errors();
  return std::unique_ptr<SqliteControllerStore>(
      new SqliteControllerStore(path, std::move(opened).value(), read_only));
}

std::optional<std::string> SqliteControllerStore::Load(const std::string& key) {
  std::lock_guard lock(mutex_);
  Statement s(store_->db_, "SELECT matrices_json FROM synthesis WHERE key = ?1");
  if (!s.ok()) return std::nullopt;
  sqlite3_bind_text(s.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
  if (s.Step() != SQLITE_ROW) return std::nullopt;
  std::string text = ColumnText(s.get(), 0);
  // A row that is there but is not this key's design is reported, not silently solved again.
  const std::optional<control::LibraryEntry> parsed = control::ParseEntry(text);
  if (!parsed || parsed->key != key) {
    corrupt_.push_back(path_ + ": synthesis row '" + key + "': matrices_json is corrupt (" +
                       (parsed ? "it holds the design of '" + parsed->key + "'" : std::string("does not parse")) +
                       ")");
    return std::nullopt;
  }
  return text;
}

void SqliteControllerStore::Save(const control::LibraryEntry& entry, const std::string& serialized) {
  if (read_only_) return;
  std::lock_guard lock(mutex_);
  Statement s(store_->db_,
              "INSERT OR IGNORE INTO synthesis (key, actuator, lambda_bucket, bias_bucket, "
              "clearance_bucket, model_hash, objective, margins_json, matrices_json, created_at) "
              "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  std::string error = s.error();
  if (s.ok()) {
    const std::string model_hash = ModelHashOfKey(entry.key);
    const std::string margins = control::SerializeCertificate(entry.result.certificate);
    const std::string created_at = NowUtc();
    sqlite3_bind_text(s.get(), 1, entry.key.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(s.get(), 2, entry.bucket.actuator);
    sqlite3_bind_int64(s.get(), 3, BucketUnits(entry.bucket.effectiveness));
    sqlite3_bind_int64(s.get(), 4, BucketUnits(entry.bucket.bias));
    sqlite3_bind_int64(s.get(), 5, BucketUnits(entry.bucket.clearance_m));
    sqlite3_bind_text(s.get(), 6, model_hash.c_str(), -1, SQLITE_TRANSIENT);
    if (entry.ok() && std::isfinite(entry.result.objective)) {
      sqlite3_bind_double(s.get(), 7, entry.result.objective);
    } else {
      sqlite3_bind_null(s.get(), 7);
    }
    sqlite3_bind_text(s.get(), 8, margins.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s.get(), 9, serialized.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s.get(), 10, created_at.c_str(), -1, SQLITE_TRANSIENT);
    if (s.Step() != SQLITE_DONE) error = s.error();
  }
  if (!error.empty() && error_.empty()) {
    error_ = path_ + ": cannot store the design '" + entry.key + "' in the synthesis table: " + error;
  }
}

Result<std::int64_t> SqliteControllerStore::Rows() {
  std::lock_guard lock(mutex_);
  std::int64_t n = 0;
  std::string error;
  if (!QueryInt(store_->db_, "SELECT COUNT(*) FROM synthesis", &n, &error)) return Errors(path_, error);
  return n;
}

std::string SqliteControllerStore::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

std::vector<std::string> SqliteControllerStore::corrupt_designs() const {
  std::lock_guard lock(mutex_);
  return corrupt_;
}

}  // namespace shc::campaign
