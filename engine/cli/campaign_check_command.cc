// shc campaign check SPEC: the strict load of the spec and its model, the resolved spec with every
// default as JSON, and a dry run of the first flights' sampling. Exit 0 valid, 2 bad input.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/campaign/runner.h"
#include "engine/campaign/spec.h"
#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"

namespace shc::cli {
namespace {

struct CheckOptions {
  std::string spec;
};

// `check` samples this many flights at most (about a second); a larger campaign's later flights
// come from the same dispersions and design, whose rules were all checked above.
constexpr std::int64_t kMaxDryRunFlights = 100000;

void RunCheck(const CheckOptions& o) {
  const campaign::Campaign c = LoadOrThrow(o.spec);
  // What `run` meets before its first flight, and each flight's sampled parameters.
  const campaign::DryRunResult dry = campaign::DryRun(c, kMaxDryRunFlights);
  if (!dry.errors.empty()) throw InputError(dry.errors);
  (void)BaseContextOrThrow(c);  // the hover trim: exit 1 if it does not converge, as in `run`
  const campaign::DesignDims dims = campaign::DimsOf(c.spec);
  nlohmann::json j;
  j["resolved"] = nlohmann::json::parse(campaign::ResolvedSpecJson(c.spec));
  j["spec_hash"] = c.spec_hash;
  j["model_hash"] = c.model_hash;
  j["model_name"] = c.model_name;
  j["lnn_hash"] = c.lnn_hash;
  j["lnn_weights"] = c.default_lnn ? "default (untrained) weights" : c.spec.lnn_weights_path;
  j["design_dims"] = {{"continuous", dims.continuous}, {"stratified", dims.stratified}};
  j["tasks"] = c.spec.flights * static_cast<std::int64_t>(c.spec.arms.size());
  std::printf("%s\n", j.dump(2).c_str());
  std::fprintf(stderr, "%s: valid (%lld flights x %zu arms, spec hash %s; flights 0..%lld sampled without flying)\n",
               o.spec.c_str(), static_cast<long long>(c.spec.flights), c.spec.arms.size(), c.spec_hash.c_str(),
               static_cast<long long>(dry.sampled - 1));
}

}  // namespace

void RegisterCampaignCheckCommand(CLI::App& app) {
  CLI::App* campaign = GetOrAddCampaignCommand(app);

  auto check = std::make_shared<CheckOptions>();
  CLI::App* check_cmd = campaign->add_subcommand(
      "check", "Validate a campaign spec (and its model) and print the resolved spec with every default as JSON");
  check_cmd->add_option("spec", check->spec, "Campaign spec (TOML)")->required();
  check_cmd->callback([check] { RunCheck(*check); });
}

}  // namespace shc::cli
