#include "engine/cli/flight_output.h"

#include <cstdio>
#include <optional>

#include "engine/campaign/record_json.h"
#include "engine/campaign/runner.h"
#include "engine/cli/cli_common.h"

namespace shc::cli {
namespace {

// FILE.csv -> FILE.sets.csv, FILE -> FILE.sets.csv.
std::string SetsPath(const std::string& trace) {
  const std::string suffix = ".csv";
  const bool csv =
      trace.size() > suffix.size() && trace.compare(trace.size() - suffix.size(), suffix.size(), suffix) == 0;
  return (csv ? trace.substr(0, trace.size() - suffix.size()) : trace) + ".sets.csv";
}

}  // namespace

// The spec's arm of that name, else the shipped arm; "" = the spec's first.
ArmDefinition ArmOrThrow(const std::string& name, const campaign::CampaignSpec& spec) {
  if (name.empty()) return spec.arms.front();
  for (const ArmDefinition& a : spec.arms) {
    if (a.name == name) return a;
  }
  if (std::optional<ArmDefinition> shipped = ShippedArm(name)) return *shipped;
  std::string names;
  for (const ArmDefinition& a : spec.arms) names += (names.empty() ? "" : ", ") + a.name;
  throw InputError("--arm", "must be an arm of the spec (" + names +
                                ") or shipped (shc, reconfig_only, no_ftc, oracle_fdd) (got '" + name + "')");
}

void PrintRecord(const FlightRecord& r, bool json) {
  if (json) {
    std::printf("%s\n", campaign::FlightRecordToJson(r).dump(2).c_str());
    return;
  }
  auto opt = [](const std::optional<double>& v) {
    return v ? std::to_string(*v) : std::string("-");
  };
  std::printf("flight %lld arm %s seed %llu\n", static_cast<long long>(r.flight_index), r.arm.c_str(),
              static_cast<unsigned long long>(r.seed));
  std::printf("  fault      actuator %s kind %s t %s lambda %s bias %s\n", model::ActuatorIndexName(r.fault_actuator),
              r.fault_kind.c_str(),
              opt(r.t_fault).c_str(), opt(r.fault_lambda).c_str(), opt(r.fault_bias).c_str());
  std::printf("  outcome    %s%s%s after %.2f s\n", FlightOutcomeName(r.outcome), r.message.empty() ? "" : ": ",
              r.message.c_str(), r.flight_time_s);
  std::printf("  fdd        detected %s t_alarm %s t_detect %s delay %s false_alarm %s\n",
              r.detected ? "yes" : "no", opt(r.t_alarm).c_str(), opt(r.t_detect).c_str(),
              opt(r.detection_delay_s).c_str(), r.false_alarm ? "yes" : "no");
  std::printf("  isolation  actuator %s t %s lambda_hat %s bias_hat %s\n",
              model::ActuatorIndexName(r.isolated_actuator), opt(r.t_isolate).c_str(), opt(r.lambda_hat).c_str(),
              opt(r.bias_hat).c_str());
  std::printf("  ftc        max tracking error %s m, final position error %s m, saturated %.2f s\n",
              opt(r.max_tracking_error_m).c_str(), opt(r.final_position_error_m).c_str(), r.time_saturated_s);
  std::printf("  cost       %.1f ms (synthesis %.1f ms)\n", r.wall_ms, r.synthesis_ms);
}


void WriteTraceFiles(const std::string& trace, const FlightResult& result) {
  if (trace.empty()) return;
  WriteOutput(trace, campaign::TraceCsv(result.trace));
  if (result.sets.empty()) return;
  WriteOutput(SetsPath(trace), campaign::PlannedSetsCsv(result.sets));
  std::fprintf(stderr, "trace: %s; planned references and sets: %s\n", trace.c_str(), SetsPath(trace).c_str());
}


std::vector<io::OutputTarget> TraceTargets(const std::string& trace, bool trace_given) {
  if (!trace_given) return {};
  return {{"--trace", trace}, {"--trace (planned sets)", trace.empty() ? trace : SetsPath(trace)}};
}


}  // namespace shc::cli
