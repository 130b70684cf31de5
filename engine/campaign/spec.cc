#include "engine/campaign/spec.h"
#include "engine/campaign/safety_spec.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "engine/common/check.h"
#include "engine/common/hash.h"
#include "engine/common/random.h"
#include "engine/fdd/detector.h"
#include "engine/fdd/isolation.h"
#include "engine/fdd_io/lnn_weights_file.h"
#include "engine/io/model_file.h"
#include "engine/io/toml_reader.h"
#include "engine/model/canonical.h"
#include "engine/model/parameter_path.h"
#include "engine/model/turbulence.h"
#include "engine/shc/world.h"

namespace shc::campaign {
namespace {

using Json = nlohmann::json;

// Upper bounds that catch unit mix-ups rather than physics: an hour of flight at 50 Hz is 180 000
// periods; a campaign of more than 2³¹ flights does not fit the LHS permutation tables.
constexpr double kMaxDurationS = 3600.0;
constexpr std::int64_t kMaxFlights = std::int64_t{1} << 31;
// The model is valid near hover (docs/model.md §1); scene nodes farther than this from the start
// are a unit error (mm for m), not a mission.
constexpr double kMaxSceneExtentM = 1000.0;
// Shortest leg between consecutive path nodes (the smallest tolerance a scene can name).
constexpr double kMinPathLegM = 1e-3;
// Sensor noise scale: 0 = noiseless; 100× the published σ is far beyond any sensor of this class.
constexpr double kMaxNoiseScale = 100.0;
// Initial offsets beyond this put the start outside the linearisation's validity.
constexpr double kMaxInitialOffsetM = 10.0;
constexpr int kMaxIsolationHold = 10000;


std::string FormatNumber(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}


std::optional<double> AsNumber(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

// Closed interval a parameter's dispersion must stay inside.
struct Bounds {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool Contains(double v) const { return std::isfinite(v) && v >= min && v <= max; }
  bool bounded() const { return std::isfinite(min) || std::isfinite(max); }
  std::string Describe() const {
    if (std::isfinite(min) && std::isfinite(max)) {
      return "[" + FormatNumber(min) + ", " + FormatNumber(max) + "]";
    }
    if (std::isfinite(min)) return ">= " + FormatNumber(min);
    if (std::isfinite(max)) return "<= " + FormatNumber(max);
    return "finite";
  }
};

// Strict reader of one TOML table (the pattern of io::StrictTomlReader): every key asked for is
// marked seen, every violation becomes a Diagnostic at the node's position, and Finish() reports
// the keys nobody asked for.
class Reader {
 public:
  Reader(const toml::table& table, const std::string& file, std::string prefix,
         std::vector<Diagnostic>* errors)
      : table_(table), file_(file), prefix_(std::move(prefix)), errors_(errors) {}

  void Error(const toml::node* node, const std::string& name, const std::string& rule) {
    const toml::source_region& src = node != nullptr ? node->source() : table_.source();
    errors_->push_back(Diagnostic{file_, static_cast<int>(src.begin.line),
                                  static_cast<int>(src.begin.column), prefix_ + name, rule});
  }

  const toml::node* Get(const char* name, bool required) {
    seen_.insert(name);
    const toml::node* node = table_.get(name);
    if (node == nullptr && required) Error(nullptr, name, "missing key (required)");
    return node;
  }

  void Number(const char* name, double* out, Bounds bounds, bool required = false) {
    const toml::node* node = Get(name, required);
    if (node == nullptr) return;
    const std::optional<double> v = AsNumber(*node);
    if (!v) {
      Error(node, name, std::string("must be a number, got ") + io::TomlTypeName(*node));
    } else if (!bounds.Contains(*v)) {
      Error(node, name, "must be in " + bounds.Describe() + " (got " + FormatNumber(*v) + ")");
    } else {
      *out = *v;
    }
  }

  template <class I>
  void Integer(const char* name, I* out, std::int64_t min, std::int64_t max, bool required = false) {
    const toml::node* node = Get(name, required);
    if (node == nullptr) return;
    const auto* i = node->as_integer();
    if (i == nullptr) {
      Error(node, name, std::string("must be an integer, got ") + io::TomlTypeName(*node));
    } else if (i->get() < min || i->get() > max) {
      Error(node, name, "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                            "] (got " + std::to_string(i->get()) + ")");
    } else {
      *out = static_cast<I>(i->get());
    }
  }

  // A non-empty string; `allowed` (if not empty) lists the accepted values.
  void String(const char* name, std::string* out, bool required,
              const std::vector<std::string>& allowed = {}) {
    const toml::node* node = Get(name, required);
    if (node == nullptr) return;
    const auto* s = node->as_string();
    if (s == nullptr) {
      Error(node, name, std::string("must be a string, got ") + io::TomlTypeName(*node));
    } else if (s->get().empty()) {
      Error(node, name, "must not be empty");
    } else if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s->get()) == allowed.end()) {
      Error(node, name, "must be one of " + Join(allowed) + " (got \"" + s->get() + "\")");
    } else {
      *out = s->get();
    }
  }

  // A 3-vector of numbers inside `bounds`.
  bool Vector3(const toml::node* node, const std::string& name, Vector3d* out, Bounds bounds) {
    const toml::array* arr = node->as_array();
    if (arr == nullptr || arr->size() != 3) {
      Error(node, name, "must be an array of 3 numbers [north, east, down] in m");
      return false;
    }
    bool ok = true;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::optional<double> v = AsNumber((*arr)[k]);
      if (!v || !bounds.Contains(*v)) {
        Error(&(*arr)[k], name + "[" + std::to_string(k) + "]",
              "must be a number in " + bounds.Describe() + " m");
        ok = false;
      } else {
        (*out)(static_cast<int>(k)) = *v;
      }
    }
    return ok;
  }

  const toml::table* Section(const char* name) {
    const toml::node* node = Get(name, false);
    if (node == nullptr) return nullptr;
    if (!node->is_table()) {
      Error(node, name, std::string("must be a table, got ") + io::TomlTypeName(*node));
      return nullptr;
    }
    return node->as_table();
  }

  void Finish() {
    for (const auto& [key, node] : table_) {
      const std::string k(key.str());
      if (seen_.count(k) == 0) Error(&node, k, "unknown key");
    }
  }

  static std::string Join(const std::vector<std::string>& values) {
    std::string out;
    for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + values[i];
    return out;
  }

  const std::string& prefix() const { return prefix_; }
  const std::string& file() const { return file_; }
  std::vector<Diagnostic>* errors() { return errors_; }

 private:
  const toml::table& table_;
  const std::string& file_;
  std::string prefix_;
  std::vector<Diagnostic>* errors_;
  std::set<std::string> seen_;
};

// What a dispersed parameter may take.
struct ParameterRule {
  bool names = false;                 // true: names from `allowed`; false: numbers in `bounds`
  std::vector<std::string> allowed;
  Bounds bounds;
  bool signs_only = false;            // numbers must be exactly −1 or +1
};

