#pragma once
/// @file
/// Names of enum values, the one convention of shc: each enum has one constexpr table of
/// {value, name} pairs next to its definition, a `XName(value)` that reads it and a
/// `XFromName(name)` that returns std::nullopt for a name not in the table. Callers that need
/// the list of names (an error message, a spec rule) take it from the same table.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shc {

/// One row of an enum's name table.
template <class E>
struct NamedValue {
  E value;
  const char* name;
};

/// The name of `value` in `table`, or "?" for a value the table does not hold.
template <class E, std::size_t N>
constexpr const char* NameIn(const std::array<NamedValue<E>, N>& table, E value) {
  for (const NamedValue<E>& row : table) {
    if (row.value == value) return row.name;
  }
  return "?";
}

/// The value named `name` in `table`, or std::nullopt.
template <class E, std::size_t N>
constexpr std::optional<E> FromNameIn(const std::array<NamedValue<E>, N>& table, std::string_view name) {
  for (const NamedValue<E>& row : table) {
    if (name == row.name) return row.value;
  }
  return std::nullopt;
}

/// The names of rows [first, first + count) of `table` (all rows by default), in table order.
template <class E, std::size_t N>
std::vector<std::string> NamesIn(const std::array<NamedValue<E>, N>& table, std::size_t first = 0,
                                 std::size_t count = N) {
  std::vector<std::string> out;
  for (std::size_t i = first; i < first + count && i < N; ++i) out.emplace_back(table[i].name);
  return out;
}

/// "a, b, c" of the same rows, for messages that list what is allowed.
template <class E, std::size_t N>
std::string JoinedNamesIn(const std::array<NamedValue<E>, N>& table, std::size_t first = 0,
                          std::size_t count = N) {
  std::string out;
  for (const std::string& name : NamesIn(table, first, count)) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace shc
