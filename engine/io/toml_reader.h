#pragma once
/// @file
/// Strict reading of TOML tables into parameter structs through their `Visit` lists.
///
/// Every field listed by `Visit` must be present with the right type and inside its Range; any key
/// in the file that no `Visit` lists is an error. All violations are collected as Diagnostics with
/// file, line, column, the dotted key and the rule, so a user sees every mistake at once.
///
/// Every TOML document the engine reads (campaign specs, model files, LNN training specs, gate
/// files) goes through ParseTomlText / ParseTomlFile, which check two limits *before* toml++ sees
/// the text, because toml++ 3.3.0 recurses once per dotted key segment and overflows the stack at
/// about 50 000 segments (`a.a.a…a = 1`), a crash rather than a diagnostic:
/// - at most kMaxTomlBytes bytes (checked on the file size before reading it);
/// - at most kMaxTomlDepth dotted segments in one key or table header, and at most kMaxTomlDepth
///   arrays / inline tables open at once. Counted by a small scanner that skips comments and the
///   four kinds of strings, so a dot inside a string or a decimal point (digit.digit) never counts.
/// No file of the project comes near either limit (the largest spec is 4 kB, the deepest key 3).

#include <array>
#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "engine/common/result.h"
#include "engine/common/range.h"

namespace shc::io {

/// One table of a TOML document, read strictly: every key asked for is marked seen, every broken
/// rule is a Diagnostic at the value's position (key = prefix + name), and ReportUnknownKeys()
/// reports the keys nobody asked for. Two ways to use it:
/// - `Visit` lists (model files, LNN training specs): Field / Integer / Flag / String / Table /
///   Section, required unless the reader was made with allow_missing;
/// - hand-written sections (campaign specs): Number / Integer / String with an explicit
///   `required`, Get / SubTable for values of their own shape, Error for their rules.
class StrictTomlReader {
 public:
  /// @param allow_missing  true: absent keys keep their defaults (for optional sections).
  StrictTomlReader(const toml::table& table, std::string file, std::string prefix,
                   std::vector<Diagnostic>* errors, bool allow_missing = false);

  void Field(const char* name, double* value, Range range);
  /// A number (integer or float) inside `range`; absent: required → error, else kept.
  void Number(const char* name, double* value, Range range, bool required);
  /// An integer in [min, max] (`required` defaults to !allow_missing).
  template <class I>
  void Integer(const char* name, I* value, long long min, long long max, std::optional<bool> required = {}) {
    long long v = 0;
    if (IntegerImpl(name, &v, min, max, required)) *value = static_cast<I>(v);
  }
  void Flag(const char* name, bool* value);
  /// A non-empty string; `allowed`, when not empty, lists the accepted values.
  void String(const char* name, std::string* value, const std::vector<std::string>& allowed = {},
              std::optional<bool> required = {});
  template <std::size_t N>
  void Table(const char* name, std::array<double, N>* values, Range range) {
    TableImpl(name, values->data(), N, range);
  }
  template <class S>
  void Section(const char* name, S* section) {
    const toml::table* sub = SubTable(name);
    if (sub == nullptr) return;
    StrictTomlReader reader(*sub, file_, prefix_ + name + ".", errors_, allow_missing_);
    section->Visit(&reader);
    reader.ReportUnknownKeys();
  }

  /// The value of `name`, marked seen; nullptr when absent (an error too when `required`).
  const toml::node* Get(const char* name, std::optional<bool> required = {});
  /// The table `name`; nullptr when absent or not a table (then an error).
  const toml::table* SubTable(const char* name, std::optional<bool> required = {});
  /// A 3-vector of numbers inside `range` ([north, east, down] or [x, y, z]); false after an error.
  bool Vector3(const toml::node* node, const std::string& name, double out[3], Range range,
               const char* unit = "m");

  /// Adds a diagnostic for every key of the table that no accessor asked for.
  void ReportUnknownKeys();

  /// Diagnostic at a node's source position (the table's when null); `name` is relative to the prefix.
  void Error(const toml::node* node, const std::string& name, const std::string& rule);

  const toml::table& table() const { return table_; }
  const std::string& file() const { return file_; }
  const std::string& prefix() const { return prefix_; }
  std::vector<Diagnostic>* errors() const { return errors_; }

 private:
  bool IntegerImpl(const char* name, long long* value, long long min, long long max, std::optional<bool> required);
  void TableImpl(const char* name, double* values, std::size_t n, Range range);
  bool CheckRange(const toml::node* node, const std::string& name, double v, Range range);

  const toml::table& table_;
  std::string file_;
  std::string prefix_;
  std::vector<Diagnostic>* errors_;
  bool allow_missing_;
  std::set<std::string> seen_;
};

/// The number a node holds (an integer or a float), nullopt for any other type.
std::optional<double> TomlNumber(const toml::node& node);

/// "a, b, c" for the allowed values of a rule.
std::string JoinNames(const std::vector<std::string>& names);

/// "a table", "an array", "a string", "an integer", "a float", "a boolean" or "a date/time".
const char* TomlTypeName(const toml::node& node);

/// Size limit of a TOML document [bytes].
inline constexpr std::size_t kMaxTomlBytes = std::size_t{1} << 20;
/// Limit on dotted key segments per key and on open arrays / inline tables.
inline constexpr int kMaxTomlDepth = 64;

/// The first limit `text` breaks, at its position in `file`; nullopt when within both.
std::optional<Diagnostic> CheckTomlLimits(std::string_view text, const std::string& file);

/// Parses a TOML document held in memory (`file` names it in diagnostics): the limits first, then
/// toml++; syntax errors become one diagnostic with the parser's position.
Result<toml::table> ParseTomlText(const std::string& text, const std::string& file);

/// The bytes of a regular file of at most kMaxTomlBytes (the size is checked before reading).
Result<std::string> ReadTomlFile(const std::string& path);

/// ReadTomlFile + ParseTomlText.
Result<toml::table> ParseTomlFile(const std::string& path);

}  // namespace shc::io
