#include "engine/campaign/flight_row.h"

#include <bit>
#include <cmath>
#include <optional>
#include <type_traits>

#include <sqlite3.h>

namespace shc::campaign {
namespace {

template <class T> struct IsOptional : std::false_type {};
template <class T> struct IsOptional<std::optional<T>> : std::true_type {};

// The SQL type of a field's C++ type (of its value type for an optional).
template <class T>
const char* SqlType() {
  if constexpr (IsOptional<T>::value) {
    return SqlType<typename T::value_type>();
  } else if constexpr (std::is_same_v<T, double>) {
    return "REAL";
  } else if constexpr (std::is_same_v<T, std::string> || std::is_enum_v<T>) {
    return "TEXT";
  } else {
    static_assert(std::is_integral_v<T>, "a record field is an integer, bool, double, string or enum");
    return "INTEGER";
  }
}

// ---- record → values ----------------------------------------------------------------------------

SqlValue ToValue(double v) {
  if (std::isnan(v)) return SqlValue{};
  return SqlValue{v == 0.0 ? 0.0 : v};
}
SqlValue ToValue(const std::string& v) { return SqlValue{v}; }
SqlValue ToValue(FlightOutcome v) { return SqlValue{std::string(FlightOutcomeName(v))}; }
SqlValue ToValue(bool v) { return SqlValue{std::int64_t{v ? 1 : 0}}; }
SqlValue ToValue(int v) { return SqlValue{std::int64_t{v}}; }
SqlValue ToValue(std::int64_t v) { return SqlValue{v}; }
SqlValue ToValue(std::uint64_t v) { return SqlValue{std::bit_cast<std::int64_t>(v)}; }
template <class T>
SqlValue ToValue(const std::optional<T>& v) {
  return v ? ToValue(*v) : SqlValue{};
}

struct ColumnsOf {
  std::vector<FlightColumn> columns;
  template <class T>
  void Field(const char* name, const T*, const FieldInfo& info) {
    columns.push_back(FlightColumn{name, SqlType<T>(), !IsOptional<T>::value, info.hashed, info.form});
  }
};

struct ValuesOf {
  std::vector<SqlValue> values;
  template <class T>
  void Field(const char*, const T* member, const FieldInfo&) {
    values.push_back(ToValue(*member));
  }
};

// ---- row → record -------------------------------------------------------------------------------

std::string ColumnText(sqlite3_stmt* s, int i) {
  const unsigned char* text = sqlite3_column_text(s, i);
  return text == nullptr ? std::string()
                         : std::string(reinterpret_cast<const char*>(text),
                                       static_cast<std::size_t>(sqlite3_column_bytes(s, i)));
}

struct RowReader {
  sqlite3_stmt* s;
  int i;
  std::optional<std::string> unknown_outcome;  // the outcome name if it is not one this build knows

