#pragma once
/// @file
/// Opening an SQLite database as a read-only input (hash, report, replay, merge inputs): with
/// SQLITE_OPEN_READONLY, so that it works for a user without write permission, and without
/// leaving a -wal or -shm file beside the input, whether the input is accepted or rejected.
///
/// A WAL-mode database read through an ordinary read-only connection creates -wal and -shm
/// (when the directory is writable) and, being read-only, never removes them. So:
/// - no live writer (WriterLock) and no -wal beside the file: the database is complete in its
///   main file and nothing changes it, so it is opened `immutable=1` (no locks, no -wal or -shm
///   read or created);
/// - a live writer, or a -wal left by a killed writer (committed rows may be only in the -wal):
///   an ordinary read-only connection, which reads the -wal through the -shm that is already
///   there (SQLite reads a -shm it cannot write from heap memory) and creates nothing new.
///
/// Also the rule that tampered rows are refused: NullInRequiredColumns finds a NULL in a column
/// the canonical schema declares NOT NULL (a file whose schema was edited can hold one).

#include <string>

struct sqlite3;

namespace shc::io {

/// The URI (for sqlite3_open_v2 with SQLITE_OPEN_URI, or ATTACH on such a connection) that opens
/// `path` read-only as above: `file:<path>?mode=ro`, with `&immutable=1` when that is safe.
std::string ReadOnlyDatabaseUri(const std::string& path);

/// Opens `path` read-only as above. Returns null with `*error` set (no such file, not a
/// regular file, SQLite's message) on failure; the caller closes the handle with sqlite3_close.
sqlite3* OpenReadOnlyDatabase(const std::string& path, std::string* error);

/// "" if no row of `table` in `db` holds NULL in a column that `table` in `schema_sql` (the
/// canonical DDL) declares NOT NULL; else a message naming the first such row by its primary
/// key and the column, e.g. "flight (flight_index 3, arm shc): flight_time_s is NULL, but the
/// schema declares it NOT NULL (a tampered row)".
std::string NullInRequiredColumns(sqlite3* db, const char* schema_sql, const std::string& table);

}  // namespace shc::io
