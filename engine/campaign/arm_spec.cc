#include "engine/campaign/arm_spec.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/io/toml_reader.h"

namespace shc::campaign {
namespace {

struct Errors {
  const std::string& file;
  std::vector<Diagnostic> list;
  void Add(const toml::node* node, const std::string& key, const std::string& rule) {
    const int line = node != nullptr ? static_cast<int>(node->source().begin.line) : 0;
    const int column = node != nullptr ? static_cast<int>(node->source().begin.column) : 0;
    list.push_back(Diagnostic{file, line, column, key, rule});
  }
};

bool ValidName(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) != 0 || c == '_' || c == '-';
  });
}

bool Shipped(const std::string& name) {
  return std::find(kShippedArmNames.begin(), kShippedArmNames.end(), name) != kShippedArmNames.end();
}

// One component: "name" or { name = "...", key = number, ... }.
void ReadComponent(const toml::table& arm, const char* kind, const std::string& prefix, Errors* errors,
                   ComponentRef* out) {
  const std::string key = prefix + "." + kind;
  const toml::node* node = arm.get(kind);
  if (node == nullptr) return errors->Add(&arm, key, "missing key (required)");
  if (const auto* s = node->as_string()) {
    out->name = s->get();
    return;
  }
  const toml::table* t = node->as_table();
  if (t == nullptr) {
    return errors->Add(node, key, std::string("must be a component name or { name = ..., parameters }, got ") +
                                      io::TomlTypeName(*node));
  }
  for (const auto& [k, v] : *t) {
    const std::string name(k.str());
    if (name == "name") {
      if (const auto* s = v.as_string()) {
        out->name = s->get();
      } else {
        errors->Add(&v, key + ".name", std::string("must be a string, got ") + io::TomlTypeName(v));
      }
      continue;
    }
    const std::optional<double> number =
        v.is_integer() ? std::optional<double>(static_cast<double>(v.as_integer()->get()))
        : v.is_floating_point() ? std::optional<double>(v.as_floating_point()->get())
                                : std::nullopt;
    if (!number || !std::isfinite(*number)) {
      errors->Add(&v, key + "." + name, std::string("must be a finite number, got ") + io::TomlTypeName(v));
      continue;
    }
    out->params[name] = *number;
  }
  if (t->get("name") == nullptr) errors->Add(node, key + ".name", "missing key (required)");
}

// The [arms.NAME] definitions, by name.
std::vector<ArmDefinition> ReadDefinitions(const toml::table& definitions, const ComponentRegistry& registry,
                                           Errors* errors) {
  std::vector<ArmDefinition> out;
  for (const auto& [k, node] : definitions) {
    const std::string name(k.str());
    const std::string prefix = "arms." + name;
    const toml::table* t = node.as_table();
    if (t == nullptr) {
      errors->Add(&node, prefix, std::string("must be a table, got ") + io::TomlTypeName(node));
      continue;
    }
    if (!ValidName(name)) errors->Add(&node, prefix, "arm names are letters, digits, '_' and '-'");
    if (Shipped(name)) errors->Add(&node, prefix, "is a shipped arm and cannot be redefined (choose another name)");
    for (const auto& [key, value] : *t) {
      const std::string kk(key.str());
      if (kk != "diagnosis" && kk != "reconfiguration" && kk != "planning") {
        errors->Add(&value, prefix + "." + kk, "unknown key (an arm has diagnosis, reconfiguration, planning)");
      }
    }
    ArmDefinition arm;
    arm.name = name;
    ReadComponent(*t, "diagnosis", prefix, errors, &arm.diagnosis);
    ReadComponent(*t, "reconfiguration", prefix, errors, &arm.reconfiguration);
    ReadComponent(*t, "planning", prefix, errors, &arm.planning);
    for (const ArmProblem& p : Validate(arm, registry, prefix)) errors->Add(t, p.key, p.message);
    out.push_back(arm);
  }
  return out;
}

}  // namespace

std::vector<Diagnostic> ReadArms(const toml::node* list, const toml::table* definitions, const std::string& file,
                                 const ComponentRegistry& registry, std::vector<ArmDefinition>* arms) {
  Errors errors{file, {}};
  const std::vector<ArmDefinition> defined =
      definitions != nullptr ? ReadDefinitions(*definitions, registry, &errors) : std::vector<ArmDefinition>{};
  std::vector<ArmDefinition> listed;
  std::set<std::string> used;
  if (list == nullptr) {
    listed.push_back(*ShippedArm("shc"));
    used.insert("shc");
  } else if (const toml::array* arr = list->as_array(); arr == nullptr || arr->empty()) {
    errors.Add(list, "campaign.arms", "must be a non-empty array of arm names (shipped: shc, reconfig_only, "
                                      "no_ftc, oracle_fdd; or [arms.NAME] tables)");
  } else {
    for (std::size_t k = 0; k < arr->size(); ++k) {
      const toml::node& e = (*arr)[k];
      const std::string key = "campaign.arms[" + std::to_string(k) + "]";
      const auto* s = e.as_string();
      if (s == nullptr) {
        errors.Add(&e, key, std::string("must be an arm name, got ") + io::TomlTypeName(e));
        continue;
      }
      const std::string name = s->get();
      if (!used.insert(name).second) {
        errors.Add(&e, key, "arm \"" + name + "\" appears twice");
        continue;
      }
      const auto def = std::find_if(defined.begin(), defined.end(), [&](const auto& d) { return d.name == name; });
      if (def != defined.end()) {
        listed.push_back(*def);
      } else if (std::optional<ArmDefinition> shipped = ShippedArm(name)) {
        listed.push_back(*shipped);
      } else {
        errors.Add(&e, key, "unknown arm \"" + name + "\": not shipped (shc, reconfig_only, no_ftc, oracle_fdd) "
                            "and no [arms." + name + "] table");
      }
    }
  }
  for (const ArmDefinition& d : defined) {
    if (used.count(d.name) == 0) errors.Add(definitions, "arms." + d.name, "defined but not listed in campaign.arms");
  }
  if (errors.list.empty()) *arms = std::move(listed);
  return std::move(errors.list);
}

bool HasUserArms(const std::vector<ArmDefinition>& arms) {
  return std::any_of(arms.begin(), arms.end(), [](const ArmDefinition& a) { return !Shipped(a.name); });
}

std::string ArmDefinitionsJson(const std::vector<ArmDefinition>& arms) {
  nlohmann::json out = nlohmann::json::object();
  const auto component = [](const ComponentRef& c) {
    nlohmann::json j = {{"name", c.name}};
    for (const auto& [k, v] : c.params) j[k] = v;
    return j;
  };
  for (const ArmDefinition& a : arms) {
    out[a.name] = {{"diagnosis", component(a.diagnosis)},
                   {"reconfiguration", component(a.reconfiguration)},
                   {"planning", component(a.planning)}};
  }
  return out.dump();
}

}  // namespace shc::campaign