// Parses a dispersion: a number (constant), a string (one name), or an inline table
// { dist = "constant" | "uniform" | "normal" | "truncated_normal" | "choice", ... }.
void ReadDispersion(Reader* reader, const char* name, Dispersion* out, const ParameterRule& rule) {
  const toml::node* node = reader->Get(name, false);
  if (node == nullptr) return;
  const std::string key = reader->prefix() + name;
  std::vector<Diagnostic>* errors = reader->errors();
  const std::size_t errors_before = errors->size();
  Dispersion d;
  if (const std::optional<double> v = AsNumber(*node)) {
    d = Constant{*v};
  } else if (const auto* s = node->as_string()) {
    d = Choice{{s->get()}, {}};
  } else if (const toml::table* t = node->as_table()) {
    Reader sub(*t, reader->file(), key + ".", errors);
    std::string dist;
    sub.String("dist", &dist, true, {"constant", "uniform", "normal", "truncated_normal", "choice"});
    const Bounds any;
    if (dist == "constant") {
      Constant c;
      sub.Number("value", &c.value, any, true);
      d = c;
    } else if (dist == "uniform") {
      Uniform u;
      sub.Number("min", &u.min, any, true);
      sub.Number("max", &u.max, any, true);
      d = u;
    } else if (dist == "normal") {
      Normal n;
      sub.Number("mean", &n.mean, any, true);
      sub.Number("sd", &n.sd, any, true);
      d = n;
    } else if (dist == "truncated_normal") {
      TruncatedNormal n;
      sub.Number("mean", &n.mean, any, true);
      sub.Number("sd", &n.sd, any, true);
      sub.Number("min", &n.min, any, true);
      sub.Number("max", &n.max, any, true);
      d = n;
    } else if (dist == "choice") {
      Choice c;
      if (const toml::node* values = sub.Get("values", true)) {
        const toml::array* arr = values->as_array();
        if (arr == nullptr || arr->empty()) {
          sub.Error(values, "values", "must be a non-empty array of numbers or of names");
        } else {
          for (std::size_t k = 0; k < arr->size(); ++k) {
            const toml::node& e = (*arr)[k];
            if (const std::optional<double> number = AsNumber(e)) {
              c.values.emplace_back(*number);
            } else if (const auto* name_node = e.as_string()) {
              c.values.emplace_back(name_node->get());
            } else {
              sub.Error(&e, "values[" + std::to_string(k) + "]",
                        std::string("must be a number or a string, got ") + io::TomlTypeName(e));
            }
          }
        }
      }
      if (const toml::node* weights = sub.Get("weights", false)) {
        const toml::array* arr = weights->as_array();
        if (arr == nullptr) {
          sub.Error(weights, "weights", "must be an array of numbers >= 0");
        } else {
          for (std::size_t k = 0; k < arr->size(); ++k) {
            const std::optional<double> weight = AsNumber((*arr)[k]);
            if (!weight) {
              sub.Error(&(*arr)[k], "weights[" + std::to_string(k) + "]", "must be a number >= 0");
            } else {
              c.weights.push_back(*weight);
            }
          }
        }
      }
      d = c;
    }
    sub.Finish();
  } else {
    reader->Error(node, name, std::string("must be a number, a name or a dispersion table "
                                          "{ dist = ... }, got ") + io::TomlTypeName(*node));
    return;
  }
  if (errors->size() != errors_before) return;
  // Rules of the dispersion itself (dispersion.h), at the node's position.
  for (Diagnostic diag : Validate(d, key)) {
    const std::string sub_key = diag.key;
    diag.key.clear();
    reader->Error(node, sub_key.substr(reader->prefix().size()), diag.rule);
  }
  if (errors->size() != errors_before) return;
  // Rules of the parameter: the dispersion's whole support inside the parameter's domain.
  auto fail = [&](const std::string& what) { reader->Error(node, name, what); };
  if (rule.names) {
    const auto* choice = std::get_if<Choice>(&d);
    if (choice == nullptr) {
      fail("must be a name or a choice of names among " + Reader::Join(rule.allowed));
      return;
    }
    std::set<std::string> seen;
    for (const ChoiceValue& v : choice->values) {
      const auto* s = std::get_if<std::string>(&v);
      if (s == nullptr) {
        fail("choice values must be names among " + Reader::Join(rule.allowed));
        return;
      }
      if (std::find(rule.allowed.begin(), rule.allowed.end(), *s) == rule.allowed.end()) {
        fail("unknown value \"" + *s + "\" (must be one of " + Reader::Join(rule.allowed) + ")");
      } else if (!seen.insert(*s).second) {
        fail("value \"" + *s + "\" appears twice");
      }
    }
  } else {
    const Bounds& b = rule.bounds;
    const std::string domain = "must lie in " + b.Describe();
    std::visit(
        [&](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, Constant>) {
            if (!b.Contains(x.value)) fail(domain + " (got " + FormatNumber(x.value) + ")");
          } else if constexpr (std::is_same_v<T, Uniform>) {
            if (!b.Contains(x.min) || !b.Contains(x.max)) {
              fail("support [" + FormatNumber(x.min) + ", " + FormatNumber(x.max) + "] " + domain);
            }
          } else if constexpr (std::is_same_v<T, Normal>) {
            if (b.bounded()) {
              fail("a normal is unbounded but the value " + domain +
                   "; use dist = \"truncated_normal\" with min and max inside it");
            }
          } else if constexpr (std::is_same_v<T, TruncatedNormal>) {
            if (!b.Contains(x.min) || !b.Contains(x.max)) {
              fail("truncation [" + FormatNumber(x.min) + ", " + FormatNumber(x.max) + "] " + domain);
            }
          } else {
            for (const ChoiceValue& v : x.values) {
              const auto* number = std::get_if<double>(&v);
              if (number == nullptr) {
                fail("choice values must be numbers");
                return;
              }
              if (!b.Contains(*number)) fail("choice value " + FormatNumber(*number) + " " + domain);
            }
          }
        },
        d);
    if (rule.signs_only) {
      const auto* c = std::get_if<Constant>(&d);
      const auto* choice = std::get_if<Choice>(&d);
      bool ok = c != nullptr ? std::abs(c->value) == 1.0 : choice != nullptr;
      if (choice != nullptr) {
        for (const ChoiceValue& v : choice->values) {
          const auto* number = std::get_if<double>(&v);
          ok = ok && number != nullptr && std::abs(*number) == 1.0;
        }
      }
      if (!ok) fail("must be -1 or 1, or a choice of them");
    }
  }
  if (errors->size() == errors_before) *out = std::move(d);
}

std::string ResolvePath(const std::string& written, const std::string& base_directory) {
  const std::filesystem::path p(written);
  if (p.is_absolute() || base_directory.empty()) return p.lexically_normal().string();
  return (std::filesystem::path(base_directory) / p).lexically_normal().string();
}

void CheckFile(Reader* reader, const toml::node* node, const char* name, const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    reader->Error(node, name, "file '" + path + "' does not exist or is not a regular file");
  }
}

