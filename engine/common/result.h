#pragma once
/// @file
/// Channel 2 of the error channels: invalid user input (model files, campaign specs, CLI values).
/// Input is validated once at the boundary; every violation is collected as a Diagnostic that names
/// the file, the line and column, the key and the rule broken, and all are reported together.

#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace shc {

/// One rule broken by one input value.
struct Diagnostic {
  std::string file;    ///< Path of the offending file ("" for command-line values).
  int line = 0;        ///< 1-based line, 0 if unknown.
  int column = 0;      ///< 1-based column, 0 if unknown.
  std::string key;     ///< Dotted key, e.g. "main_rotor.radius_m".
  std::string rule;    ///< The rule broken, e.g. "must be > 0 (got -1)".

  /// "file:line:column: key: rule", omitting the parts that are unknown.
  std::string ToString() const;
};

/// Every diagnostic on its own line.
std::string FormatDiagnostics(const std::vector<Diagnostic>& diagnostics);

/// Either a value or a non-empty list of diagnostics.
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(std::vector<Diagnostic> errors) : errors_(std::move(errors)) {}  // NOLINT

  bool ok() const { return value_.has_value(); }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const std::vector<Diagnostic>& errors() const { return errors_; }

 private:
  std::optional<T> value_;
  std::vector<Diagnostic> errors_;
};

}  // namespace shc
