#pragma once
// `shc campaign run --until RULE` and the spec's [stopping] table (engine/campaign/stopping.h):
// the campaign is flown in batches of the design's fixed order, flights [0, B), [B, 2B), …, and
// after each batch the rule is checked on the beta-mixture confidence sequence
// (analysis/stats/confidence_sequence.h) of the rule's proportion; the run stops at the first
// batch boundary where it holds. The stop point is a function of the flights' outcomes alone.

#include <optional>
#include <string>

#include "engine/campaign/runner.h"
#include "engine/campaign/spec.h"
#include "engine/campaign/stopping.h"

namespace shc::cli {

/// The stopping the run uses: `--until` (if given) replaces the spec's rule; std::nullopt when
/// neither gives one. @throws InputError naming "--until" for a rule that does not parse, or
/// "--shard" when a rule is combined with shards (a shard cannot see the other shards' outcomes).
std::optional<campaign::StoppingSpec> StoppingOrThrow(const campaign::Campaign& c, const std::string& until,
                                                      bool until_given, const campaign::Slice& slice);

/// RunCampaign, or (with `stopping`) the batched run that stops by its rule; prints the rule, the
/// stop and the interval (confidence sequence beside Wilson) on stderr. `store` is the sink; with
/// options.resume its committed rows count for the rule.
Result<campaign::RunSummary> RunCampaignWithStopping(const campaign::Campaign& c, const FlightContext& context,
                                                     campaign::SqliteStore* store, campaign::RunOptions options,
                                                     const std::optional<campaign::StoppingSpec>& stopping);

}  // namespace shc::cli
