#include "engine/io/read_only_database.h"

#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include <sqlite3.h>

#include "engine/io/writer_lock.h"

namespace shc::io {
namespace {

// `path` as an SQLite URI filename (every byte but unreserved ones and '/' percent-encoded).
std::string FileUri(const std::string& path) {
  std::error_code ec;
  const std::string absolute = std::filesystem::absolute(path, ec).string();
  std::string uri = "file:";
  for (const unsigned char c : ec ? path : absolute) {
    const bool plain = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '/' ||
                       c == '-' || c == '_' || c == '.' || c == '~';
    if (plain) {
      uri += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      uri += hex;
    }
  }
  return uri;
}

std::string Text(sqlite3_stmt* s, int i) {
  const unsigned char* t = sqlite3_column_text(s, i);
  return t == nullptr ? std::string("NULL") : std::string(reinterpret_cast<const char*>(t));
}

struct Column {
  std::string name;
  bool not_null = false;
  int pk = 0;  // position in the primary key, 0 if not part of it
};

// The columns of `table` in the canonical DDL.
std::vector<Column> CanonicalColumns(const char* schema_sql, const std::string& table, std::string* error) {
  std::vector<Column> columns;
  sqlite3* memory = nullptr;
  if (sqlite3_open_v2(":memory:", &memory, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK ||
      sqlite3_exec(memory, schema_sql, nullptr, nullptr, nullptr) != SQLITE_OK) {
    *error = std::string("cannot build the canonical schema: ") + sqlite3_errmsg(memory);
    sqlite3_close(memory);
    return columns;
  }
  sqlite3_stmt* s = nullptr;
  const std::string sql = "SELECT name, \"notnull\", pk FROM pragma_table_info(?1) ORDER BY cid";
  if (sqlite3_prepare_v2(memory, sql.c_str(), -1, &s, nullptr) == SQLITE_OK) {
    sqlite3_bind_text(s, 1, table.c_str(), -1, SQLITE_TRANSIENT);
    while (sqlite3_step(s) == SQLITE_ROW) {
      columns.push_back({Text(s, 0), sqlite3_column_int(s, 1) != 0, sqlite3_column_int(s, 2)});
    }
  }
  sqlite3_finalize(s);
  sqlite3_close(memory);
  if (columns.empty()) *error = "the canonical schema has no table " + table;
  return columns;
}

}  // namespace

std::string ReadOnlyDatabaseUri(const std::string& path) {
  std::error_code ec;
  const bool live_or_hot = WriterLock::HeldByAnotherProcess(path, nullptr) ||
                           std::filesystem::exists(path + "-wal", ec);
  return FileUri(path) + (live_or_hot ? "?mode=ro" : "?mode=ro&immutable=1");
}

sqlite3* OpenReadOnlyDatabase(const std::string& path, std::string* error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    *error = "no such file";
    return nullptr;
  }
  if (!S_ISREG(st.st_mode)) {
    *error = S_ISDIR(st.st_mode) ? "is a directory, not a results database" : "is not a regular file";
    return nullptr;
  }
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(ReadOnlyDatabaseUri(path).c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
      SQLITE_OK) {
    *error = std::string("cannot open read-only: ") + (db != nullptr ? sqlite3_errmsg(db) : "out of memory");
    sqlite3_close(db);
    return nullptr;
  }
  sqlite3_busy_timeout(db, 10000);
  return db;
}

std::string NullInRequiredColumns(sqlite3* db, const char* schema_sql, const std::string& table) {
  std::string error;
  const std::vector<Column> columns = CanonicalColumns(schema_sql, table, &error);
  if (!error.empty()) return error;
  std::vector<std::string> key;
  for (int position = 1;; ++position) {
    std::size_t found = columns.size();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i].pk == position) found = i;
    }
    if (found == columns.size()) break;
    key.push_back(columns[found].name);
  }
  std::string select, where;
  for (const std::string& k : key) select += "\"" + k + "\", ";
  int tested = 0;
  for (const Column& c : columns) {
    if (!c.not_null) continue;
    select += "\"" + c.name + "\" IS NULL, ";
    where += std::string(tested++ == 0 ? "" : " OR ") + "\"" + c.name + "\" IS NULL";
  }
  if (tested == 0) return "";
  select.resize(select.size() - 2);
  const std::string sql = "SELECT " + select + " FROM \"" + table + "\" WHERE " + where + " LIMIT 1";
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
    error = "cannot check table " + table + " for NULLs: " + sqlite3_errmsg(db);
    sqlite3_finalize(s);
    return error;
  }
  const int rc = sqlite3_step(s);
  if (rc == SQLITE_ROW) {
    std::string row = table + " (";
    for (std::size_t i = 0; i < key.size(); ++i) row += (i == 0 ? "" : ", ") + key[i] + " " + Text(s, static_cast<int>(i));
    row += ")";
    std::string nulls;
    int k = static_cast<int>(key.size());
    for (const Column& c : columns) {
      if (!c.not_null) continue;
      if (sqlite3_column_int(s, k++) != 0) nulls += (nulls.empty() ? "" : ", ") + c.name;
    }
    error = row + ": " + nulls + " is NULL, but the schema declares it NOT NULL (a tampered row)";
  } else if (rc != SQLITE_DONE) {
    error = "cannot check table " + table + " for NULLs: " + sqlite3_errmsg(db);
  }
  sqlite3_finalize(s);
  return error;
}

}  // namespace shc::io