  void Read(double* v) { *v = sqlite3_column_double(s, i); }
  void Read(std::string* v) { *v = ColumnText(s, i); }
  void Read(bool* v) { *v = sqlite3_column_int64(s, i) != 0; }
  void Read(int* v) { *v = static_cast<int>(sqlite3_column_int64(s, i)); }
  void Read(std::int64_t* v) { *v = sqlite3_column_int64(s, i); }
  void Read(std::uint64_t* v) { *v = std::bit_cast<std::uint64_t>(sqlite3_column_int64(s, i)); }
  void Read(FlightOutcome* v) {
    const std::string name = ColumnText(s, i);
    const std::optional<FlightOutcome> outcome = FlightOutcomeFromName(name);
    if (outcome) *v = *outcome;
    else unknown_outcome = name;
  }
  template <class T>
  void Read(std::optional<T>* v) {
    if (sqlite3_column_type(s, i) == SQLITE_NULL) {
      v->reset();
    } else {
      T value{};
      Read(&value);
      *v = value;
    }
  }
  template <class T>
  void Field(const char*, T* member, const FieldInfo&) {
    Read(member);
    ++i;
  }
};

}  // namespace

const std::vector<FlightColumn>& FlightColumns() {
  static const std::vector<FlightColumn> columns = [] {
    ColumnsOf visitor;
    const FlightRecord record;
    record.Visit(&visitor);
    return visitor.columns;
  }();
  return columns;
}

std::string FlightColumnList(bool hashed_only) {
  std::string out;
  for (const FlightColumn& c : FlightColumns()) {
    if (hashed_only && !c.hashed) continue;
    out += (out.empty() ? "" : ", ") + c.name;
  }
  return out;
}

std::string FlightInsertSql() {
  std::string placeholders = "?1";
  for (std::size_t i = 0; i < FlightColumns().size(); ++i) placeholders += ", ?" + std::to_string(i + 2);
  return "INSERT INTO flight (campaign_id, " + FlightColumnList() + ") VALUES (" + placeholders + ")";
}

std::vector<SqlValue> FlightRowValues(const FlightRecord& record) {
  ValuesOf visitor;
  visitor.values.reserve(FlightColumns().size());
  record.Visit(&visitor);
  return std::move(visitor.values);
}

void BindFlightRow(sqlite3_stmt* statement, int first, const std::vector<SqlValue>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const int index = first + static_cast<int>(i);
    const SqlValue& v = values[i];
    if (std::holds_alternative<std::monostate>(v)) sqlite3_bind_null(statement, index);
    else if (const auto* n = std::get_if<std::int64_t>(&v)) sqlite3_bind_int64(statement, index, *n);
    else if (const auto* d = std::get_if<double>(&v)) sqlite3_bind_double(statement, index, *d);
    else {
      const std::string& t = std::get<std::string>(v);
      sqlite3_bind_text(statement, index, t.data(), static_cast<int>(t.size()), SQLITE_STATIC);
    }
  }
}

Result<FlightRecord> ReadFlightRow(sqlite3_stmt* statement, const std::string& file, int first) {
  FlightRecord r;
  RowReader reader{statement, first, std::nullopt};
  r.Visit(&reader);
  if (reader.unknown_outcome) {
    return std::vector<Diagnostic>{Diagnostic{file, 0, 0, "flight.outcome",
                                              "unknown outcome '" + *reader.unknown_outcome + "' in flight " +
                                                  std::to_string(r.flight_index) + " (" + r.arm + ")"}};
  }
  return r;
}

// ---- content hash -------------------------------------------------------------------------------

ContentHasher::ContentHasher() {
  fnv_.Update("shc flight content hash v1\n");
  for (const FlightColumn& c : FlightColumns()) {
    if (!c.hashed) continue;
    fnv_.Update(c.name);
    fnv_.Update("\n");
  }
}

void ContentHasher::Null() { fnv_.Update("N"); }

void ContentHasher::Integer(std::int64_t v) {
  fnv_.Update("I");
  Word(std::bit_cast<std::uint64_t>(v));
}

void ContentHasher::Real(double v) {
  fnv_.Update("R");
  Word(std::bit_cast<std::uint64_t>(v));
}

void ContentHasher::Text(std::string_view s) {
  fnv_.Update("T");
  Word(s.size());
  fnv_.Update(s);
}

void ContentHasher::Blob(std::string_view s) {
  fnv_.Update("B");
  Word(s.size());
  fnv_.Update(s);
}

void ContentHasher::Value(const SqlValue& v) {
  if (std::holds_alternative<std::monostate>(v)) Null();
  else if (const auto* n = std::get_if<std::int64_t>(&v)) Integer(*n);
  else if (const auto* d = std::get_if<double>(&v)) Real(*d);
  else Text(std::get<std::string>(v));
}

std::string ContentHasher::Finish() {
  fnv_.Update("E");
  Word(rows_);
  return Hex64(fnv_.digest());
}

// Little-endian, whatever the host.
void ContentHasher::Word(std::uint64_t v) {
  char bytes[8];
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<char>((v >> (8 * i)) & 0xffU);
  fnv_.Update(std::string_view(bytes, 8));
}

}  // namespace shc::campaign