void ReadCampaignSection(Reader* r, const std::string& base_directory, CampaignSpec* spec) {
  r->String("name", &spec->name, true);
  r->Integer("seed", &spec->seed, 0, std::numeric_limits<std::int64_t>::max(), true);
  r->Integer("flights", &spec->flights, 1, kMaxFlights, true);
  std::string design = "mc";
  r->String("design", &design, false, {"mc", "lhs", "sobol"});
  spec->design = ParseDesignKind(design).value_or(DesignKind::kMonteCarlo);
  if (const toml::node* node = r->Get("arms", false)) {
    const toml::array* arr = node->as_array();
    if (arr == nullptr || arr->empty()) {
      r->Error(node, "arms", "must be a non-empty array of arm names (shc, reconfig_only, no_ftc, oracle_fdd)");
    } else {
      spec->arms.clear();
      for (std::size_t k = 0; k < arr->size(); ++k) {
        const toml::node& e = (*arr)[k];
        const auto* s = e.as_string();
        const std::string key = "arms[" + std::to_string(k) + "]";
        const std::optional<Arm> arm = s != nullptr ? ArmFromName(s->get()) : std::nullopt;
        if (!arm) {
          r->Error(&e, key, "must be one of " + JoinedNamesIn(kArmNames) + " (got " +
                                (s != nullptr ? "\"" + s->get() + "\"" : std::string(io::TomlTypeName(e))) + ")");
        } else if (std::find(spec->arms.begin(), spec->arms.end(), *arm) != spec->arms.end()) {
          r->Error(&e, key, "arm \"" + s->get() + "\" appears twice");
        } else {
          spec->arms.push_back(*arm);
        }
      }
    }
  }
  r->Number("duration_s", &spec->duration_s, Bounds{0.02, kMaxDurationS});
  const toml::node* model = r->Get("model", true);
  r->String("model", &spec->model, true);
  if (model != nullptr && !spec->model.empty()) {
    spec->model_path = ResolvePath(spec->model, base_directory);
    CheckFile(r, model, "model", spec->model_path);
  }
  const toml::node* lnn = r->Get("lnn_weights", false);
  r->String("lnn_weights", &spec->lnn_weights, false);
  if (lnn != nullptr && !spec->lnn_weights.empty()) {
    spec->lnn_weights_path = ResolvePath(spec->lnn_weights, base_directory);
    CheckFile(r, lnn, "lnn_weights", spec->lnn_weights_path);
  }
  r->Finish();
}

void ReadSceneSection(Reader* r, Scene* scene) {
  const Bounds extent{-kMaxSceneExtentM, kMaxSceneExtentM};
  if (const toml::node* node = r->Get("path", false)) {
    const toml::array* arr = node->as_array();
    if (arr == nullptr || arr->empty()) {
      r->Error(node, "path", "must be a non-empty array of [north, east, down] nodes in m");
    } else {
      scene->path.clear();
      for (std::size_t k = 0; k < arr->size(); ++k) {
        Vector3d p = Vector3d::Zero();
        if (!r->Vector3(&(*arr)[k], "path[" + std::to_string(k) + "]", &p, extent)) continue;
        // A zero-length leg has no direction: the planner would reject it in every flight.
        if (k > 0 && scene->path.size() == k && (p - scene->path.back()).norm() < kMinPathLegM) {
          r->Error(&(*arr)[k], "path[" + std::to_string(k) + "]",
                   "must be at least " + FormatNumber(kMinPathLegM) + " m from path[" + std::to_string(k - 1) +
                       "] (consecutive nodes coincide)");
        }
        scene->path.push_back(p);
      }
    }
  }
  if (const toml::node* node = r->Get("obstacles", false)) {
    const toml::array* arr = node->as_array();
    if (arr == nullptr) {
      r->Error(node, "obstacles", "must be an array of tables { center = [n, e, d], radius_m = r }");
    } else {
      scene->obstacles.clear();
      for (std::size_t k = 0; k < arr->size(); ++k) {
        const std::string key = "obstacles[" + std::to_string(k) + "]";
        const toml::table* t = (*arr)[k].as_table();
        if (t == nullptr) {
          r->Error(&(*arr)[k], key, "must be a table { center = [n, e, d], radius_m = r }");
          continue;
        }
        Reader o(*t, r->file(), r->prefix() + key + ".", r->errors());
        SphereObstacle obstacle;
        if (const toml::node* c = o.Get("center", true)) o.Vector3(c, "center", &obstacle.center, extent);
        o.Number("radius_m", &obstacle.radius_m, Bounds{1e-3, kMaxSceneExtentM}, true);
        o.Finish();
        scene->obstacles.push_back(obstacle);
      }
    }
  }
  r->Number("goal_tolerance_m", &scene->goal_tolerance_m, Bounds{1e-3, kMaxSceneExtentM});
  r->Number("reference_spacing_m", &scene->reference_spacing_m, Bounds{1e-3, kMaxSceneExtentM});
  r->Finish();
}

void ReadFaultSection(Reader* r, double duration_s, FaultSpec* fault) {
  r->Number("fault_free_share", &fault->fault_free_share, Bounds{0.0, 1.0});
  ParameterRule actuator{true, NamesIn(model::kActuatorNames, 0, model::kNumFailableActuators), {}, false};
  ReadDispersion(r, "actuator", &fault->actuator, actuator);
  ParameterRule kind{true, NamesIn(model::kFaultKindNames, 1), {}, false};  // every kind but "none"
  ReadDispersion(r, "kind", &fault->kind, kind);
  ReadDispersion(r, "time_s", &fault->time_s, ParameterRule{false, {}, Bounds{0.0, duration_s}, false});
  ReadDispersion(r, "lambda", &fault->lambda, ParameterRule{false, {}, Bounds{0.0, 1.0}, false});
  ReadDispersion(r, "bias", &fault->bias, ParameterRule{false, {}, Bounds{-1.0, 1.0}, false});
  ReadDispersion(r, "ramp_s", &fault->ramp_s, ParameterRule{false, {}, Bounds{0.0, duration_s}, false});
  ReadDispersion(r, "hard_over_position", &fault->hard_over_position,
                 ParameterRule{false, {}, Bounds{-1.0, 1.0}, true});
  r->Finish();
}

void ReadFddSection(Reader* r, FddSpec* f) {
  r->Number("threshold", &f->threshold, Bounds{1e-12, 1e12});
  r->Integer("persistence", &f->persistence, 1, fdd::kMaxPersistence);
  r->Integer("isolation_window", &f->isolation_window, 1, fdd::kMaxIsolationWindow);
  r->Integer("isolation_hold", &f->isolation_hold, 1, kMaxIsolationHold);
  r->Number("identification_delay_s", &f->identification_delay_s, Bounds{0.0, kMaxDurationS});
  r->Number("lambda_grid", &f->lambda_grid, Bounds{1e-3, 1.0});
  r->Finish();
}

void ApplyFdd(const FddSpec& f, fdd::DiagnoserOptions* options) {
  options->detector.threshold = f.threshold;
  options->detector.persistence = f.persistence;
  options->isolation.window = f.isolation_window;
  options->isolation.hold = f.isolation_hold;
}

// ---- the world: [environment], [plant], [sensors] (new sections, read by functions of their own) ----

constexpr double kMaxWindSpeed = 30.0;       // m/s: the model's wind range (parameters.h)
constexpr double kMaxVerticalWind = 10.0;
constexpr double kMaxW20 = 30.0;             // m/s: beyond "severe" (23.2)
const char* const kBiasKeys[] = {"position_bias_m", "velocity_bias_m_s", "attitude_bias_rad", "rate_bias_rad_s"};
// Largest bias per group: a position fix 10 m off, 2 m/s, 0.2 rad (11°), 0.2 rad/s.
constexpr double kMaxBias[] = {10.0, 2.0, 0.2, 0.2};
const char* const kNoiseKeys[] = {"position_noise_scale", "velocity_noise_scale", "attitude_noise_scale",
                                  "rate_noise_scale"};

ParameterRule Numbers(double lo, double hi) { return ParameterRule{false, {}, Bounds{lo, hi}, false}; }

void ReadEnvironmentSection(Reader* r, EnvironmentSpec* e) {
  ReadDispersion(r, "wind_speed_m_s", &e->wind_speed_m_s, Numbers(0.0, kMaxWindSpeed));
  ReadDispersion(r, "wind_from_deg", &e->wind_from_deg, Numbers(-360.0, 360.0));
  ReadDispersion(r, "wind_up_m_s", &e->wind_up_m_s, Numbers(-kMaxVerticalWind, kMaxVerticalWind));
  std::string turbulence = "none";
  r->String("turbulence", &turbulence, false, {"none", "dryden"});
  e->dryden = turbulence == "dryden";
  ReadDispersion(r, "w20_m_s", &e->w20_m_s, Numbers(0.0, kMaxW20));
  ReadDispersion(r, "altitude_m", &e->altitude_m, Numbers(model::kMinLowAltitudeM, model::kMaxLowAltitudeM));
  if (!e->dryden) {
    for (const char* key : {"w20_m_s", "altitude_m"}) {
      if (const toml::node* node = r->Get(key, false)) r->Error(node, key, "only with turbulence = \"dryden\"");
    }
  }
  r->Finish();
}

