#include "engine/campaign/spec_fields.h"

#include <algorithm>
#include <deque>
#include <filesystem>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "engine/campaign/arm_spec.h"
#include "engine/common/check.h"
#include "engine/model/parameter_path.h"

namespace shc::campaign {
namespace spec_fields {
namespace {

using Json = nlohmann::json;
using Reader = io::StrictTomlReader;

// Shortest leg between consecutive path nodes (the smallest tolerance a scene can name).
constexpr double kMinPathLegM = 1e-3;

// ---- reading: the values of their own shape ----------------------------------------------------

// A choice's `values` (numbers or names) and optional `weights`.
Choice ReadChoice(Reader* sub) {
  Choice c;
  if (const toml::node* values = sub->Get("values", true)) {
    const toml::array* arr = values->as_array();
    if (arr == nullptr || arr->empty()) {
      sub->Error(values, "values", "must be a non-empty array of numbers or of names");
    } else {
      for (std::size_t k = 0; k < arr->size(); ++k) {
        const toml::node& e = (*arr)[k];
        if (const std::optional<double> number = io::TomlNumber(e)) {
          c.values.emplace_back(*number);
        } else if (const auto* name_node = e.as_string()) {
          c.values.emplace_back(name_node->get());
        } else {
          sub->Error(&e, "values[" + std::to_string(k) + "]",
                     std::string("must be a number or a string, got ") + io::TomlTypeName(e));
        }
      }
    }
  }
  if (const toml::node* weights = sub->Get("weights")) {
    const toml::array* arr = weights->as_array();
    if (arr == nullptr) {
      sub->Error(weights, "weights", "must be an array of numbers >= 0");
    } else {
      for (std::size_t k = 0; k < arr->size(); ++k) {
        const std::optional<double> weight = io::TomlNumber((*arr)[k]);
        if (!weight) {
          sub->Error(&(*arr)[k], "weights[" + std::to_string(k) + "]", "must be a number >= 0");
        } else {
          c.weights.push_back(*weight);
        }
      }
    }
  }
  return c;
}

// An inline dispersion table { dist = "constant" | "uniform" | "normal" | "truncated_normal" |
// "choice", ... }; its errors go to `sub`.
Dispersion ReadDispersionTable(Reader* sub) {
  std::string dist;
  sub->String("dist", &dist, {"constant", "uniform", "normal", "truncated_normal", "choice"}, true);
  Dispersion d;
  if (dist == "constant") {
    Constant c;
    sub->Number("value", &c.value, Range{}, true);
    d = c;
  } else if (dist == "uniform") {
    Uniform u;
    sub->Number("min", &u.min, Range{}, true);
    sub->Number("max", &u.max, Range{}, true);
    d = u;
  } else if (dist == "normal") {
    Normal n;
    sub->Number("mean", &n.mean, Range{}, true);
    sub->Number("sd", &n.sd, Range{}, true);
    d = n;
  } else if (dist == "truncated_normal") {
    TruncatedNormal n;
    sub->Number("mean", &n.mean, Range{}, true);
    sub->Number("sd", &n.sd, Range{}, true);
    sub->Number("min", &n.min, Range{}, true);
    sub->Number("max", &n.max, Range{}, true);
    d = n;
  } else if (dist == "choice") {
    d = ReadChoice(sub);
  }
  sub->ReportUnknownKeys();
  return d;
}

// The rules of the parameter: names among the allowed ones, or the dispersion's whole support
// inside the parameter's range. Each broken rule is one call of `fail`.
template <class Fail>
void CheckDispersionRule(const Dispersion& d, const DispersionRule& rule, Fail fail) {
  if (!rule.allowed.empty()) {
    const auto* choice = std::get_if<Choice>(&d);
    if (choice == nullptr) {
      fail("must be a name or a choice of names among " + io::JoinNames(rule.allowed));
      return;
    }
    std::set<std::string> seen;
    for (const ChoiceValue& v : choice->values) {
      const auto* s = std::get_if<std::string>(&v);
      if (s == nullptr) {
        fail("choice values must be names among " + io::JoinNames(rule.allowed));
        return;
      }
      if (std::find(rule.allowed.begin(), rule.allowed.end(), *s) == rule.allowed.end()) {
        fail("unknown value \"" + *s + "\" (must be one of " + io::JoinNames(rule.allowed) + ")");
      } else if (!seen.insert(*s).second) {
        fail("value \"" + *s + "\" appears twice");
      }
    }
  } else {
    const Range& b = rule.range;
    const std::string domain = "must lie " + DescribeRange(b);
    std::visit(
        [&](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, Constant>) {
            if (!InRange(b, x.value)) fail(domain + " (got " + FormatNumber(x.value) + ")");
          } else if constexpr (std::is_same_v<T, Uniform>) {
            if (!InRange(b, x.min) || !InRange(b, x.max)) {
              fail("support [" + FormatNumber(x.min) + ", " + FormatNumber(x.max) + "] " + domain);
            }
          } else if constexpr (std::is_same_v<T, Normal>) {
            if (b.bounded()) {
              fail("a normal is unbounded but the value " + domain +
                   "; use dist = \"truncated_normal\" with min and max inside it");
            }
          } else if constexpr (std::is_same_v<T, TruncatedNormal>) {
            if (!InRange(b, x.min) || !InRange(b, x.max)) {
              fail("truncation [" + FormatNumber(x.min) + ", " + FormatNumber(x.max) + "] " + domain);
            }
          } else {
            for (const ChoiceValue& v : x.values) {
              const auto* number = std::get_if<double>(&v);
              if (number == nullptr) {
                fail("choice values must be numbers");
                return;
              }
              if (!InRange(b, *number)) fail("choice value " + FormatNumber(*number) + " " + domain);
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
}

// Parses a dispersion: a number (constant), a string (one name), or an inline table; then checks
// the dispersion's own rules (dispersion.h) and the parameter's.
void ReadDispersion(Reader* reader, const char* name, Dispersion* out, const DispersionRule& rule) {
  const toml::node* node = reader->Get(name);
  if (node == nullptr) return;
  const std::string key = reader->prefix() + name;
  std::vector<Diagnostic>* errors = reader->errors();
  const std::size_t errors_before = errors->size();
  Dispersion d;
  if (const std::optional<double> v = io::TomlNumber(*node)) {
    d = Constant{*v};
  } else if (const auto* s = node->as_string()) {
    d = Choice{{s->get()}, {}};
  } else if (const toml::table* t = node->as_table()) {
    Reader sub(*t, reader->file(), key + ".", errors, /*allow_missing=*/true);
    d = ReadDispersionTable(&sub);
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
  CheckDispersionRule(d, rule, [&](const std::string& what) { reader->Error(node, name, what); });
  if (errors->size() == errors_before) *out = std::move(d);
}

std::string ResolvePath(const std::string& written, const std::string& base_directory) {
  const std::filesystem::path p(written);
  if (p.is_absolute() || base_directory.empty()) return p.lexically_normal().string();
  return (std::filesystem::path(base_directory) / p).lexically_normal().string();
}


// A model parameter that [plant] may disperse: not the wind (in [environment]), the sensors (in
// [sensors]) nor the integration settings.
bool IsPlantParameter(const std::string& name) {
  for (const char* section : {"environment.", "sensors.", "integration."}) {
    if (name.rfind(section, 0) == 0) return false;
  }
  return true;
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
std::string PlantRule(const PlantDispersion& p, const Range& range) {
  const std::optional<std::pair<double, double>> support = Support(p.dispersion);
  const bool unbounded = !range.bounded();
  if (!support) {
    if (p.scale || !unbounded) return "a normal is unbounded; use dist = \"truncated_normal\" with min and max";
    return "";
  }
  const auto [lo, hi] = *support;
  const std::string text = "[" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
  if (p.scale) {
    if (!(lo > 0.0) || !std::isfinite(hi)) return "scale factor support " + text + " must be > 0";
    if (!InRange(range, lo * p.nominal) || !InRange(range, hi * p.nominal)) {
      return "support " + text + " x model value " + FormatNumber(p.nominal) + " = [" + FormatNumber(lo * p.nominal) +
             ", " + FormatNumber(hi * p.nominal) + "] leaves the parameter's range: must be " +
             DescribeRange(range);
    }
    return "";
  }
  if (!InRange(range, lo) || !InRange(range, hi)) {
    return "support " + text + " leaves the parameter's range: must be " + DescribeRange(range);
  }
  return "";
}

// [plant] (absolute values) or [plant.scale] (factors): tables of model sections, keys the model
// file's own names (body.mass_kg = ...).
void ReadPlantTable(const toml::table& table, const std::string& file, bool scale, std::vector<Diagnostic>* errors,
                    std::vector<PlantDispersion>* out) {
  Reader top(table, file, scale ? "plant.scale." : "plant.", errors, /*allow_missing=*/true);
  model::HeliParameters defaults;
  for (const auto& [section_key, section_node] : table) {
    const std::string section(section_key.str());
    top.Get(section.c_str());
    if (!scale && section == "scale") continue;
    const toml::table* t = section_node.as_table();
    if (t == nullptr) {
      top.Error(&section_node, section, "must be a table of model parameters (e.g. body.mass_kg = ...)");
      continue;
    }
    Reader r(*t, file, top.prefix() + section + ".", errors, /*allow_missing=*/true);
    for (const auto& [key, node] : *t) {
      const std::string name = section + "." + std::string(key.str());
      const std::string local(key.str());
      r.Get(local.c_str());
      const std::optional<model::ParameterRef> ref = model::FindParameter(&defaults, name);
      if (!ref) {
        r.Error(&node, local, "unknown model parameter (must be a numeric key of the model file, e.g. body.mass_kg)");
        continue;
      }
      if (!IsPlantParameter(name)) {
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
      ReadDispersion(&r, local.c_str(), &p.dispersion, DispersionRule{});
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
  auto rank = [&order](const PlantDispersion& p) {
    return std::find(order.begin(), order.end(), p.name) - order.begin();
  };
  std::stable_sort(out->begin(), out->end(),
                   [&rank](const PlantDispersion& a, const PlantDispersion& b) { return rank(a) < rank(b); });
}


// ---- JSON of the values ----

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

// ---- the reader --------------------------------------------------------------------------------

// Walks VisitCampaignSpec with a stack of StrictTomlReaders, one per open table.
class TomlVisitor {
 public:
  TomlVisitor(const toml::table& root, const std::string& file, std::string base_directory, CampaignSpec* spec,
              std::vector<Diagnostic>* errors)
      : base_directory_(std::move(base_directory)), spec_(spec) {
    readers_.emplace_back(root, file, "", errors, /*allow_missing=*/true);
  }

  template <class Body>
  void Section(const char* name, const SectionInfo& info, Body body) {
    Reader& top = readers_.back();
    if (info.required && top.table().get(name) == nullptr) {
      top.Get(name);
      top.Error(nullptr, name, "missing section (required)");
      return;
    }
    const toml::table* t = top.SubTable(name);
    if (t == nullptr) return;
    if (info.world) spec_->has_world = true;
    readers_.emplace_back(*t, top.file(), top.prefix() + name + ".", top.errors(),
                          /*allow_missing=*/true);  // deque: `top` stays valid
    body();
    readers_.back().ReportUnknownKeys();
    readers_.pop_back();
  }
  void Number(const char* name, double* value, Range range, const KeyInfo& info) {
    r()->Number(name, value, range, info.required);
  }
  template <class I>
  void Integer(const char* name, I* value, long long min, long long max, const KeyInfo& info) {
    r()->Integer(name, value, min, max, info.required);
  }
  void String(const char* name, std::string* value, const KeyInfo& info) {
    r()->String(name, value, {}, info.required);
  }
  template <class E, std::size_t N>
  void Enum(const char* name, E* value, const std::array<NamedValue<E>, N>& table, const KeyInfo& info) {
    std::string text;
    r()->String(name, &text, NamesIn(table), info.required);
    if (const std::optional<E> e = FromNameIn(table, text)) *value = *e;
  }
  void Dispersion(const char* name, campaign::Dispersion* d, const DispersionRule& rule, const KeyInfo&) {
    ReadDispersion(r(), name, d, rule);
  }
  void OptionalNumber(const char* name, std::optional<double>* value, Range range, const KeyInfo&) {
    if (r()->Get(name) == nullptr) return;
    double v = 0.0;
    const std::size_t before = r()->errors()->size();
    r()->Number(name, &v, range, false);
    if (r()->errors()->size() == before) *value = v;
  }
  void Names(const char* name, std::vector<std::string>* values, const KeyInfo& info) {
    const toml::node* node = r()->Get(name, info.required);
    if (node == nullptr) return;
    const toml::array* arr = node->as_array();
    std::vector<std::string> out;
    bool ok = arr != nullptr && !arr->empty();
    for (std::size_t k = 0; ok && k < arr->size(); ++k) {
      const auto* e = (*arr)[k].as_string();
      ok = e != nullptr && !e->get().empty();
      if (ok) out.push_back(e->get());
    }
    if (!ok) {
      r()->Error(node, name, "must be a non-empty array of names");
    } else {
      *values = std::move(out);
    }
  }
  void NumberList(const char* name, std::vector<double>* values, Range range, const KeyInfo& info) {
    const toml::node* node = r()->Get(name, info.required);
    if (node == nullptr) return;
    const toml::array* arr = node->as_array();
    std::vector<double> out;
    bool ok = arr != nullptr && !arr->empty();
    for (std::size_t k = 0; ok && k < arr->size(); ++k) {
      const std::optional<double> x = io::TomlNumber((*arr)[k]);
      ok = x && InRange(range, *x);
      if (ok) out.push_back(*x);
    }
    if (!ok) {
      r()->Error(node, name, "must be a non-empty array of numbers " + DescribeRange(range));
    } else {
      *values = std::move(out);
    }
  }
  void OptionalDispersion(const char* name, std::optional<campaign::Dispersion>* d, const DispersionRule& rule,
                          const KeyInfo&) {
    if (r()->Get(name) == nullptr) return;
    campaign::Dispersion value = Constant{1.0};
    const std::size_t before = r()->errors()->size();
    ReadDispersion(r(), name, &value, rule);
    if (r()->errors()->size() == before) *d = value;
  }
  void File(const char* name, std::string* written, std::string* resolved, const KeyInfo& info) {
    const toml::node* node = r()->Get(name, info.required);
    r()->String(name, written, {}, info.required && node != nullptr);
    if (node == nullptr || written->empty()) return;
    *resolved = ResolvePath(*written, base_directory_);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*resolved, ec)) {
      r()->Error(node, name, "file '" + *resolved + "' does not exist or is not a regular file");
    }
  }
  // campaign.arms is read with the [arms] table, by ArmTables (arm_spec.h): a listed name may be
  // defined there.
  void Arms(const char* name, std::vector<ArmDefinition>*, const KeyInfo&) { arms_list_ = r()->Get(name); }
  void ArmTables(const char* name, std::vector<ArmDefinition>* arms, const SectionInfo&) {
    Reader& top = readers_.back();
    const toml::table* definitions = top.SubTable(name);
    for (Diagnostic& d : ReadArms(arms_list_, definitions, top.file(), ShippedComponents(), arms)) {
      top.errors()->push_back(std::move(d));
    }
  }
  void Path(const char* name, std::vector<Vector3d>* path, Range extent, const KeyInfo&);
  void Obstacles(const char* name, std::vector<SphereObstacle>* obstacles, Range extent, const KeyInfo&);
  void SensorBias(const char* name, campaign::Dispersion* bias, std::optional<Vector3d>* axes, Range range,
                  const KeyInfo&);
  void Plant(const char* name, std::vector<PlantDispersion>* plant, const SectionInfo& info) {
    Reader& top = readers_.back();
    if (const toml::table* t = top.SubTable(name)) {
      ReadPlantSection(*t, top.file(), top.errors(), plant);
      if (info.world) spec_->has_world = true;
    }
  }
  template <class F>
  void Rule(F rule) {
    rule(r());
  }

  Reader* r() { return &readers_.back(); }

 private:
  std::string base_directory_;
  CampaignSpec* spec_;
  std::deque<Reader> readers_;
  const toml::node* arms_list_ = nullptr;
};

void TomlVisitor::Path(const char* name, std::vector<Vector3d>* path, Range extent, const KeyInfo&) {
  const toml::node* node = r()->Get(name);
  if (node == nullptr) return;
  const toml::array* arr = node->as_array();
  if (arr == nullptr || arr->empty()) {
    r()->Error(node, name, "must be a non-empty array of [north, east, down] nodes in m");
    return;
  }
  path->clear();
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const std::string key = std::string(name) + "[" + std::to_string(k) + "]";
    Vector3d p = Vector3d::Zero();
    if (!r()->Vector3(&(*arr)[k], key, p.data(), extent)) continue;
    // A zero-length leg has no direction: the planner would reject it in every flight.
    if (k > 0 && path->size() == k && (p - path->back()).norm() < kMinPathLegM) {
      r()->Error(&(*arr)[k], key,
                 "must be at least " + FormatNumber(kMinPathLegM) + " m from " + name + "[" + std::to_string(k - 1) +
                     "] (consecutive nodes coincide)");
    }
    path->push_back(p);
  }
}

void TomlVisitor::Obstacles(const char* name, std::vector<SphereObstacle>* obstacles, Range extent, const KeyInfo&) {
  const toml::node* node = r()->Get(name);
  if (node == nullptr) return;
  const toml::array* arr = node->as_array();
  if (arr == nullptr) {
    r()->Error(node, name, "must be an array of tables { center = [n, e, d], radius_m = r }");
    return;
  }
  obstacles->clear();
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const std::string key = std::string(name) + "[" + std::to_string(k) + "]";
    const toml::table* t = (*arr)[k].as_table();
    if (t == nullptr) {
      r()->Error(&(*arr)[k], key, "must be a table { center = [n, e, d], radius_m = r }");
      continue;
    }
    Reader o(*t, r()->file(), r()->prefix() + key + ".", r()->errors(), /*allow_missing=*/true);
    SphereObstacle obstacle;
    if (const toml::node* c = o.Get("center", true)) o.Vector3(c, "center", obstacle.center.data(), extent);
    o.Number("radius_m", &obstacle.radius_m, Range::Closed(1e-3, kMaxSceneExtentM), true);
    o.ReportUnknownKeys();
    obstacles->push_back(obstacle);
  }
}

void TomlVisitor::SensorBias(const char* name, campaign::Dispersion* bias, std::optional<Vector3d>* axes, Range range,
                             const KeyInfo&) {
  const toml::node* node = r()->Get(name);
  if (node == nullptr || !node->is_array()) {
    ReadDispersion(r(), name, bias, DispersionRule{{}, range, false});
    return;
  }
  const toml::array& arr = *node->as_array();
  Vector3d v = Vector3d::Zero();
  bool ok = arr.size() == 3;
  for (std::size_t k = 0; ok && k < 3; ++k) {
    const std::optional<double> x = io::TomlNumber(arr[k]);
    ok = x && InRange(range, *x);
    if (ok) v(static_cast<int>(k)) = *x;
  }
  if (ok) {
    *axes = v;
  } else {
    r()->Error(node, name, "must be an array of 3 numbers [x, y, z] " + DescribeRange(range) + " (got " +
                               std::to_string(arr.size()) + " elements), or a dispersion drawn per axis");
  }
}

// ---- the resolved JSON -------------------------------------------------------------------------

// Every key with its value (the defaults included), tables as objects; the world tables only when
// the spec has a world, so a still-air spec keeps the hash it had before they existed.
class JsonVisitor {
 public:
  explicit JsonVisitor(const CampaignSpec& spec) : spec_(spec), has_world_(spec.has_world) {
    stack_.push_back(Json::object());
  }

  template <class Body>
  void Section(const char* name, const SectionInfo& info, Body body) {
    if ((info.world && !has_world_) || info.adaptive) return;
    if (info.resolved_when != nullptr && !info.resolved_when(spec_)) return;
    stack_.push_back(Json::object());
    body();
    Json table = std::move(stack_.back());
    stack_.pop_back();
    stack_.back()[name] = std::move(table);
  }
  void Number(const char* name, const double* value, Range, const KeyInfo&) { Set(name, *value); }
  // Only the keys set: absent ones take another key's value (the resolved spec says which by not listing them).
  void OptionalNumber(const char* name, const std::optional<double>* value, Range, const KeyInfo&) {
    if (*value) Set(name, **value);
  }
  template <class I>
  void Integer(const char* name, const I* value, long long, long long, const KeyInfo&) { Set(name, *value); }
  void String(const char* name, const std::string* value, const KeyInfo&) { Set(name, *value); }
  template <class E, std::size_t N>
  void Enum(const char* name, const E* value, const std::array<NamedValue<E>, N>& table, const KeyInfo&) {
    Set(name, NameIn(table, *value));
  }
  void Dispersion(const char* name, const campaign::Dispersion* d, const DispersionRule&, const KeyInfo&) {
    Set(name, DispersionJson(*d));
  }
  void Names(const char* name, const std::vector<std::string>* values, const KeyInfo&) { Set(name, *values); }
  void NumberList(const char* name, const std::vector<double>* values, Range, const KeyInfo&) { Set(name, *values); }
  void OptionalDispersion(const char* name, const std::optional<campaign::Dispersion>* d, const DispersionRule&,
                          const KeyInfo&) {
    Set(name, *d ? DispersionJson(**d) : Json());
  }
  void File(const char* name, const std::string* written, const std::string*, const KeyInfo&) { Set(name, *written); }
  void Arms(const char* name, const std::vector<ArmDefinition>* arms, const KeyInfo&) {
    Json j = Json::array();
    for (const ArmDefinition& a : *arms) j.push_back(a.name);
    Set(name, j);
  }
  // Only when an arm differs from the shipped arm of its name: a spec of shipped arms keeps its hash.
  void ArmTables(const char* name, const std::vector<ArmDefinition>* arms, const SectionInfo&) {
    if (HasUserArms(*arms)) Set(name, Json::parse(ArmDefinitionsJson(*arms)));
  }
  void Path(const char* name, const std::vector<Vector3d>* path, Range, const KeyInfo&) {
    Json j = Json::array();
    for (const Vector3d& p : *path) j.push_back(Vector3Json(p));
    Set(name, j);
  }
  void Obstacles(const char* name, const std::vector<SphereObstacle>* obstacles, Range, const KeyInfo&) {
    Json j = Json::array();
    for (const SphereObstacle& o : *obstacles)
      j.push_back(Json{{"center", Vector3Json(o.center)}, {"radius_m", o.radius_m}});
    Set(name, j);
  }
  void SensorBias(const char* name, const campaign::Dispersion* bias, const std::optional<Vector3d>* axes, Range,
                  const KeyInfo&) {
    Set(name, *axes ? Vector3Json(**axes) : DispersionJson(*bias));
  }
  void Plant(const char* name, const std::vector<PlantDispersion>* plant, const SectionInfo& info) {
    if (info.world && !has_world_) return;
    Json absolute = Json::object(), scale = Json::object();
    for (const PlantDispersion& p : *plant) (p.scale ? scale : absolute)[p.name] = DispersionJson(p.dispersion);
    absolute["scale"] = scale;
    Set(name, absolute);
  }
  template <class F>
  void Rule(F) {}

  Json Take() { return std::move(stack_.front()); }

 private:
  void Set(const char* name, Json value) { stack_.back()[name] = std::move(value); }

  const CampaignSpec& spec_;
  bool has_world_;
  std::vector<Json> stack_;
};

// ---- the key list ------------------------------------------------------------------------------

class KeyVisitor {
 public:
  template <class Body>
  void Section(const char* name, const SectionInfo& info, Body body) {
    Add(name, "table", "", "", KeyInfo{info.doc, info.required});
    keys_.back().resolved = !info.adaptive;
    const std::string outer = prefix_;
    const bool outer_resolved = resolved_;
    prefix_ += std::string(name) + ".";
    resolved_ = !info.adaptive;
    body();
    prefix_ = outer;
    resolved_ = outer_resolved;
  }
  void Number(const char* name, const double* value, Range range, const KeyInfo& info) {
    Add(name, "number", DescribeRange(range), Json(*value).dump(), info);
  }
  void OptionalNumber(const char* name, const std::optional<double>*, Range range, const KeyInfo& info) {
    Add(name, "number", DescribeRange(range), "", info);
  }
  template <class I>
  void Integer(const char* name, const I* value, long long min, long long max, const KeyInfo& info) {
    Add(name, "integer", "in [" + std::to_string(min) + ", " + std::to_string(max) + "]", Json(*value).dump(), info);
  }
  void String(const char* name, const std::string* value, const KeyInfo& info) {
    Add(name, "string", "not empty", Json(*value).dump(), info);
  }
  template <class E, std::size_t N>
  void Enum(const char* name, const E* value, const std::array<NamedValue<E>, N>& table, const KeyInfo& info) {
    Add(name, "name", "one of " + JoinedNamesIn(table), Json(NameIn(table, *value)).dump(), info);
  }
  void Dispersion(const char* name, const campaign::Dispersion* d, const DispersionRule& rule, const KeyInfo& info) {
    Add(name, "dispersion", RuleText(rule), DispersionText(*d), info);
  }
  void Names(const char* name, const std::vector<std::string>* values, const KeyInfo& info) {
    Add(name, "names", "non-empty", Json(*values).dump(), info);
  }
  void NumberList(const char* name, const std::vector<double>* values, Range range, const KeyInfo& info) {
    Add(name, "numbers", "non-empty, each " + DescribeRange(range), Json(*values).dump(), info);
  }
  void OptionalDispersion(const char* name, const std::optional<campaign::Dispersion>*, const DispersionRule& rule,
                          const KeyInfo& info) {
    Add(name, "dispersion", RuleText(rule), "", info);
  }
  void File(const char* name, const std::string* written, const std::string*, const KeyInfo& info) {
    Add(name, "path", "a regular file", Json(*written).dump(), info);
  }
  void Arms(const char* name, const std::vector<ArmDefinition>* arms, const KeyInfo& info) {
    Json j = Json::array();
    for (const ArmDefinition& a : *arms) j.push_back(a.name);
    Add(name, "names", "distinct; shipped (shc, reconfig_only, no_ftc, oracle_fdd) or defined in [arms.NAME]",
        j.dump(), info);
  }
  void ArmTables(const char* name, const std::vector<ArmDefinition>*, const SectionInfo& info) {
    Add(name, "table", "", "", KeyInfo{info.doc});
  }
  void Path(const char* name, const std::vector<Vector3d>*, Range range, const KeyInfo& info) {
    Add(name, "array of [n, e, d]", "non-empty, each coordinate " + DescribeRange(range), "[[0, 0, 0]]", info);
  }
  void Obstacles(const char* name, const std::vector<SphereObstacle>*, Range range, const KeyInfo& info) {
    Add(name, "array of tables", "center coordinates " + DescribeRange(range) + ", radius_m in [0.001, 1000]", "[]",
        info);
  }
  void SensorBias(const char* name, const campaign::Dispersion* bias, const std::optional<Vector3d>*, Range range,
                  const KeyInfo& info) {
    Add(name, "[x, y, z] or dispersion", DescribeRange(range), DispersionText(*bias), info);
  }
  void Plant(const char* name, const std::vector<PlantDispersion>*, const SectionInfo& info) {
    Add(name, "table", "", "", KeyInfo{info.doc});
    model::HeliParameters defaults;
    std::vector<std::string> members;
    for (const model::ParameterRef& ref : model::ScalarParameters(&defaults)) {
      if (IsPlantParameter(ref.name)) members.push_back(ref.name);
    }
    for (const char* family : {"", "scale."}) {
      SpecKey k;
      k.key = std::string(name) + "." + family + "<section>.<parameter>";
      k.type = "dispersion";
      k.rule = family[0] == '\0' ? "inside the parameter's range" : "> 0; times the model's value inside its range";
      k.doc = family[0] == '\0' ? "absolute value of a model parameter (e.g. body.mass_kg)"
                                : "factor on the model's value of a parameter";
      for (const std::string& m : members) k.members.push_back(std::string(name) + "." + family + m);
      keys_.push_back(std::move(k));
    }
  }
  template <class F>
  void Rule(F) {}

  std::vector<SpecKey> Take() { return std::move(keys_); }

 private:
  void Add(const char* name, std::string type, std::string rule, std::string default_value, const KeyInfo& info) {
    SpecKey k;
    k.key = prefix_ + name;
    k.type = std::move(type);
    k.rule = info.rule != nullptr ? info.rule : std::move(rule);
    k.default_value = info.required ? "" : std::move(default_value);
    k.doc = info.doc;
    k.required = info.required;
    k.resolved = resolved_;
    keys_.push_back(std::move(k));
  }
  static std::string RuleText(const DispersionRule& rule) {
    if (!rule.allowed.empty()) return "names among " + io::JoinNames(rule.allowed);
    return DescribeRange(rule.range);
  }
  static std::string DispersionText(const campaign::Dispersion& d) {
    const Json j = DispersionJson(d);
    if (j.at("dist") == "constant") return j.at("value").dump();
    if (j.at("dist") == "choice" && j.at("values").size() == 1) return j.at("values").at(0).dump();
    return j.dump();
  }

  std::string prefix_;
  bool resolved_ = true;
  std::vector<SpecKey> keys_;
};

}  // namespace

void CheckPlantAgainstModel(const model::HeliParameters& params, CampaignSpec* spec, std::vector<Diagnostic>* errors) {
  model::HeliParameters copy = params;
  for (PlantDispersion& p : spec->plant) {
    const std::optional<model::ParameterRef> ref = model::FindParameter(&copy, p.name);
    SHC_CHECK(ref.has_value()) << p.name;
    p.nominal = *ref->value;
    if (const std::string rule = PlantRule(p, ref->range); !rule.empty()) {
      errors->push_back(Diagnostic{spec->file, p.line, p.column,
                                   std::string(p.scale ? "plant.scale." : "plant.") + p.name,
                                   rule + " (model " + spec->model_path + ")"});
    }
  }
}

void ReadCampaignSpecTables(const toml::table& root, const std::string& file, const std::string& base_directory,
                            CampaignSpec* spec, std::vector<Diagnostic>* errors) {
  TomlVisitor visitor(root, file, base_directory, spec, errors);
  VisitCampaignSpec(spec, &visitor);
  visitor.r()->ReportUnknownKeys();
}

}  // namespace spec_fields

std::string ResolvedSpecJson(const CampaignSpec& spec, int indent) {
  spec_fields::JsonVisitor visitor(spec);
  spec_fields::VisitCampaignSpec(const_cast<CampaignSpec*>(&spec), &visitor);  // reads only
  return visitor.Take().dump(indent);
}

std::vector<SpecKey> CampaignSpecKeys() {
  CampaignSpec defaults;
  spec_fields::KeyVisitor visitor;
  spec_fields::VisitCampaignSpec(&defaults, &visitor);
  return visitor.Take();
}

std::string CampaignSpecKeysMarkdown() {
  auto cell = [](std::string text) {
    for (std::size_t p = text.find('|'); p != std::string::npos; p = text.find('|', p + 2)) text.replace(p, 1, "\\|");
    return text;
  };
  std::string out = "| key | type | rule | default | meaning |\n|---|---|---|---|---|\n";
  for (const SpecKey& k : CampaignSpecKeys()) {
    const std::string key = k.type == "table" ? "[" + k.key + "]" : k.key;
    const std::string def = k.required ? "required" : k.default_value.empty() ? "-" : "`" + k.default_value + "`";
    out += "| `" + key + "` | " + k.type + " | " + cell(k.rule) + " | " + cell(def) + " | " + cell(k.doc) + " |\n";
  }
  return out;
}

}  // namespace shc::campaign
