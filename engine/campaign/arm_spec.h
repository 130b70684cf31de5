#pragma once
/// @file
/// The arms of a campaign spec (docs/components.md):
///
///   [campaign] arms = ["shc", "no_ftc", "late"]     names: shipped arms or [arms.NAME] tables
///   [arms.late]
///   diagnosis = { name = "oracle", delay_s = 0.5 }   a component: "name" or { name = ..., params }
///   reconfiguration = "lmi_library"
///   planning = "isbp_replan"
///
/// Rules (each broken one a Diagnostic naming its key, error channel 2): campaign.arms a non-empty
/// array of distinct names, each shipped (shc, reconfig_only, no_ftc, oracle_fdd) or defined;
/// a definition has exactly the keys diagnosis, reconfiguration, planning; components and their
/// parameters (finite numbers in their range) known to the registry; a shipped name is not
/// redefined; every definition is listed; names are [A-Za-z0-9_-]+. Absent campaign.arms: ["shc"].

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "engine/common/result.h"
#include "engine/shc/arm.h"
#include "engine/shc/components.h"

namespace shc::campaign {

/// `list` = the campaign.arms node (null: absent), `definitions` = the [arms] table (null:
/// absent). On success `*arms` holds the listed arms in order.
std::vector<Diagnostic> ReadArms(const toml::node* list, const toml::table* definitions, const std::string& file,
                                 const ComponentRegistry& registry, std::vector<ArmDefinition>* arms);

/// Whether any arm differs from the shipped arm of its name (the resolved spec then lists the
/// definitions; a spec of shipped arms resolves as it always has).
bool HasUserArms(const std::vector<ArmDefinition>& arms);

/// {"NAME": {"diagnosis": {"name": ..., params...}, "reconfiguration": ..., "planning": ...}, ...}
std::string ArmDefinitionsJson(const std::vector<ArmDefinition>& arms);

}  // namespace shc::campaign