// [lo, hi] of a numeric dispersion; nullopt for a normal (unbounded).
std::optional<std::pair<double, double>> Support(const Dispersion& d) {
  return std::visit(
      [](const auto& x) -> std::optional<std::pair<double, double>> {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, Constant>) {
          return std::pair{x.value, x.value};
        } else if constexpr (std::is_same_v<T, Uniform> || std::is_same_v<T, TruncatedNormal>) {
          return std::pair{x.min, x.max};
        } else if constexpr (std::is_same_v<T, Normal>) {
          return std::nullopt;
        } else {
          double lo = std::numeric_limits<double>::infinity(), hi = -lo;
          for (const ChoiceValue& v : x.values) {
            lo = std::min(lo, std::get<double>(v));
            hi = std::max(hi, std::get<double>(v));
          }
          return std::pair{lo, hi};
        }
      },
      d);
}

// The rule of one [plant] entry: the support (times the model's value for [plant.scale]) inside
// the parameter's range; a [plant.scale] factor > 0. Empty when it holds.
std::string PlantRule(const PlantDispersion& p, const model::Range& range) {
  const std::optional<std::pair<double, double>> support = Support(p.dispersion);
  const bool unbounded = range.min <= -1e300 && range.max >= 1e300;
  if (!support) {
    if (p.scale || !unbounded) return "a normal is unbounded; use dist = \"truncated_normal\" with min and max";
    return "";
  }
  const auto [lo, hi] = *support;
  const std::string text = "[" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
  if (p.scale) {
    if (!(lo > 0.0) || !std::isfinite(hi)) return "scale factor support " + text + " must be > 0";
    if (!model::InRange(range, lo * p.nominal) || !model::InRange(range, hi * p.nominal)) {
      return "support " + text + " x model value " + FormatNumber(p.nominal) + " = [" + FormatNumber(lo * p.nominal) +
             ", " + FormatNumber(hi * p.nominal) + "] leaves the parameter's range: must be " +
             model::DescribeRange(range);
    }
    return "";
  }
  if (!model::InRange(range, lo) || !model::InRange(range, hi)) {
    return "support " + text + " leaves the parameter's range: must be " + model::DescribeRange(range);
  }
  return "";
}

// [plant] (absolute values) or [plant.scale] (factors): tables of model sections, keys the model
// file's own names (body.mass_kg = ...).
void ReadPlantTable(const toml::table& table, const std::string& file, bool scale, std::vector<Diagnostic>* errors,
                    std::vector<PlantDispersion>* out) {
  Reader top(table, file, scale ? "plant.scale." : "plant.", errors);
  model::HeliParameters defaults;
  for (const auto& [section_key, section_node] : table) {
    const std::string section(section_key.str());
    top.Get(section.c_str(), false);
    if (!scale && section == "scale") continue;
    const toml::table* t = section_node.as_table();
    if (t == nullptr) {
      top.Error(&section_node, section, "must be a table of model parameters (e.g. body.mass_kg = ...)");
      continue;
    }
    Reader r(*t, file, top.prefix() + section + ".", errors);
    for (const auto& [key, node] : *t) {
      const std::string name = section + "." + std::string(key.str());
      const std::string local(key.str());
      r.Get(local.c_str(), false);
      const std::optional<model::ParameterRef> ref = model::FindParameter(&defaults, name);
      if (!ref) {
        r.Error(&node, local, "unknown model parameter (must be a numeric key of the model file, e.g. body.mass_kg)");
        continue;
      }
      if (section == "environment" || section == "sensors" || section == "integration") {
        r.Error(&node, local, "not a plant dispersion: wind in [environment], sensor errors in [sensors]; the "
                              "integration settings are not dispersed");
        continue;
      }
      PlantDispersion p;
      p.name = name;
      p.scale = scale;
      p.nominal = *ref->value;
      p.line = static_cast<int>(node.source().begin.line);
      p.column = static_cast<int>(node.source().begin.column);
      const std::size_t before = errors->size();
      ReadDispersion(&r, local.c_str(), &p.dispersion, ParameterRule{false, {}, Bounds{}, false});
      if (errors->size() != before) continue;
      for (const PlantDispersion& other : *out) {
        if (other.name == name) r.Error(&node, local, "appears in both [plant] and [plant.scale]");
      }
      if (const std::string rule = PlantRule(p, ref->range); !rule.empty()) {
        r.Error(&node, local, rule);
        continue;
      }
      out->push_back(std::move(p));
    }
  }
}

void ReadPlantSection(const toml::table& table, const std::string& file, std::vector<Diagnostic>* errors,
                      std::vector<PlantDispersion>* out) {
  ReadPlantTable(table, file, false, errors, out);
  if (const toml::node* node = table.get("scale")) {
    if (const toml::table* t = node->as_table()) {
      ReadPlantTable(*t, file, true, errors, out);
    } else {
      errors->push_back(Diagnostic{file, static_cast<int>(node->source().begin.line),
                                   static_cast<int>(node->source().begin.column), "plant.scale",
                                   "must be a table of model parameters (factors on the model's values)"});
    }
  }
  // Design coordinates in the model's Visit order, not the file's.
  model::HeliParameters defaults;
  std::vector<std::string> order;
  for (const model::ParameterRef& ref : model::ScalarParameters(&defaults)) order.push_back(ref.name);
  auto rank = [&order](const PlantDispersion& p) { return std::find(order.begin(), order.end(), p.name) - order.begin(); };
  std::stable_sort(out->begin(), out->end(),
                   [&rank](const PlantDispersion& a, const PlantDispersion& b) { return rank(a) < rank(b); });
}

// The [plant] rules again with the loaded model's values (a [plant.scale] support depends on them).
void CheckPlantAgainstModel(const model::HeliParameters& params, CampaignSpec* spec, std::vector<Diagnostic>* errors) {
  model::HeliParameters copy = params;
  for (PlantDispersion& p : spec->plant) {
    const std::optional<model::ParameterRef> ref = model::FindParameter(&copy, p.name);
    SHC_CHECK(ref.has_value()) << p.name;
    p.nominal = *ref->value;
    if (const std::string rule = PlantRule(p, ref->range); !rule.empty()) {
      errors->push_back(Diagnostic{spec->file, p.line, p.column, std::string(p.scale ? "plant.scale." : "plant.") + p.name,
                                   rule + " (model " + spec->model_path + ")"});
    }
  }
}

