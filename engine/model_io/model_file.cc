#include "engine/model_io/model_file.h"

#include <cstdio>
#include <cstdlib>

#include "engine/io/toml_reader.h"

namespace shc::model_io {
namespace {

struct ModelInfo {
  std::string name;
  template <class V> void Visit(V* v) { v->String("name", &name); }
};

class TomlWriter {
 public:
  explicit TomlWriter(std::string* out) : out_(out) {}
  void Field(const char* name, double* v, Range) { Line(name, Format(*v)); }
  void Integer(const char* name, int* v, int, int) { Line(name, std::to_string(*v)); }
  void Flag(const char* name, bool* v) { Line(name, *v ? "true" : "false"); }
  template <std::size_t N>
  void Table(const char* name, std::array<double, N>* t, Range) {
    std::string s = "[";
    for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + Format((*t)[i]);
    Line(name, s + "]");
  }
  template <class S>
  void Section(const char* name, S* s) {
    *out_ += std::string("\n[") + name + "]\n";
    s->Visit(this);
  }

 private:
  static std::string Format(double v) {
    // Shortest of %.15g / %.17g that reads back to the same double.
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.17g", v);
    std::string s = buf;
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  void Line(const char* name, const std::string& value) { *out_ += std::string(name) + " = " + value + "\n"; }
  std::string* out_;
};

}  // namespace

Result<ModelFile> LoadModelFile(const std::string& path) {
  Result<toml::table> parsed = io::ParseTomlFile(path);
  if (!parsed.ok()) return parsed.errors();
  const toml::table& root = parsed.value();
  std::vector<Diagnostic> errors;
  ModelFile file;
  file.path = path;

  io::StrictTomlReader reader(root, path, "", &errors);
  // [model] name = "...": identification only.
  ModelInfo info;
  reader.Section("model", &info);
  file.name = info.name;
  file.params.Visit(&reader);
  reader.ReportUnknownKeys();
  if (!errors.empty()) return errors;
  return file;
}

std::string ModelToToml(const std::string& name, const model::HeliParameters& params) {
  std::string out = "[model]\nname = \"" + name + "\"\n";
  TomlWriter w(&out);
  model::HeliParameters copy = params;
  copy.Visit(&w);
  return out;
}

}  // namespace shc::model_io
