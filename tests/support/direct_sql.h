#pragma once
// Direct SQL on a results database, opened read-only: tests compare what the report computes from
// the views with what plain queries on the `flight` table give. Failures are gtest failures.

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

namespace shc::test {

class DirectSql {
 public:
  explicit DirectSql(const std::string& path) {
    EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK) << path;
  }
  ~DirectSql() { sqlite3_close(db_); }
  DirectSql(const DirectSql&) = delete;
  DirectSql& operator=(const DirectSql&) = delete;

  /// The first column of the first row; NaN for NULL.
  double Number(const std::string& sql) {
    sqlite3_stmt* s = Prepare(sql);
    EXPECT_EQ(sqlite3_step(s), SQLITE_ROW) << sql;
    const double v = sqlite3_column_type(s, 0) == SQLITE_NULL ? NAN : sqlite3_column_double(s, 0);
    sqlite3_finalize(s);
    return v;
  }
  /// The first column of every row, as doubles.
  std::vector<double> Column(const std::string& sql) {
    std::vector<double> out;
    sqlite3_stmt* s = Prepare(sql);
    while (sqlite3_step(s) == SQLITE_ROW) out.push_back(sqlite3_column_double(s, 0));
    sqlite3_finalize(s);
    return out;
  }
  /// Every row as text, "NULL" for NULL.
  std::vector<std::vector<std::string>> Rows(const std::string& sql) {
    std::vector<std::vector<std::string>> out;
    sqlite3_stmt* s = Prepare(sql);
    while (sqlite3_step(s) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int c = 0; c < sqlite3_column_count(s); ++c) {
        const unsigned char* t = sqlite3_column_text(s, c);
        row.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
      }
      out.push_back(row);
    }
    sqlite3_finalize(s);
    return out;
  }

 private:
  sqlite3_stmt* Prepare(const std::string& sql) {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    return s;
  }
  sqlite3* db_ = nullptr;
};

/// `name` in this process's temporary directory `prefix`_<pid> (created), with no file there.
inline std::string TempPath(const std::string& prefix, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::filesystem::remove(path);
  return path.string();
}

}  // namespace shc::test