void ReadSensorsSection(Reader* r, SensorErrorSpec* s) {
  for (int g = 0; g < kNumSensorGroups; ++g) {
    const char* key = kBiasKeys[g];
    const toml::node* node = r->Get(key, false);
    if (node != nullptr && node->is_array()) {
      const toml::array& arr = *node->as_array();
      Vector3d v = Vector3d::Zero();
      bool ok = arr.size() == 3;
      for (std::size_t k = 0; ok && k < 3; ++k) {
        const std::optional<double> x = AsNumber(arr[k]);
        ok = x && std::isfinite(*x) && std::abs(*x) <= kMaxBias[g];
        if (ok) v(static_cast<int>(k)) = *x;
      }
      if (ok) {
        s->bias_axes[g] = v;
      } else {
        r->Error(node, key, "must be an array of 3 numbers [x, y, z] in [-" + FormatNumber(kMaxBias[g]) + ", " +
                                FormatNumber(kMaxBias[g]) + "] (got " + std::to_string(arr.size()) +
                                " elements), or a dispersion drawn per axis");
      }
      continue;
    }
    ReadDispersion(r, key, &s->bias[g], Numbers(-kMaxBias[g], kMaxBias[g]));
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (r->Get(kNoiseKeys[g], false) == nullptr) continue;
    Dispersion d = Constant{1.0};
    const std::size_t before = r->errors()->size();
    ReadDispersion(r, kNoiseKeys[g], &d, Numbers(0.0, kMaxNoiseScale));
    if (r->errors()->size() == before) s->noise_scale[g] = d;
  }
  r->Finish();
}

void ReadWorldSections(Reader* top, CampaignSpec* spec) {
  if (const toml::table* t = top->Section("environment")) {
    Reader r(*t, top->file(), "environment.", top->errors());
    ReadEnvironmentSection(&r, &spec->environment);
    spec->has_world = true;
  }
  if (const toml::table* t = top->Section("plant")) {
    ReadPlantSection(*t, top->file(), top->errors(), &spec->plant);
    spec->has_world = true;
  }
  if (const toml::table* t = top->Section("sensors")) {
    Reader r(*t, top->file(), "sensors.", top->errors());
    ReadSensorsSection(&r, &spec->sensors);
    spec->has_world = true;
  }
}

// ---- canonical JSON --------------------------------------------------------------------------

Json ChoiceValueJson(const ChoiceValue& v) {
  if (const auto* d = std::get_if<double>(&v)) return *d;
  return std::get<std::string>(v);
}

Json DispersionJson(const Dispersion& d) {
  return std::visit(
      [](const auto& x) -> Json {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, Constant>) {
          return Json{{"dist", "constant"}, {"value", x.value}};
        } else if constexpr (std::is_same_v<T, Uniform>) {
          return Json{{"dist", "uniform"}, {"min", x.min}, {"max", x.max}};
        } else if constexpr (std::is_same_v<T, Normal>) {
          return Json{{"dist", "normal"}, {"mean", x.mean}, {"sd", x.sd}};
        } else if constexpr (std::is_same_v<T, TruncatedNormal>) {
          return Json{{"dist", "truncated_normal"}, {"mean", x.mean}, {"sd", x.sd}, {"min", x.min},
                      {"max", x.max}};
        } else {
          Json values = Json::array(), weights = Json::array();
          for (const ChoiceValue& v : x.values) values.push_back(ChoiceValueJson(v));
          for (std::size_t i = 0; i < x.values.size(); ++i) {
            weights.push_back(x.weights.empty() ? 1.0 : x.weights[i]);
          }
          return Json{{"dist", "choice"}, {"values", values}, {"weights", weights}};
        }
      },
      d);
}

Json Vector3Json(const Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// [obstacles] present with anything but the identity (offset 0, scale 1).
bool HasObstacleDispersion(const CampaignSpec& s) {
  const auto* offset = std::get_if<Constant>(&s.obstacle_offset_m);
  const auto* scale = std::get_if<Constant>(&s.obstacle_radius_scale);
  return offset == nullptr || scale == nullptr || offset->value != 0.0 || scale->value != 1.0;
}

// The flight's obstacles [{center, radius_m}], each moved by `offset` and scaled by `scale`.
Json ObstaclesJson(const std::vector<SphereObstacle>& obstacles, const Vector3d& offset, double scale) {
  Json j = Json::array();
  for (const SphereObstacle& o : obstacles) {
    j.push_back(Json{{"center", Vector3Json(o.center + offset)}, {"radius_m", o.radius_m * scale}});
  }
  return j;
}


Json AddWorldJsonValue(const std::optional<Dispersion>& d) { return d ? DispersionJson(*d) : Json(); }

// The world sections of the resolved spec.
void AddWorldJson(const CampaignSpec& s, Json* resolved) {
  const EnvironmentSpec& e = s.environment;
  (*resolved)["environment"] = {{"wind_speed_m_s", DispersionJson(e.wind_speed_m_s)},
                                {"wind_from_deg", DispersionJson(e.wind_from_deg)},
                                {"wind_up_m_s", DispersionJson(e.wind_up_m_s)},
                                {"turbulence", e.dryden ? "dryden" : "none"},
                                {"w20_m_s", DispersionJson(e.w20_m_s)},
                                {"altitude_m", DispersionJson(e.altitude_m)}};
  Json plant = Json::object(), scale = Json::object();
  for (const PlantDispersion& p : s.plant) (p.scale ? scale : plant)[p.name] = DispersionJson(p.dispersion);
  plant["scale"] = scale;
  (*resolved)["plant"] = plant;
  Json sensors = Json::object();
  for (int g = 0; g < kNumSensorGroups; ++g) {
    const auto& axes = s.sensors.bias_axes[g];
    sensors[kBiasKeys[g]] = axes ? Vector3Json(*axes) : DispersionJson(s.sensors.bias[g]);
    sensors[kNoiseKeys[g]] = AddWorldJsonValue(s.sensors.noise_scale[g]);
  }
  (*resolved)["sensors"] = sensors;
}

Json ResolvedJson(const CampaignSpec& s) {
  Json arms = Json::array();
  for (Arm a : s.arms) arms.push_back(ArmName(a));
  Json campaign = {{"name", s.name},          {"seed", s.seed},
                   {"flights", s.flights},    {"design", ToString(s.design)},
                   {"arms", arms},            {"duration_s", s.duration_s},
                   {"model", s.model},        {"lnn_weights", s.lnn_weights}};
  Json path = Json::array(), obstacles = Json::array();
  for (const Vector3d& p : s.scene.path) path.push_back(Vector3Json(p));
  for (const SphereObstacle& o : s.scene.obstacles) {
    obstacles.push_back(Json{{"center", Vector3Json(o.center)}, {"radius_m", o.radius_m}});
  }
  Json scene = {{"path", path},
                {"obstacles", obstacles},
                {"goal_tolerance_m", s.scene.goal_tolerance_m},
                {"reference_spacing_m", s.scene.reference_spacing_m}};
  const FaultSpec& f = s.fault;
  Json fault = {{"fault_free_share", f.fault_free_share},
                {"actuator", DispersionJson(f.actuator)},
                {"kind", DispersionJson(f.kind)},
                {"time_s", DispersionJson(f.time_s)},
                {"lambda", DispersionJson(f.lambda)},
                {"bias", DispersionJson(f.bias)},
                {"ramp_s", DispersionJson(f.ramp_s)},
                {"hard_over_position", DispersionJson(f.hard_over_position)}};
  Json fdd = {{"threshold", s.fdd.threshold},
              {"persistence", s.fdd.persistence},
              {"isolation_window", s.fdd.isolation_window},
              {"isolation_hold", s.fdd.isolation_hold},
              {"identification_delay_s", s.fdd.identification_delay_s},
              {"lambda_grid", s.fdd.lambda_grid}};
  Json traces = {{"policy", ToString(s.traces.policy)}, {"first", s.traces.first}, {"every", s.traces.every}};
  Json resolved{{"campaign", campaign},
              {"controller", {{"mode", ToString(s.controller_mode)}}},
              {"scene", scene},
              {"fault", fault},
              {"fdd", fdd},
              {"noise", {{"scale", DispersionJson(s.noise_scale)}}},
              {"initial", {{"position_offset_m", DispersionJson(s.position_offset_m)}}},
              {"envelope",
               {{"max_attitude_rad", s.max_attitude_rad}, {"max_path_deviation_m", s.max_path_deviation_m}}},
              {"traces", traces}};
  if (AnySafetyLimit(s.safety)) resolved["safety"] = SafetyJson(s.safety);
  if (HasObstacleDispersion(s)) {
    resolved["obstacles"] = {{"center_offset_m", DispersionJson(s.obstacle_offset_m)},
                             {"radius_scale", DispersionJson(s.obstacle_radius_scale)}};
  }  // absent: spec hash unchanged
  if (s.has_world) AddWorldJson(s, &resolved);  // absent: the spec hash of a still-air spec is unchanged
  return resolved;
}

// ---- controller mode ---

}  // namespace

