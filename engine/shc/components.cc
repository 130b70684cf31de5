#include "engine/shc/components.h"

#include <algorithm>
#include <sstream>

#include "engine/common/check.h"

namespace shc {

template <class Component, class Setup>
void ComponentKind<Component, Setup>::Add(const std::string& name, std::vector<Key> keys, Factory make) {
  SHC_CHECK(entries_.count(name) == 0) << "component '" << name << "' registered twice";
  entries_.emplace(name, Entry{std::move(make), std::move(keys)});
}

template <class Component, class Setup>
std::string ComponentKind<Component, Setup>::Names() const {
  std::string out;
  for (const auto& [name, entry] : entries_) out += (out.empty() ? "" : ", ") + name;
  return out;
}

template <class Component, class Setup>
std::unique_ptr<Component> ComponentKind<Component, Setup>::Make(const ComponentRef& ref, const Setup& setup) const {
  const Entry* entry = Find(ref.name);
  SHC_CHECK(entry != nullptr) << "unknown component '" << ref.name << "'";
  return entry->make(ref.params, setup);
}

template class ComponentKind<Diagnosis, DiagnosisSetup>;
template class ComponentKind<Reconfiguration, ReconfigurationSetup>;
template class ComponentKind<Planner, PlanningSetup>;

namespace {

ComponentRegistry MakeShipped() {
  ComponentRegistry r;
  constexpr double kMaxDelayS = 1e5;  // the longest flight a spec allows
  r.diagnosis.Add("ekf_lnn", {{"identification_delay_s", 0.0, kMaxDelayS}}, MakeEkfLnnDiagnosis);
  r.diagnosis.Add("joint_ekf", {{"identification_delay_s", 0.0, kMaxDelayS}}, MakeJointEkfDiagnosis);
  r.diagnosis.Add("oracle", {{"delay_s", 0.0, kMaxDelayS}}, MakeOracleDiagnosis);
  r.diagnosis.Add("none", {}, MakeNoDiagnosis);
  r.reconfiguration.Add("lmi_library", {{"lambda_grid", 1e-3, 1.0}}, MakeLmiLibraryReconfiguration);
  r.reconfiguration.Add("none", {}, MakeNoReconfiguration);
  r.planning.Add("isbp_replan", {}, MakeIsbpReplanPlanner);
  r.planning.Add("fixed", {}, MakeFixedPlanner);
  return r;
}

template <class Kind>
void Check(const Kind& kind, const ComponentRef& ref, const std::string& key, std::vector<ArmProblem>* out) {
  const auto* entry = kind.Find(ref.name);
  if (entry == nullptr) {
    out->push_back({key, "unknown component '" + ref.name + "' (one of " + kind.Names() + ")"});
    return;
  }
  for (const auto& [param, value] : ref.params) {
    const auto rule = std::find_if(entry->keys.begin(), entry->keys.end(), [&](const auto& k) { return k.name == param; });
    if (rule != entry->keys.end()) {
      if (!(value >= rule->min && value <= rule->max)) {
        std::ostringstream m;
        m << "must be in [" << rule->min << ", " << rule->max << "] (got " << value << ")";
        out->push_back({key + "." + param, m.str()});
      }
      continue;
    }
    std::string accepted;
    for (const auto& k : entry->keys) accepted += (accepted.empty() ? "" : ", ") + k.name;
    out->push_back({key + "." + param, "'" + ref.name + "' takes no parameter '" + param + "' (it takes " +
                                           (accepted.empty() ? "none" : accepted) + ")"});
  }
}

}  // namespace

const ComponentRegistry& ShippedComponents() {
  static const ComponentRegistry registry = MakeShipped();
  return registry;
}

std::vector<ArmProblem> Validate(const ArmDefinition& arm, const ComponentRegistry& registry,
                                 const std::string& prefix) {
  std::vector<ArmProblem> out;
  Check(registry.diagnosis, arm.diagnosis, prefix + ".diagnosis", &out);
  Check(registry.reconfiguration, arm.reconfiguration, prefix + ".reconfiguration", &out);
  Check(registry.planning, arm.planning, prefix + ".planning", &out);
  return out;
}

std::optional<ArmDefinition> ShippedArm(std::string_view name) {
  const auto arm = [&](const char* d, const char* rc, const char* p) {
    return ArmDefinition{std::string(name), {d, {}}, {rc, {}}, {p, {}}};
  };
  if (name == "shc") return arm("ekf_lnn", "lmi_library", "isbp_replan");
  if (name == "reconfig_only") return arm("ekf_lnn", "lmi_library", "fixed");
  if (name == "no_ftc") return arm("ekf_lnn", "none", "fixed");
  if (name == "oracle_fdd") return arm("oracle", "lmi_library", "isbp_replan");
  return std::nullopt;
}

std::string Describe(const ArmDefinition& arm) {
  std::ostringstream s;
  const auto ref = [&](const char* kind, const ComponentRef& c) {
    s << kind << " = ";
    if (c.params.empty()) {
      s << '"' << c.name << '"';
      return;
    }
    s << "{ name = \"" << c.name << '"';
    for (const auto& [k, v] : c.params) s << ", " << k << " = " << v;
    s << " }";
  };
  ref("diagnosis", arm.diagnosis);
  s << ", ";
  ref("reconfiguration", arm.reconfiguration);
  s << ", ";
  ref("planning", arm.planning);
  return s.str();
}

}  // namespace shc
