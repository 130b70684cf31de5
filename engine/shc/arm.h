#pragma once
/// @file
/// An arm as a composition of three components (docs/components.md): a diagnosis
/// (diagnosis.h), a reconfiguration (reconfiguration.h) and a planner (planner.h), each named
/// with its parameter table. The registry that turns names into components is components.h.
///
/// The shipped arms (the four of the chapter's comparison, under their names of the spec):
///   shc            diagnosis ekf_lnn, reconfiguration lmi_library, planning isbp_replan
///   reconfig_only  diagnosis ekf_lnn, reconfiguration lmi_library, planning fixed
///   no_ftc         diagnosis ekf_lnn, reconfiguration none,        planning fixed
///   oracle_fdd     diagnosis oracle (delay_s = 0), reconfiguration lmi_library, planning isbp_replan

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace shc {

/// A component's parameters: name → number (units as the component's doc says).
using ComponentParams = std::map<std::string, double>;

/// A component by registered name, with its parameters.
struct ComponentRef {
  std::string name;
  ComponentParams params;
};

/// One arm: its name (stored with each flight) and its three components.
struct ArmDefinition {
  std::string name;
  ComponentRef diagnosis;
  ComponentRef reconfiguration;
  ComponentRef planning;
};

/// The names of the shipped arms, in the order above.
inline constexpr std::array<std::string_view, 4> kShippedArmNames{"shc", "reconfig_only", "no_ftc", "oracle_fdd"};

/// The shipped arm named `name`, or std::nullopt.
std::optional<ArmDefinition> ShippedArm(std::string_view name);

/// "a = { name = "x", k = v }" style one-line description of an arm, for messages and JSON.
std::string Describe(const ArmDefinition& arm);

}  // namespace shc