const char* ToString(ControllerMode mode) { return mode == ControllerMode::kLqr ? "lqr" : "lmi"; }

namespace {

// ---- sampling --------------------------------------------------------------------------------

// A dispersion consumes a coordinate only if it varies: a one-value Choice is a constant.
Coordinate Consumes(const Dispersion& d) {
  if (const auto* c = std::get_if<Choice>(&d)) {
    return c->values.size() > 1 ? Coordinate::kStratified : Coordinate::kNone;
  }
  return CoordinateOf(d);
}

bool HasFaultFreeStratum(const FaultSpec& f) { return f.fault_free_share > 0.0 && f.fault_free_share < 1.0; }

// Hands out a flight's coordinates in the documented order.
class PointCursor {
 public:
  explicit PointCursor(FlightPoint point) : point_(std::move(point)) {}
  ChoiceValue Draw(const Dispersion& d) {
    switch (Consumes(d)) {
      case Coordinate::kNone: return Nominal(d);
      case Coordinate::kContinuous:
        SHC_CHECK(next_continuous_ < point_.continuous.size()) << "design has too few continuous dims";
        return Sample(d, point_.continuous[next_continuous_++]);
      case Coordinate::kStratified:
        SHC_CHECK(next_stratified_ < point_.stratified.size()) << "design has too few stratified dims";
        return Sample(d, point_.stratified[next_stratified_++]);
    }
    return Nominal(d);
  }
  double DrawNumber(const Dispersion& d) { return std::get<double>(Draw(d)); }
  std::string DrawName(const Dispersion& d) { return std::get<std::string>(Draw(d)); }
  double DrawStratum() {
    SHC_CHECK(next_stratified_ < point_.stratified.size()) << "design has too few stratified dims";
    return point_.stratified[next_stratified_++];
  }
  const FlightPoint& point() const { return point_; }

 private:
  FlightPoint point_;
  std::size_t next_continuous_ = 0;
  std::size_t next_stratified_ = 0;
};

// The world's coordinates, after every other (spec.h): environment, plant, sensor bias, noise.
template <class Count>
void CountWorldDims(const CampaignSpec& spec, Count count) {
  const EnvironmentSpec& e = spec.environment;
  for (const Dispersion* d : {&e.wind_speed_m_s, &e.wind_from_deg, &e.wind_up_m_s, &e.w20_m_s, &e.altitude_m}) {
    count(*d, 1);
  }
  for (const PlantDispersion& p : spec.plant) count(p.dispersion, 1);
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (!spec.sensors.bias_axes[g]) count(spec.sensors.bias[g], 3);
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (spec.sensors.noise_scale[g]) count(*spec.sensors.noise_scale[g], 1);
  }
}

World DrawWorld(const CampaignSpec& spec, PointCursor* cursor) {
  World w;
  const EnvironmentSpec& e = spec.environment;
  w.wind_speed_m_s = cursor->DrawNumber(e.wind_speed_m_s);
  w.wind_from_deg = cursor->DrawNumber(e.wind_from_deg);
  w.wind_up_m_s = cursor->DrawNumber(e.wind_up_m_s);
  w.dryden = e.dryden;
  w.w20_m_s = cursor->DrawNumber(e.w20_m_s);
  w.altitude_m = cursor->DrawNumber(e.altitude_m);
  for (const PlantDispersion& p : spec.plant) {
    const double v = cursor->DrawNumber(p.dispersion);
    w.plant.emplace_back(p.name, p.scale ? v * p.nominal : v);
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (spec.sensors.bias_axes[g]) {
      w.sensor_bias[g] = *spec.sensors.bias_axes[g];
    } else {
      for (int axis = 0; axis < 3; ++axis) w.sensor_bias[g](axis) = cursor->DrawNumber(spec.sensors.bias[g]);
    }
  }
  for (int g = 0; g < kNumSensorGroups; ++g) {
    if (spec.sensors.noise_scale[g]) w.noise_scale[g] = cursor->DrawNumber(*spec.sensors.noise_scale[g]);
  }
  return w;
}

// Every world quantity of a flight (sampled and applied use the same keys); `noise` is the
// flight's [noise] scale, the default of the groups.
Json WorldJson(const World& w, double noise) {
  Json j;
  j["wind_speed_m_s"] = w.wind_speed_m_s;
  j["wind_from_deg"] = w.wind_from_deg;
  j["wind_up_m_s"] = w.wind_up_m_s;
  j["wind_ned_m_s"] = Vector3Json(SteadyWindNed(w));
  j["turbulence"] = w.dryden ? "dryden" : "none";
  j["w20_m_s"] = w.dryden ? Json(w.w20_m_s) : Json();
  j["altitude_m"] = w.dryden ? Json(w.altitude_m) : Json();
  Json plant = Json::object();
  for (const auto& [name, value] : w.plant) plant[name] = value;
  j["plant"] = plant;
  Json bias = Json::object(), scale = Json::object();
  for (int g = 0; g < kNumSensorGroups; ++g) {
    bias[SensorGroupName(g)] = Vector3Json(w.sensor_bias[g]);
    scale[SensorGroupName(g)] = w.noise_scale[g].value_or(noise);
  }
  j["sensor_bias"] = bias;
  j["noise_scale"] = scale;
  return j;
}

// Keys of the parameters a flight applies; the same function serves sampled and applied values.
Json ParametersJson(const FlightSpec& f) {
  const model::ActuatorFault& fault = f.fault;
  Json j;
  j["seed"] = f.seed;
  j["duration_s"] = f.duration_s;
  j["noise_scale"] = f.sensor_noise_scale;
  j["position_offset_m"] = Vector3Json(f.initial_position_offset_m);
  const bool active = fault.active();
  j["fault_free"] = !active;
  j["actuator"] = active ? model::ActuatorName(static_cast<model::Actuator>(fault.actuator)) : "none";
  j["kind"] = active ? model::FaultKindName(fault.kind) : "none";
  j["t_fault_s"] = active ? Json(fault.onset_s) : Json();
  const bool has_lambda = active && (fault.kind == model::FaultKind::kAbrupt ||
                                     fault.kind == model::FaultKind::kIncipient);
  j["lambda"] = has_lambda ? Json(fault.effectiveness) : Json();
  j["bias"] = has_lambda ? Json(fault.bias) : Json();
  j["ramp_s"] = active && fault.kind == model::FaultKind::kIncipient ? Json(fault.ramp_s) : Json();
  j["hard_over_position"] =
      active && fault.kind == model::FaultKind::kHardOver ? Json(fault.hard_over_position) : Json();
  if (!f.world.IsStill()) j["world"] = WorldJson(f.world, f.sensor_noise_scale);
  if (f.obstacles_dispersed) j["obstacles"] = ObstaclesJson(f.scene.obstacles, Vector3d::Zero(), 1.0);
  return j;
}

}  // namespace

