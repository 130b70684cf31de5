// shc fly SPEC: one flight of a campaign spec (optionally with its fault or seed overridden), its
// record on stdout, its trace and the chapter's figures in files. Exit 0, or 2 for bad input.

#include <cstdint>
#include <optional>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/campaign/runner.h"
#include "engine/campaign/spec.h"
#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"
#include "engine/cli/flight_output.h"
#include "engine/cli/flight_plot.h"

namespace shc::cli {
namespace {

struct FlyOptions {
  std::string spec;
  std::string arm;
  std::string fault;
  std::string seed;  // when has_seed: an integer in [0, 2^64 - 1]
  bool has_seed = false;
  std::int64_t flight = 0;
  std::string trace;
  std::string plot;
  bool trace_given = false;
  bool plot_given = false;
  bool json = false;
};

// "left:0.6@6.4" or "left:0.6@6.4,bias=0.1" → an abrupt fault; "none" → fault-free. The onset must
// fall inside the flight: a fault at or after `duration_s` (1e9, inf) never starts, and the row would
// be a faulty flight that flew fault-free.
model::ActuatorFault ParseFault(const std::string& text, double duration_s) {
  char duration[32];
  std::snprintf(duration, sizeof duration, "%g", duration_s);
  const std::string rule = "must be ACTUATOR:LAMBDA@TIME[,bias=B] with ACTUATOR one of left, right, back, "
                           "tail, LAMBDA in [0, 1], TIME in [0, " + std::string(duration) +
                           ") s (the spec's duration_s), B in [-1, 1] (e.g. left:0.6@6.4), or none (got '" +
                           text + "')";
  model::ActuatorFault f;
  if (text == "none") return f;
  const auto colon = text.find(':'), at = text.find('@');
  if (colon == std::string::npos || at == std::string::npos || at < colon) throw InputError("--fault", rule);
  const std::optional<model::Actuator> actuator = model::ActuatorFromName(text.substr(0, colon));
  if (!actuator || static_cast<int>(*actuator) >= model::kNumFailableActuators) throw InputError("--fault", rule);
  f.actuator = static_cast<int>(*actuator);
  f.kind = model::FaultKind::kAbrupt;
  try {
    std::size_t used = 0;
    const std::string lambda = text.substr(colon + 1, at - colon - 1);
    f.effectiveness = std::stod(lambda, &used);
    if (used != lambda.size()) throw std::invalid_argument(lambda);
    std::string rest = text.substr(at + 1);
    const auto comma = rest.find(',');
    const std::string time = rest.substr(0, comma);
    f.onset_s = std::stod(time, &used);
    if (used != time.size()) throw std::invalid_argument(time);
    if (comma != std::string::npos) {
      const std::string option = rest.substr(comma + 1);
      if (option.rfind("bias=", 0) != 0) throw std::invalid_argument(option);
      f.bias = std::stod(option.substr(5), &used);
      if (used != option.size() - 5) throw std::invalid_argument(option);
    }
  } catch (const std::exception&) {
    throw InputError("--fault", rule);
  }
  if (!(f.effectiveness >= 0.0 && f.effectiveness <= 1.0) || !(f.onset_s >= 0.0 && f.onset_s < duration_s) ||
      !(f.bias >= -1.0 && f.bias <= 1.0)) {
    throw InputError("--fault", rule);
  }
  return f;
}

void RunFly(const FlyOptions& o) {
  const campaign::Campaign c = LoadOrThrow(o.spec);
  std::vector<io::OutputTarget> outputs = TraceTargets(o.trace, o.trace_given);
  if (o.plot_given) outputs.push_back({"--plot", o.plot});
  CheckOutputsOrThrow(outputs, InputsOf(c));
  const ArmDefinition arm = ArmOrThrow(o.arm, c.spec);
  if (o.flight < 0 || o.flight >= c.spec.flights) {
    throw InputError("--flight", "must be in [0, " + std::to_string(c.spec.flights - 1) + "] (got " +
                                     std::to_string(o.flight) + ")");
  }
  std::optional<model::ActuatorFault> fault;
  if (!o.fault.empty()) fault = ParseFault(o.fault, c.spec.duration_s);
  std::optional<std::uint64_t> seed;
  if (o.has_seed) seed = ParseUnsignedOrThrow(o.seed, "--seed");
  const FlightContext context = ContextOrThrow(c);
  const campaign::Design design = campaign::MakeDesign(c.spec);
  campaign::SampledFlight sampled = campaign::SampleFlight(c.spec, design, o.flight);
  FlightSpec& flight = sampled.flight;
  if (fault) flight.fault = *fault;
  if (seed) flight.seed = *seed;
  // With overrides the parameters asked for are the overridden ones.
  const std::string asked = (fault || seed) ? campaign::AppliedParametersJson(flight) : sampled.sampled_json;
  flight.trace_every = o.trace.empty() && o.plot.empty() ? 0 : c.spec.traces.every;
  const FlightResult result = campaign::FlySpec(context, flight, asked, arm);
  WriteTraceFiles(o.trace, result);
  if (!o.plot.empty()) WriteFlightPlot(result, flight.scene, flight.fdd.detector.threshold, o.plot);
  PrintRecord(result.record, o.json);
}

}  // namespace

void RegisterFlyCommand(CLI::App& app) {
  auto fly = std::make_shared<FlyOptions>();
  CLI::App* fly_cmd = app.add_subcommand("fly", "Fly one flight of a campaign spec and print its record");
  fly_cmd->add_option("spec", fly->spec, "Campaign spec (TOML)")->required();
  fly_cmd->add_option("--arm", fly->arm, "Arm: one of the spec's, or shipped (shc, reconfig_only, no_ftc, oracle_fdd); default: the spec's first");
  fly_cmd->add_option("--fault", fly->fault, "Override the fault: ACTUATOR:LAMBDA@T[,bias=B] (abrupt) or none");
  fly_cmd->add_option("--seed", fly->seed, "Override the flight seed, an integer in [0, 2^64 - 1]")
      ->each([fly](const std::string&) { fly->has_seed = true; });
  fly_cmd->add_option("--flight", fly->flight, "Flight index of the spec to fly")->default_val(0);
  fly_cmd->add_option("--trace", fly->trace, "Write the decimated trace (traces.every) as CSV, and the planned references with their reachable and invariant sets (lmi mode) to FILE.sets.csv")
      ->each([fly](const std::string&) { fly->trace_given = true; });
  fly_cmd->add_option("--plot", fly->plot, "Draw the chapter's figures (FDD, path projections) as SVG (gnuplot)")
      ->each([fly](const std::string&) { fly->plot_given = true; });
  fly_cmd->add_flag("--json", fly->json, "Print the record as JSON");
  fly_cmd->callback([fly] { RunFly(*fly); });
}

}  // namespace shc::cli
