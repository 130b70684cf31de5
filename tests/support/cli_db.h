#pragma once
// Helpers for end-to-end CLI tests that inspect a results database: the content hash through
// `shc campaign hash`, and one integer from a SQL query.

#include <cstdint>
#include <string>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "tests/support/run_command.h"

namespace shc::test {

/// `shc campaign hash db` (stdout), with the exit code checked.
inline std::string CliContentHash(const std::string& shc, const std::string& db) {
  const CommandResult r = Run(shc + " campaign hash " + db);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.out;
}

/// The first column of the first row of `sql` on a read-only connection; −1 if none.
inline std::int64_t QueryInt(const std::string& db, const std::string& sql) {
  sqlite3* handle = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  std::int64_t n = -1;
  if (sqlite3_prepare_v2(handle, sql.c_str(), -1, &stmt, nullptr) == SQLITE_OK && sqlite3_step(stmt) == SQLITE_ROW) {
    n = sqlite3_column_int64(stmt, 0);
  }
  sqlite3_finalize(stmt);
  sqlite3_close(handle);
  return n;
}

}  // namespace shc::test
