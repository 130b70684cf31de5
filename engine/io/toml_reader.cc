#include "engine/io/toml_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace shc::io {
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

std::optional<double> TomlNumber(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

StrictTomlReader::StrictTomlReader(const toml::table& table, std::string file, std::string prefix,
                                   std::vector<Diagnostic>* errors, bool allow_missing)
    : table_(table), file_(std::move(file)), prefix_(std::move(prefix)), errors_(errors),
      allow_missing_(allow_missing) {}

void StrictTomlReader::Error(const toml::node* node, const std::string& name, const std::string& rule) {
  const toml::source_region& src = node != nullptr ? node->source() : table_.source();
  errors_->push_back(Diagnostic{file_, static_cast<int>(src.begin.line), static_cast<int>(src.begin.column),
                                prefix_ + name, rule});
}

const toml::node* StrictTomlReader::Get(const char* name, std::optional<bool> required) {
  seen_.insert(name);
  const toml::node* node = table_.get(name);
  if (node == nullptr && required.value_or(!allow_missing_)) Error(nullptr, name, "missing key (required)");
  return node;
}

const toml::table* StrictTomlReader::SubTable(const char* name, std::optional<bool> required) {
  const toml::node* node = Get(name, required);
  if (node == nullptr) return nullptr;
  if (!node->is_table()) {
    Error(node, name, std::string("must be a table, got ") + TomlTypeName(*node));
    return nullptr;
  }
  return node->as_table();
}

bool StrictTomlReader::CheckRange(const toml::node* node, const std::string& name, double v, Range r) {
  const bool ok = InRange(r, v);
  if (!ok) Error(node, name, "must be " + DescribeRange(r) + " (got " + FormatNumber(v) + ")");
  return ok;
}

void StrictTomlReader::Field(const char* name, double* value, Range range) {
  if (!range.required && table_.get(name) == nullptr) {  // optional field (parameters.h): keeps 0
    seen_.insert(name);
    return;
  }
  Number(name, value, range, !allow_missing_);
}

void StrictTomlReader::Number(const char* name, double* value, Range range, bool required) {
  const toml::node* node = Get(name, required);
  if (node == nullptr) return;
  const std::optional<double> v = TomlNumber(*node);
  if (!v) {
    Error(node, name, std::string("must be a number, got ") + TomlTypeName(*node));
    return;
  }
  if (CheckRange(node, name, *v, range)) *value = *v;
}

bool StrictTomlReader::IntegerImpl(const char* name, long long* value, long long min, long long max,
                                   std::optional<bool> required) {
  const toml::node* node = Get(name, required);
  if (node == nullptr) return false;
  const auto* i = node->as_integer();
  if (i == nullptr) {
    Error(node, name, std::string("must be an integer, got ") + TomlTypeName(*node));
    return false;
  }
  const long long v = i->get();
  if (v < min || v > max) {
    Error(node, name,
          "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "] (got " + std::to_string(v) + ")");
    return false;
  }
  *value = v;
  return true;
}

void StrictTomlReader::Flag(const char* name, bool* value) {
  const toml::node* node = Get(name);
  if (node == nullptr) return;
  const auto* b = node->as_boolean();
  if (b == nullptr) {
    Error(node, name, std::string("must be true or false, got ") + TomlTypeName(*node));
    return;
  }
  *value = b->get();
}

void StrictTomlReader::String(const char* name, std::string* value, const std::vector<std::string>& allowed,
                              std::optional<bool> required) {
  const toml::node* node = Get(name, required);
  if (node == nullptr) return;
  const auto* s = node->as_string();
  if (s == nullptr) {
    Error(node, name, std::string("must be a string, got ") + TomlTypeName(*node));
  } else if (s->get().empty()) {
    Error(node, name, "must not be empty");
  } else if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end()) {
    Error(node, name, "must be one of " + JoinNames(allowed) + " (got \"" + s->get() + "\")");
  } else {
    *value = s->get();
  }
}

bool StrictTomlReader::Vector3(const toml::node* node, const std::string& name, double out[3], Range range,
                               const char* unit) {
  const toml::array* arr = node->as_array();
  if (arr == nullptr || arr->size() != 3) {
    Error(node, name, std::string("must be an array of 3 numbers [north, east, down] in ") + unit);
    return false;
  }
  bool ok = true;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::optional<double> v = TomlNumber((*arr)[k]);
    if (!v || !InRange(range, *v)) {
      Error(&(*arr)[k], name + "[" + std::to_string(k) + "]",
            "must be a number " + DescribeRange(range) + " " + unit);
      ok = false;
    } else {
      out[k] = *v;
    }
  }
  return ok;
}

void StrictTomlReader::TableImpl(const char* name, double* values, std::size_t n, Range range) {
  const toml::node* node = Get(name);
  if (node == nullptr) return;
  const toml::array* arr = node->as_array();
  if (arr == nullptr) {
    Error(node, name, std::string("must be an array of numbers, got ") + TomlTypeName(*node));
    return;
  }
  if (arr->size() != n) {
    Error(node, name, "must have exactly " + std::to_string(n) + " entries (got " + std::to_string(arr->size()) + ")");
    return;
  }
  for (std::size_t k = 0; k < n; ++k) {
    const toml::node& e = (*arr)[k];
    const std::string key = std::string(name) + "[" + std::to_string(k) + "]";
    const std::optional<double> v = TomlNumber(e);
    if (!v) {
      Error(&e, key, std::string("must be a number, got ") + TomlTypeName(e));
      continue;
    }
    if (CheckRange(&e, key, *v, range)) values[k] = *v;
  }
}

