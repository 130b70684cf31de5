#pragma once
/// @file
/// The `flight` table's row, derived from FlightRecord::Visit (engine/shc/flight_record.h): the
/// columns, the INSERT statement, the record ↔ SQL-value codec and the content hash's canonical
/// encoding. Nothing here lists the fields; schemas/results.sql is the DDL and a test checks that
/// its `flight` columns are exactly FlightColumns().
///
/// Values are stored the way SQLite keeps them, so that a record and its row hash alike: a NaN
/// (there is no NaN in SQLite) becomes NULL, −0.0 becomes 0.0, a 64-bit seed is the signed INTEGER
/// with the same bits, a bool is 0/1, an outcome is its name. Thread-safe (no state).

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/common/hash.h"
#include "engine/common/result.h"
#include "engine/shc/flight_record.h"

struct sqlite3_stmt;

namespace shc::campaign {

/// One column of `flight` (campaign_id, the foreign key, is not a record field and not listed).
struct FlightColumn {
  std::string name;
  std::string sql_type;  ///< "INTEGER" | "REAL" | "TEXT"
  bool not_null = true;  ///< false for a std::optional field
  bool hashed = true;    ///< enters the content hash
  FieldForm form = FieldForm::kPlain;
};

/// The record's fields as columns, in FlightRecord::Visit order.
const std::vector<FlightColumn>& FlightColumns();

/// "a, b, c" of the column names (only the hashed ones if `hashed_only`).
std::string FlightColumnList(bool hashed_only = false);

/// INSERT INTO flight (campaign_id, <columns>) VALUES (?1, ?2, ...): ?1 is the campaign id,
/// ?2... the record's values in column order.
std::string FlightInsertSql();

/// One SQL value: NULL, INTEGER, REAL or TEXT.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string>;

/// The record's values in column order, as they are stored.
std::vector<SqlValue> FlightRowValues(const FlightRecord& record);

/// Binds `values` to parameters ?first, ?first+1, ... of `statement`. The statement refers to the
/// strings of `values` (no copy): keep `values` alive until it has been stepped.
void BindFlightRow(sqlite3_stmt* statement, int first, const std::vector<SqlValue>& values);

/// The record in the current row of `statement`, whose result columns `first`, `first + 1`, ...
/// are FlightColumnList(). Fails (naming `file`) only for an outcome name this build does not know.
Result<FlightRecord> ReadFlightRow(sqlite3_stmt* statement, const std::string& file, int first = 0);

/// The canonical encoding of the content hash (version 1): FNV-1a over a header naming the hashed
/// columns, then per row a tagged little-endian encoding of each hashed value, then the row count.
class ContentHasher {
 public:
  ContentHasher();
  void Null();
  void Integer(std::int64_t v);
  void Real(double v);
  void Text(std::string_view s);
  void Blob(std::string_view s);
  /// The hashed values of a record (or of a row read as SqlValues).
  void Value(const SqlValue& v);
  void EndRow() { ++rows_; }
  /// 16 hex digits.
  std::string Finish();

 private:
  void Word(std::uint64_t v);
  Fnv1a64 fnv_;
  std::uint64_t rows_ = 0;
};

}  // namespace shc::campaign