const char* ToString(TracePolicy policy) {
  switch (policy) {
    case TracePolicy::kNone: return "none";
    case TracePolicy::kFailures: return "failures";
    case TracePolicy::kFirst: return "first";
    case TracePolicy::kAll: return "all";
  }
  return "none";
}

Result<CampaignSpec> ParseCampaignSpec(const std::string& text, const std::string& file,
                                       const std::string& base_directory) {
  Result<toml::table> parsed = io::ParseTomlText(text, file);  // size and depth limits first
  if (!parsed.ok()) return parsed.errors();
  const toml::table& root = parsed.value();
  std::vector<Diagnostic> errors;
  CampaignSpec spec;
  spec.file = file;
  spec.text = text;
  Reader top(root, file, "", &errors);
  if (const toml::table* t = top.Section("campaign")) {
    Reader r(*t, file, "campaign.", &errors);
    ReadCampaignSection(&r, base_directory, &spec);
  } else if (root.get("campaign") == nullptr) {
    top.Error(nullptr, "campaign", "missing section (required)");
  }
  if (const toml::table* t = top.Section("scene")) {
    Reader r(*t, file, "scene.", &errors);
    ReadSceneSection(&r, &spec.scene);
  }
  if (const toml::table* t = top.Section("fault")) {
    Reader r(*t, file, "fault.", &errors);
    ReadFaultSection(&r, spec.duration_s, &spec.fault);
  } else {
    spec.fault.fault_free_share = 1.0;  // no [fault]: a fault-free campaign
  }
  if (const toml::table* t = top.Section("fdd")) {
    Reader r(*t, file, "fdd.", &errors);
    ReadFddSection(&r, &spec.fdd);
  }
  if (const toml::table* t = top.Section("noise")) {
    Reader r(*t, file, "noise.", &errors);
    ReadDispersion(&r, "scale", &spec.noise_scale, ParameterRule{false, {}, Bounds{0.0, kMaxNoiseScale}, false});
    r.Finish();
  }
  if (const toml::table* t = top.Section("initial")) {
    Reader r(*t, file, "initial.", &errors);
    ReadDispersion(&r, "position_offset_m", &spec.position_offset_m, ParameterRule{false, {}, Bounds{}, false});
    r.Finish();
    const Dispersion& d = spec.position_offset_m;
    // An unbounded normal is allowed per axis; its centre and spread must stay near the start.
    const std::optional<double> mean = Mean(d);
    const auto* normal = std::get_if<Normal>(&d);
    if ((mean && std::abs(*mean) > kMaxInitialOffsetM) || (normal != nullptr && normal->sd > kMaxInitialOffsetM)) {
      r.Error(t->get("position_offset_m"), "position_offset_m",
              "mean and sd must be within " + FormatNumber(kMaxInitialOffsetM) + " m of the start");
    }
  }
  if (const toml::table* t = top.Section("obstacles")) {  // every obstacle moved and scaled alike
    Reader r(*t, file, "obstacles.", &errors);
    ReadDispersion(&r, "center_offset_m", &spec.obstacle_offset_m, Numbers(-kMaxInitialOffsetM, kMaxInitialOffsetM));
    ReadDispersion(&r, "radius_scale", &spec.obstacle_radius_scale, Numbers(0.1, 10.0));
    r.Finish();
  }
  if (const toml::table* t = top.Section("envelope")) {
    Reader r(*t, file, "envelope.", &errors);
    r.Number("max_attitude_rad", &spec.max_attitude_rad, Bounds{1e-3, 3.2});
    r.Number("max_path_deviation_m", &spec.max_path_deviation_m, Bounds{1e-3, kMaxSceneExtentM});
    r.Finish();
  }
  if (const toml::table* t = top.Section("controller")) {
    Reader r(*t, file, "controller.", &errors);
    std::string mode = "lqr";
    r.String("mode", &mode, false, {"lmi", "lqr"});
    spec.controller_mode = mode == "lqr" ? ControllerMode::kLqr : ControllerMode::kLmi;
    r.Finish();
  }
  if (const toml::table* t = top.Section("traces")) {
    Reader r(*t, file, "traces.", &errors);
    std::string policy = "none";
    r.String("policy", &policy, false, {"none", "failures", "first", "all"});
    spec.traces.policy = policy == "failures" ? TracePolicy::kFailures
                         : policy == "first"  ? TracePolicy::kFirst
                         : policy == "all"    ? TracePolicy::kAll
                                              : TracePolicy::kNone;
    r.Integer("first", &spec.traces.first, 0, std::numeric_limits<std::int64_t>::max());
    r.Integer("every", &spec.traces.every, 1, 100000);
    r.Finish();
  }
  if (const toml::table* t = top.Section("safety")) ReadSafetySection(*t, file, &errors, &spec.safety);
  ReadWorldSections(&top, &spec);
  top.Finish();
  if (errors.empty()) {
    for (Diagnostic d : ValidateDesign(spec.design, static_cast<std::uint64_t>(spec.flights), DimsOf(spec))) {
      d.file = file;
      errors.push_back(d);
    }
  }
  if (!errors.empty()) return errors;
  ApplyFdd(spec.fdd, &spec.fdd_options);
  return spec;
}

Result<CampaignSpec> LoadCampaignSpec(const std::string& path, const std::string& base_directory) {
  Result<std::string> text = io::ReadTomlFile(path);  // regular file, size limit before reading
  if (!text.ok()) return text.errors();
  const std::string base = !base_directory.empty()
                               ? base_directory
                               : std::filesystem::path(path).parent_path().string();
  return ParseCampaignSpec(text.value(), path, base.empty() ? "." : base);
}

std::string ResolvedSpecJson(const CampaignSpec& spec, int indent) { return ResolvedJson(spec).dump(indent); }

std::string SpecHash(const CampaignSpec& spec) { return HexHash(ResolvedSpecJson(spec)); }

std::string LnnHash(const fdd::LnnWeights& weights) {
  std::string text;
  char buffer[40];
  for (const fdd::LinearNeuron& n : weights.neuron) {
    for (int i = 0; i < fdd::kLnnInputs; ++i) {
      std::snprintf(buffer, sizeof buffer, "%.17g ", n.W(i));
      text += buffer;
    }
    std::snprintf(buffer, sizeof buffer, "%.17g\n", n.b);
    text += buffer;
  }
  return HexHash(text);
}

namespace {

Result<Campaign> FinishCampaign(Result<CampaignSpec> spec_result) {
  if (!spec_result.ok()) return spec_result.errors();
  Campaign c;
  c.spec = std::move(spec_result).value();
  std::vector<Diagnostic> errors;
  Result<io::ModelFile> model = io::LoadModelFile(c.spec.model_path);
  if (!model.ok()) {
    errors = model.errors();
  } else {
    c.params = model.value().params;
    c.model_name = model.value().name;
    c.model_hash = model::ModelHash(c.params);
  }
  c.default_lnn = c.spec.lnn_weights.empty();
  if (!c.default_lnn && model.ok()) {
    // Strict: wrong shape, unknown keys or weights trained for another model are errors.
    Result<fdd_io::LnnWeightsFile> weights = fdd_io::LoadLnnWeightsFile(c.spec.lnn_weights_path, c.model_hash);
    if (weights.ok()) {
      c.lnn = weights.value().weights;
    } else {
      errors.insert(errors.end(), weights.errors().begin(), weights.errors().end());
    }
  }
  if (model.ok()) CheckPlantAgainstModel(c.params, &c.spec, &errors);
  if (!errors.empty()) return errors;
  c.lnn_hash = LnnHash(c.lnn);
  c.spec.fdd_options = fdd::DefaultDiagnoserOptions(c.params);
  ApplyFdd(c.spec.fdd, &c.spec.fdd_options);
  c.spec_hash = SpecHash(c.spec);
  return c;
}

}  // namespace

