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

#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "engine/common/result.h"
#include "engine/model/parameters.h"

namespace shc::io {

class StrictTomlReader {
 public:
  /// @param allow_missing  true: absent keys keep their defaults (for optional sections).
  StrictTomlReader(const toml::table& table, std::string file, std::string prefix,
                   std::vector<Diagnostic>* errors, bool allow_missing = false);

  void Field(const char* name, double* value, model::Range range);
  void Integer(const char* name, int* value, int min, int max);
  void Flag(const char* name, bool* value);
  /// A non-empty string.
  void String(const char* name, std::string* value);
  template <std::size_t N>
  void Table(const char* name, std::array<double, N>* values, model::Range range) {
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

  /// Adds a diagnostic for every key of the table that no accessor asked for.
  void ReportUnknownKeys();

  /// Diagnostic at a node's source position.
  void Error(const toml::node* node, const std::string& key, const std::string& rule);

 private:
  const toml::node* Lookup(const char* name);
  const toml::table* SubTable(const char* name);
  void TableImpl(const char* name, double* values, std::size_t n, model::Range range);
  bool CheckRange(const toml::node* node, const char* name, double v, model::Range range);

  const toml::table& table_;
  std::string file_;
  std::string prefix_;
  std::vector<Diagnostic>* errors_;
  bool allow_missing_;
  std::set<std::string> seen_;
};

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
