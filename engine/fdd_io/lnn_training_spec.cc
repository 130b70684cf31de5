#include "engine/fdd_io/lnn_training_spec.h"

#include <cstdio>
#include <filesystem>
#include <limits>

#include <toml++/toml.h>

#include "engine/common/hash.h"
#include "engine/io/toml_reader.h"

namespace shc::fdd_io {
namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void Report(const toml::node* node, const std::string& file, const std::string& key, const std::string& rule,
            std::vector<Diagnostic>* errors) {
  Diagnostic d{file, 0, 0, key, rule};
  if (node != nullptr) {
    d.line = static_cast<int>(node->source().begin.line);
    d.column = static_cast<int>(node->source().begin.column);
  }
  errors->push_back(std::move(d));
}

// Keys the StrictTomlReader cannot express (64-bit integer, variable-length array).
void ReadSeed(const toml::table& t, const std::string& file, std::uint64_t* seed, std::vector<Diagnostic>* errors) {
  const toml::node* node = t.get("seed");
  if (node == nullptr) return Report(nullptr, file, "seed", "missing key (required)", errors);
  const auto* i = node->as_integer();
  if (i == nullptr || i->get() < 0) {
    return Report(node, file, "seed", "must be an integer in [0, 2^63)", errors);
  }
  *seed = static_cast<std::uint64_t>(i->get());
}

void ReadLambdas(const toml::table& t, const std::string& file, std::vector<double>* lambdas,
                 std::vector<Diagnostic>* errors) {
  const toml::node* node = t.get("lambdas");
  if (node == nullptr) return Report(nullptr, file, "lambdas", "missing key (required)", errors);
  const toml::array* arr = node->as_array();
  if (arr == nullptr || arr->empty()) {
    return Report(node, file, "lambdas", "must be a non-empty array of numbers in [0, 1]", errors);
  }
  std::vector<double> values;
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const toml::node& e = (*arr)[k];
    const std::string key = "lambdas[" + std::to_string(k) + "]";
    std::optional<double> v;
    if (const auto* f = e.as_floating_point()) v = f->get();
    if (const auto* i = e.as_integer()) v = static_cast<double>(i->get());
    if (!v || !(*v >= 0.0 && *v <= 1.0)) {
      Report(&e, file, key, "must be a number in [0, 1]", errors);
      continue;
    }
    values.push_back(*v);
  }
  *lambdas = values;
}

struct SpecFields {
  std::string model;
  fdd::LnnTrainingOptions* o;
  template <class V>
  void Visit(V* v) {
    v->String("model", &model);
    v->Field("bias", &o->bias, Range::Closed(-1.0, 1.0));
    v->Field("fault_time_s", &o->fault_time_s, Range::NonNegative());
    v->Field("duration_s", &o->duration_s, Range::Positive());
    v->Field("skip_after_onset_s", &o->skip_after_onset_s, Range::NonNegative());
    v->Flag("include_healthy_samples", &o->include_healthy_samples);
    v->Field("healthy_from_s", &o->healthy_from_s, Range::NonNegative());
    v->Flag("robust_loss", &o->robust_loss);
    v->Field("huber_scale", &o->huber_scale, Range::Positive());
    v->Integer("max_iterations", &o->max_iterations, 1, 100000);
  }
};

struct CalibrationFields {
  CalibrationSettings* c;
  template <class V>
  void Visit(V* v) {
    v->Integer("flights", &c->flights, 1, 100000);
    v->Field("duration_s", &c->duration_s, Range::Positive());
    v->Field("false_alarm", &c->false_alarm, Range{0.0, 1.0 - 1e-12, true});
    v->Field("margin", &c->margin, Range::Closed(1.0, 1e6));
  }
};

}  // namespace

Result<LnnTrainingSpec> LoadLnnTrainingSpec(const std::string& path) {
  Result<toml::table> parsed = io::ParseTomlFile(path);
  if (!parsed.ok()) return parsed.errors();
  LnnTrainingSpec spec;
  spec.path = path;
  std::vector<Diagnostic> errors;
  const toml::table& table = parsed.value();
  ReadSeed(table, path, &spec.options.seed, &errors);
  ReadLambdas(table, path, &spec.options.effectiveness, &errors);
  const toml::node* calibration = table.get("calibration");
  if (calibration != nullptr && calibration->is_table()) {
    io::StrictTomlReader reader(*calibration->as_table(), path, "calibration.", &errors, /*allow_missing=*/true);
    CalibrationFields fields{&spec.calibration};
    fields.Visit(&reader);
    reader.ReportUnknownKeys();
  } else if (calibration != nullptr) {
    Report(calibration, path, "calibration", "must be a table", &errors);
  }
  // The remaining keys through the strict reader; the three read above are not unknown.
  std::vector<Diagnostic> rest;
  io::StrictTomlReader reader(table, path, "", &rest);
  SpecFields fields{"", &spec.options};
  fields.Visit(&reader);
  reader.ReportUnknownKeys();
  for (Diagnostic& d : rest) {
    const bool read_above = d.key == "seed" || d.key == "lambdas" || d.key == "calibration";
    if (!(read_above && d.rule == "unknown key")) errors.push_back(std::move(d));
  }
  const fdd::LnnTrainingOptions& o = spec.options;
  if (errors.empty() && !(o.fault_time_s + o.skip_after_onset_s < o.duration_s)) {
    errors.push_back({path, 0, 0, "duration_s",
                      "must be > fault_time_s + skip_after_onset_s (" + Number(o.fault_time_s + o.skip_after_onset_s) +
                          " s, got " + Number(o.duration_s) + ")"});
  }
  if (errors.empty() && o.include_healthy_samples && !(o.healthy_from_s < o.fault_time_s)) {
    errors.push_back({path, 0, 0, "healthy_from_s", "must be < fault_time_s when include_healthy_samples = true"});
  }
  if (!errors.empty()) return errors;
  const std::filesystem::path model(fields.model);
  spec.model_path = model.is_absolute()
                        ? model.string()
                        : (std::filesystem::path(path).parent_path() / model).lexically_normal().string();
  return spec;
}

std::string TrainingSpecCanonicalText(const fdd::LnnTrainingOptions& o) {
  std::string s;
  s += "lambdas = [";
  for (std::size_t k = 0; k < o.effectiveness.size(); ++k) s += (k > 0 ? ", " : "") + Number(o.effectiveness[k]);
  s += "]\n";
  s += "bias = " + Number(o.bias) + "\n";
  s += "duration_s = " + Number(o.duration_s) + "\n";
  s += "fault_time_s = " + Number(o.fault_time_s) + "\n";
  s += "skip_after_onset_s = " + Number(o.skip_after_onset_s) + "\n";
  s += std::string("include_healthy_samples = ") + (o.include_healthy_samples ? "true" : "false") + "\n";
  s += "healthy_from_s = " + Number(o.healthy_from_s) + "\n";
  s += "seed = " + std::to_string(o.seed) + "\n";
  s += std::string("robust_loss = ") + (o.robust_loss ? "true" : "false") + "\n";
  s += "huber_scale = " + Number(o.huber_scale) + "\n";
  s += "max_iterations = " + std::to_string(o.max_iterations) + "\n";
  return s;
}

std::string TrainingSpecHash(const fdd::LnnTrainingOptions& options) {
  return HexHash(TrainingSpecCanonicalText(options));
}

}  // namespace shc::fdd_io