void StrictTomlReader::ReportUnknownKeys() {
  for (const auto& [key, node] : table_) {
    const std::string k(key.str());
    if (seen_.count(k) == 0) Error(&node, k, "unknown key");
  }
}

namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Scans TOML text for the two limits of CheckTomlLimits, skipping comments and strings.
class LimitScanner {
 public:
  LimitScanner(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  std::optional<Diagnostic> Run() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '#') {
        SkipTo('\n', false);
        dots_ = 0;
      } else if (c == '"' || c == '\'') {
        SkipString(c);
      } else {
        if (std::optional<Diagnostic> d = Structural(c)) return d;
        Advance();
      }
    }
    return std::nullopt;
  }

 private:
  std::optional<Diagnostic> Structural(char c) {
    if (c == '.') {
      const bool decimal_point = pos_ > 0 && IsDigit(text_[pos_ - 1]) && pos_ + 1 < text_.size() &&
                                 IsDigit(text_[pos_ + 1]);
      if (!decimal_point && ++dots_ >= kMaxTomlDepth) {
        return Fail("more than " + std::to_string(kMaxTomlDepth) + " dotted segments in one key");
      }
    } else if (c == '[' || c == '{') {
      dots_ = 0;
      if (++depth_ > kMaxTomlDepth) {
        return Fail("more than " + std::to_string(kMaxTomlDepth) + " nested arrays or inline tables");
      }
    } else if (c == ']' || c == '}') {
      dots_ = 0;
      if (depth_ > 0) --depth_;
    } else if (c == '=' || c == ',' || c == '\n') {
      dots_ = 0;
    }
    return std::nullopt;
  }

  Diagnostic Fail(const std::string& what) const {
    return Diagnostic{file_, line_, column_, "", "document too deep: " + what + " (a limit checked before parsing)"};
  }

  void Advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }

  // Advances past the next `end` character (or to the end of the text); `escapes`: a backslash
  // escapes the character after it.
  void SkipTo(char end, bool escapes) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      Advance();
      if (escapes && c == '\\' && pos_ < text_.size()) {
        Advance();
      } else if (c == end) {
        return;
      }
    }
  }

  void SkipString(char quote) {
    const bool multi_line = text_.substr(pos_, 3) == std::string(3, quote);
    const bool escapes = quote == '"';
    if (!multi_line) {
      Advance();
      while (pos_ < text_.size() && text_[pos_] != quote && text_[pos_] != '\n') {
        if (escapes && text_[pos_] == '\\' && pos_ + 1 < text_.size()) Advance();
        Advance();
      }
      if (pos_ < text_.size() && text_[pos_] == quote) Advance();
      return;
    }
    for (int k = 0; k < 3; ++k) Advance();
    const std::string close(3, quote);
    while (pos_ < text_.size() && text_.substr(pos_, 3) != close) {
      if (escapes && text_[pos_] == '\\' && pos_ + 1 < text_.size()) Advance();
      Advance();
    }
    // Up to two more quotes may belong to the string (""""" ends a string ending in "").
    while (pos_ < text_.size() && text_[pos_] == quote) Advance();
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
  int dots_ = 0;   // dots in the key being read
  int depth_ = 0;  // open arrays and inline tables
};

}  // namespace

std::optional<Diagnostic> CheckTomlLimits(std::string_view text, const std::string& file) {
  if (text.size() > kMaxTomlBytes) {
    return Diagnostic{file, 0, 0, "",
                      "file too large: " + std::to_string(text.size()) + " bytes, at most " +
                          std::to_string(kMaxTomlBytes) + " (a limit checked before parsing)"};
  }
  return LimitScanner(text, file).Run();
}

Result<toml::table> ParseTomlText(const std::string& text, const std::string& file) {
  if (std::optional<Diagnostic> d = CheckTomlLimits(text, file)) return std::vector<Diagnostic>{*d};
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    Diagnostic d;
    d.file = file;
    d.line = static_cast<int>(e.source().begin.line);
    d.column = static_cast<int>(e.source().begin.column);
    d.rule = std::string("TOML syntax error: ") + std::string(e.description());
    return std::vector<Diagnostic>{d};
  }
}

Result<std::string> ReadTomlFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return std::vector<Diagnostic>{{path, 0, 0, "", "cannot open file (does not exist or is not a regular file)"}};
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return std::vector<Diagnostic>{{path, 0, 0, "", "cannot read file size: " + ec.message()}};
  if (size > kMaxTomlBytes) {
    return std::vector<Diagnostic>{{path, 0, 0, "",
                                    "file too large: " + std::to_string(size) + " bytes, at most " +
                                        std::to_string(kMaxTomlBytes) + " (a limit checked before parsing)"}};
  }
  std::ifstream in(path, std::ios::binary);
  std::string text;
  text.resize(static_cast<std::size_t>(size));
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (!in || in.gcount() != static_cast<std::streamsize>(size)) {
    return std::vector<Diagnostic>{{path, 0, 0, "", "cannot read file"}};
  }
  return text;
}

Result<toml::table> ParseTomlFile(const std::string& path) {
  Result<std::string> text = ReadTomlFile(path);
  if (!text.ok()) return text.errors();
  return ParseTomlText(text.value(), path);
}

}  // namespace shc::io
