#pragma once
// What `shc fly` and `shc replay` share: the --arm option, the record on stdout (text or JSON) and
// the --trace files (the time series, and in lmi mode the planned references with their sets).

#include <string>
#include <vector>

#include "engine/campaign/spec.h"
#include "engine/io/output_path.h"
#include "engine/shc/flight.h"

namespace shc::cli {

/// The arm named `name` (--arm), or the spec's first arm for ""; InputError for another name.
ArmDefinition ArmOrThrow(const std::string& name, const campaign::CampaignSpec& spec);

/// The record on stdout: a short text, or its JSON (campaign::FlightRecordToJson) when `json`.
void PrintRecord(const FlightRecord& r, bool json);

/// `--trace FILE`: the decimated time series in FILE and, when the flight's controllers carry
/// certified sets (lmi mode), the planned references with their reachable and invariant sets.
void WriteTraceFiles(const std::string& trace, const FlightResult& result);

/// The output targets of --trace (FILE and its sets file) when given (even as ""), for
/// CheckOutputsOrThrow.
std::vector<io::OutputTarget> TraceTargets(const std::string& trace, bool trace_given);

}  // namespace shc::cli
