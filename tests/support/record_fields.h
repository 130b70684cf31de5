#pragma once
// Test helper: FlightRecords compared and filled field by field through FlightRecord::Visit, so
// that a field added to the record is covered by every test that uses these without a line here.

#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/shc/flight_record.h"

namespace shc::test {
namespace internal {

template <class T>
std::string Bits(const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    return "double:" + std::to_string(std::bit_cast<std::uint64_t>(v));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "string:" + v;
  } else if constexpr (std::is_enum_v<T>) {
    return "enum:" + std::to_string(static_cast<long long>(v));
  } else {
    return "integer:" + std::to_string(v);
  }
}
template <class T>
std::string Bits(const std::optional<T>& v) {
  return v ? "some " + Bits(*v) : std::string("none");
}

struct BitsOf {
  std::vector<std::pair<std::string, std::string>> fields;
  template <class T>
  void Field(const char* name, const T* v, const FieldInfo&) {
    fields.emplace_back(name, Bits(*v));
  }
};

// Sets every field to a value that differs from FlightRecord{}'s and satisfies results.sql's CHECKs.
// Field k gets a value derived from k, so that no two fields of one type hold the same value.
struct FillEvery {
  int k = 0;
  template <class T>
  void Set(T* v, const char* name, const FieldInfo& info) {
    if constexpr (std::is_same_v<T, double>) {
      *v = 1.0 / 3.0 + k;  // 17 significant digits to keep
    } else if constexpr (std::is_same_v<T, bool>) {
      *v = true;  // every bool of the record defaults to false
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (info.form == FieldForm::kJsonText) {
        *v = nlohmann::json{{"applied", {{"actuator", "back"}, {"lambda", 0.1 + k}}}, {"k", -2.5e-300}}.dump();
      } else if (std::string(name) == "fault_kind") {
        *v = "hard_over";  // results.sql admits only the kind names
      } else {
        *v = std::string(name) + " \"quoted\" ü\n" + std::to_string(k);
      }
    } else if constexpr (std::is_same_v<T, FlightOutcome>) {
      *v = FlightOutcome::kInfeasibleSynthesis;
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      *v = 0xfedcba9876543210ULL + static_cast<std::uint64_t>(k);  // > 2^63: the signed storage
    } else if constexpr (std::is_same_v<T, int>) {
      *v = info.form == FieldForm::kActuator ? 1 + k % 3 : 3 + k;
    } else {
      *v = 1000 + k;
    }
  }
  template <class T>
  void Set(std::optional<T>* v, const char* name, const FieldInfo& info) {
    T value{};
    Set(&value, name, info);
    if constexpr (std::is_same_v<T, double>) value = -value * 1e-7;  // negative and tiny
    if constexpr (std::is_same_v<T, double>) {
      if (std::string(name) == "fault_path_fraction") value = 1.0 / (3.0 + k);  // CHECK: in [0, 1]
    }
    *v = value;
  }
  template <class T>
  void Field(const char* name, T* v, const FieldInfo& info) {
    Set(v, name, info);
    ++k;
  }
};

struct EmptyOptionals {
  template <class T>
  void Field(const char*, T*, const FieldInfo&) {}
  template <class T>
  void Field(const char*, std::optional<T>* v, const FieldInfo&) {
    v->reset();
  }
};

// Reads field k of the visited record into *out.
template <class T>
struct GetField {
  std::size_t k;
  T* out;
  std::size_t i = 0;
  void Field(const char*, const T* v, const FieldInfo&) {
    if (i++ == k) *out = *v;
  }
  template <class U>
  void Field(const char*, const U*, const FieldInfo&) {
    ++i;
  }
};

// Sets field k of the visited record to `from`'s.
struct SetField {
  const FlightRecord* from;
  std::size_t k;
  std::size_t i = 0;
  template <class T>
  void Field(const char*, T* v, const FieldInfo&) {
    if (i++ != k) return;
    GetField<T> get{k, v};
    from->Visit(&get);
  }
};

}  // namespace internal

/// (name, exact value) of every field in Visit order; doubles as their bits, optionals as none/some.
inline std::vector<std::pair<std::string, std::string>> FieldBits(const FlightRecord& r) {
  internal::BitsOf visitor;
  r.Visit(&visitor);
  return visitor.fields;
}

/// Names of the fields of `a` whose bits differ from `b`'s.
inline std::vector<std::string> DifferentFields(const FlightRecord& a, const FlightRecord& b) {
  const auto fa = FieldBits(a), fb = FieldBits(b);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < fa.size(); ++i) {
    if (fa[i].second != fb[i].second) out.push_back(fa[i].first);
  }
  return out;
}

/// Every field of `b` equals `a`'s bit for bit; a failure names each field and both values.
inline void ExpectSameFields(const FlightRecord& a, const FlightRecord& b, const std::string& context = "") {
  const auto fa = FieldBits(a), fb = FieldBits(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].second, fb[i].second) << fa[i].first << " of flight " << a.flight_index << " " << a.arm
                                          << (context.empty() ? "" : " (" + context + ")");
  }
}

/// Field k (in Visit order) of `from` copied into *to; the other fields of *to stay as they are.
inline void CopyField(const FlightRecord& from, std::size_t k, FlightRecord* to) {
  internal::SetField visitor{&from, k};
  to->Visit(&visitor);
}

/// A record with every field set to a value other than its default (and inside results.sql's rules).
inline FlightRecord EveryFieldSet() {
  FlightRecord r;
  internal::FillEvery visitor;
  r.Visit(&visitor);
  return r;
}

/// EveryFieldSet() with every optional empty.
inline FlightRecord EveryOptionalEmpty() {
  FlightRecord r = EveryFieldSet();
  internal::EmptyOptionals visitor;
  r.Visit(&visitor);
  return r;
}

}  // namespace shc::test
