#pragma once
/// @file
/// Strict reading of TOML tables into parameter structs through their `Visit` lists.
///
/// Every field listed by `Visit` must be present with the right type and inside its Range; any key
/// in the file that no `Visit` lists is an error. All violations are collected as Diagnostics with
/// file, line, column, the dotted key and the rule, so a user sees every mistake at once.

#include <set>
#include <string>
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

/// Parses a TOML file; syntax errors become one diagnostic with the parser's position.
Result<toml::table> ParseTomlFile(const std::string& path);

}  // namespace shc::io
