#include "engine/io/toml_reader.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace shc::io {
namespace {

std::string FormatNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string DescribeRange(model::Range r) {
  const bool has_min = r.min > -1e299, has_max = r.max < 1e299;
  if (has_min && has_max) {
    return std::string("must be in ") + (r.min_open ? "(" : "[") + FormatNumber(r.min) + ", " +
           FormatNumber(r.max) + "]";
  }
  if (has_min) return std::string("must be ") + (r.min_open ? "> " : ">= ") + FormatNumber(r.min);
  if (has_max) return "must be <= " + FormatNumber(r.max);
  return "must be finite";
}

}  // namespace

const char* TomlTypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

StrictTomlReader::StrictTomlReader(const toml::table& table, std::string file, std::string prefix,
                                   std::vector<Diagnostic>* errors, bool allow_missing)
    : table_(table), file_(std::move(file)), prefix_(std::move(prefix)), errors_(errors),
      allow_missing_(allow_missing) {}

void StrictTomlReader::Error(const toml::node* node, const std::string& key, const std::string& rule) {
  Diagnostic d;
  d.file = file_;
  const toml::source_region& src = node != nullptr ? node->source() : table_.source();
  d.line = static_cast<int>(src.begin.line);
  d.column = static_cast<int>(src.begin.column);
  d.key = key;
  d.rule = rule;
  errors_->push_back(std::move(d));
}

const toml::node* StrictTomlReader::Lookup(const char* name) {
  seen_.insert(name);
  const toml::node* node = table_.get(name);
  if (node == nullptr && !allow_missing_) {
    Error(nullptr, prefix_ + name, "missing key (required)");
  }
  return node;
}

const toml::table* StrictTomlReader::SubTable(const char* name) {
  const toml::node* node = Lookup(name);
  if (node == nullptr) return nullptr;
  if (!node->is_table()) {
    Error(node, prefix_ + name, std::string("must be a table, got ") + TomlTypeName(*node));
    return nullptr;
  }
  return node->as_table();
}

bool StrictTomlReader::CheckRange(const toml::node* node, const char* name, double v, model::Range r) {
  const bool ok = std::isfinite(v) && (r.min_open ? v > r.min : v >= r.min) && v <= r.max;
  if (!ok) Error(node, prefix_ + name, DescribeRange(r) + " (got " + FormatNumber(v) + ")");
  return ok;
}

void StrictTomlReader::Field(const char* name, double* value, model::Range range) {
  if (!range.required && table_.get(name) == nullptr) {  // optional field (parameters.h): keeps 0
    seen_.insert(name);
    return;
  }
  const toml::node* node = Lookup(name);
  if (node == nullptr) return;
  double v = 0.0;
  if (const auto* f = node->as_floating_point()) {
    v = f->get();
  } else if (const auto* i = node->as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    Error(node, prefix_ + name, std::string("must be a number, got ") + TomlTypeName(*node));
    return;
  }
  if (CheckRange(node, name, v, range)) *value = v;
}

void StrictTomlReader::Integer(const char* name, int* value, int min, int max) {
  const toml::node* node = Lookup(name);
  if (node == nullptr) return;
  const auto* i = node->as_integer();
  if (i == nullptr) {
    Error(node, prefix_ + name, std::string("must be an integer, got ") + TomlTypeName(*node));
    return;
  }
  const long long v = i->get();
  if (v < min || v > max) {
    Error(node, prefix_ + name,
          "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "] (got " + std::to_string(v) + ")");
    return;
  }
  *value = static_cast<int>(v);
}

void StrictTomlReader::Flag(const char* name, bool* value) {
  const toml::node* node = Lookup(name);
  if (node == nullptr) return;
  const auto* b = node->as_boolean();
  if (b == nullptr) {
    Error(node, prefix_ + name, std::string("must be true or false, got ") + TomlTypeName(*node));
    return;
  }
  *value = b->get();
}

void StrictTomlReader::String(const char* name, std::string* value) {
  const toml::node* node = Lookup(name);
  if (node == nullptr) return;
  const auto* s = node->as_string();
  if (s == nullptr) {
    Error(node, prefix_ + name, std::string("must be a string, got ") + TomlTypeName(*node));
    return;
  }
  if (s->get().empty()) {
    Error(node, prefix_ + name, "must not be empty");
    return;
  }
  *value = s->get();
}

void StrictTomlReader::TableImpl(const char* name, double* values, std::size_t n, model::Range range) {
  const toml::node* node = Lookup(name);
  if (node == nullptr) return;
  const toml::array* arr = node->as_array();
  if (arr == nullptr) {
    Error(node, prefix_ + name, std::string("must be an array of numbers, got ") + TomlTypeName(*node));
    return;
  }
  if (arr->size() != n) {
    Error(node, prefix_ + name,
          "must have exactly " + std::to_string(n) + " entries (got " + std::to_string(arr->size()) + ")");
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const toml::node& e = (*arr)[k];
    const std::string key = std::string(name) + "[" + std::to_string(k) + "]";
    double v;
    if (const auto* f = e.as_floating_point()) {
      v = f->get();
    } else if (const auto* i = e.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      Error(&e, prefix_ + key, std::string("must be a number, got ") + TomlTypeName(e));
      continue;
    }
    if (CheckRange(&e, key.c_str(), v, range)) values[k] = v;
  }
}

void StrictTomlReader::ReportUnknownKeys() {
  for (const auto& [key, node] : table_) {
    const std::string k(key.str());
    if (seen_.count(k) == 0) Error(&node, prefix_ + k, "unknown key");
  }
}

Result<toml::table> ParseTomlFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return std::vector<Diagnostic>{{path, 0, 0, "", "cannot open file (does not exist or is not a regular file)"}};
  }
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    Diagnostic d;
    d.file = path;
    d.line = static_cast<int>(e.source().begin.line);
    d.column = static_cast<int>(e.source().begin.column);
    d.rule = std::string("TOML syntax error: ") + std::string(e.description());
    return std::vector<Diagnostic>{d};
  }
}

}  // namespace shc::io