Result<Campaign> LoadCampaign(const std::string& path, const std::string& base_directory) {
  return FinishCampaign(LoadCampaignSpec(path, base_directory));
}

Result<Campaign> LoadCampaignFromText(const std::string& text, const std::string& file,
                                      const std::string& base_directory) {
  return FinishCampaign(ParseCampaignSpec(text, file, base_directory));
}

DesignDims DimsOf(const CampaignSpec& spec) {
  DesignDims dims;
  auto count = [&dims](const Dispersion& d, int times = 1) {
    const Coordinate c = Consumes(d);
    if (c == Coordinate::kContinuous) dims.continuous += times;
    if (c == Coordinate::kStratified) dims.stratified += times;
  };
  const FaultSpec& f = spec.fault;
  if (HasFaultFreeStratum(f)) ++dims.stratified;
  count(f.actuator);
  count(f.kind);
  count(f.hard_over_position);
  count(f.time_s);
  count(f.lambda);
  count(f.bias);
  count(f.ramp_s);
  count(spec.noise_scale);
  count(spec.position_offset_m, 3);
  CountWorldDims(spec, count);
  count(spec.obstacle_offset_m, 3);  // after the world: specs without [obstacles] sample as before
  count(spec.obstacle_radius_scale);
  return dims;
}

Design MakeDesign(const CampaignSpec& spec) {
  return Design(spec.design, spec.seed, static_cast<std::uint64_t>(spec.flights), DimsOf(spec));
}

std::uint64_t FlightSeed(std::uint64_t campaign_seed, std::int64_t index) {
  return RandomStream(campaign_seed, static_cast<std::uint64_t>(index), StreamId("flight")).Bits();
}

SampledFlight SampleFlight(const CampaignSpec& spec, const Design& design, std::int64_t index) {
  SHC_CHECK(index >= 0 && index < spec.flights) << "flight index " << index << " outside [0, " << spec.flights << ")";
  const DesignDims dims = DimsOf(spec);
  SHC_CHECK(design.dims().continuous == dims.continuous && design.dims().stratified == dims.stratified &&
            design.num_flights() == static_cast<std::uint64_t>(spec.flights))
      << "the design was not made for this spec (MakeDesign)";
  PointCursor cursor(design.PointFor(static_cast<std::uint64_t>(index)));
  const FaultSpec& f = spec.fault;

  // Stratified factors first, then continuous coordinates, in the order of spec.h.
  bool fault_free = f.fault_free_share >= 1.0;
  if (HasFaultFreeStratum(f)) {
    const Choice stratum{{0.0, 1.0}, {1.0 - f.fault_free_share, f.fault_free_share}};
    fault_free = stratum.SampleIndex(cursor.DrawStratum()) == 1;
  }
  const std::string actuator = cursor.DrawName(f.actuator);
  const std::string kind = cursor.DrawName(f.kind);
  const double hard_over = cursor.DrawNumber(f.hard_over_position);
  const double onset = cursor.DrawNumber(f.time_s);
  const double lambda = cursor.DrawNumber(f.lambda);
  const double bias = cursor.DrawNumber(f.bias);
  const double ramp = cursor.DrawNumber(f.ramp_s);
  const double noise = cursor.DrawNumber(spec.noise_scale);
  Vector3d offset;
  for (int axis = 0; axis < 3; ++axis) offset(axis) = cursor.DrawNumber(spec.position_offset_m);
  const World world = DrawWorld(spec, &cursor);
  Vector3d obstacle_offset;
  for (int axis = 0; axis < 3; ++axis) obstacle_offset(axis) = cursor.DrawNumber(spec.obstacle_offset_m);
  const double radius_scale = cursor.DrawNumber(spec.obstacle_radius_scale);

  SampledFlight out;
  FlightSpec& fs = out.flight;
  fs.flight_index = index;
  fs.seed = FlightSeed(spec.seed, index);
  fs.duration_s = spec.duration_s;
  fs.scene = spec.scene;
  for (SphereObstacle& o : fs.scene.obstacles) o = SphereObstacle{o.center + obstacle_offset, o.radius_m * radius_scale};
  fs.sensor_noise_scale = noise;
  fs.initial_position_offset_m = offset;
  fs.world = world;
  fs.fdd = spec.fdd_options;
  fs.identification_delay_s = spec.fdd.identification_delay_s;
  fs.lambda_grid = spec.fdd.lambda_grid;
  fs.max_attitude_rad = spec.max_attitude_rad;
  fs.max_path_deviation_m = spec.max_path_deviation_m;
  fs.safety = spec.safety;
  fs.obstacles_dispersed = HasObstacleDispersion(spec);
  fs.trace_every = 0;
  if (!fault_free) {
    // The spec's rules admit only these names (ReadFaultSection), so both lookups succeed.
    const std::optional<model::Actuator> fault_actuator = model::ActuatorFromName(actuator);
    const std::optional<model::FaultKind> fault_kind = model::FaultKindFromName(kind);
    SHC_CHECK(fault_actuator && fault_kind) << "sampled fault '" << actuator << "' '" << kind << "' has no enum";
    fs.fault.actuator = static_cast<int>(*fault_actuator);
    fs.fault.kind = *fault_kind;
    fs.fault.onset_s = onset;
    fs.fault.effectiveness = lambda;
    fs.fault.bias = bias;
    fs.fault.ramp_s = ramp;
    fs.fault.hard_over_position = hard_over;
    // Stuck and hard-over faults have λ = 0 by definition (actuators.h); the record's ground truth
    // then says so. Their ū is the latched position (stuck, not known before the flight: 0 here)
    // or the hard-over side.
    if (fs.fault.kind == model::FaultKind::kStuck || fs.fault.kind == model::FaultKind::kHardOver) {
      fs.fault.effectiveness = 0.0;
      fs.fault.bias = fs.fault.kind == model::FaultKind::kHardOver ? hard_over : 0.0;
    }
  }
  // The sampled values, written from the draws (not from fs), so AppliedParametersJson(fs)
  // equal to this is a real check that every draw reached the FlightSpec.
  Json s;
  s["seed"] = FlightSeed(spec.seed, index);
  s["duration_s"] = spec.duration_s;
  s["noise_scale"] = noise;
  s["position_offset_m"] = Vector3Json(offset);
  s["fault_free"] = fault_free;
  s["actuator"] = fault_free ? "none" : actuator;
  s["kind"] = fault_free ? "none" : kind;
  s["t_fault_s"] = fault_free ? Json() : Json(onset);
  const bool has_lambda = !fault_free && (kind == "abrupt" || kind == "incipient");
  s["lambda"] = has_lambda ? Json(lambda) : Json();
  s["bias"] = has_lambda ? Json(bias) : Json();
  s["ramp_s"] = !fault_free && kind == "incipient" ? Json(ramp) : Json();
  s["hard_over_position"] = !fault_free && kind == "hard_over" ? Json(hard_over) : Json();
  if (!world.IsStill()) s["world"] = WorldJson(world, noise);
  if (HasObstacleDispersion(spec)) s["obstacles"] = ObstaclesJson(spec.scene.obstacles, obstacle_offset, radius_scale);
  out.sampled_json = s.dump();
  return out;
}

FlightSpec FlightSpecFor(const CampaignSpec& spec, const Design& design, std::int64_t index) {
  return SampleFlight(spec, design, index).flight;
}

std::string AppliedParametersJson(const FlightSpec& flight) { return ParametersJson(flight).dump(); }

}  // namespace shc::campaign
