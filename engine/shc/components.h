#pragma once
/// @file
/// The registry of arm components (docs/components.md): name → factory, with the parameter keys
/// each component accepts, for the three kinds (diagnosis.h, reconfiguration.h, planner.h).
///
/// ShippedComponents() is the engine's registry (immutable, built on first use). A program or
/// test that adds its own component copies it, Adds to the copy and puts the copy in
/// FlightContext::components; flights then resolve their arm's names there. Validate() names
/// every unknown component and parameter ("arms.NAME.diagnosis.delay_s").

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/shc/arm.h"
#include "engine/shc/diagnosis.h"
#include "engine/shc/planner.h"
#include "engine/shc/reconfiguration.h"

namespace shc {

template <class Component, class Setup>
class ComponentKind {
 public:
  using Factory = std::function<std::unique_ptr<Component>(const ComponentParams&, const Setup&)>;
  /// An accepted parameter and its closed range.
  struct Key {
    std::string name;
    double min = 0.0;
    double max = 1e9;
  };
  struct Entry {
    Factory make;
    std::vector<Key> keys;  ///< accepted parameters
  };

  /// Registers `name` (misuse: a name registered twice throws).
  void Add(const std::string& name, std::vector<Key> keys, Factory make);
  const Entry* Find(const std::string& name) const {
    const auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second;
  }
  /// Registered names, sorted, comma separated (for messages).
  std::string Names() const;
  /// The component for `ref` (misuse: an unknown name throws; Validate first).
  std::unique_ptr<Component> Make(const ComponentRef& ref, const Setup& setup) const;

 private:
  std::map<std::string, Entry> entries_;
};

struct ComponentRegistry {
  ComponentKind<Diagnosis, DiagnosisSetup> diagnosis;
  ComponentKind<Reconfiguration, ReconfigurationSetup> reconfiguration;
  ComponentKind<Planner, PlanningSetup> planning;
};

/// The shipped components: diagnosis ekf_lnn, joint_ekf, oracle, none; reconfiguration
/// lmi_library, none; planning isbp_replan, fixed.
const ComponentRegistry& ShippedComponents();

/// One broken rule of an arm definition: `key` (e.g. "arms.fast.diagnosis.delay_s") and the rule.
struct ArmProblem {
  std::string key;
  std::string message;
};
/// Every unknown component or parameter of `arm` against `registry`; keys start with `prefix`.
std::vector<ArmProblem> Validate(const ArmDefinition& arm, const ComponentRegistry& registry, const std::string& prefix);

}  // namespace shc
