#include "engine/cli/stopping_run.h"

#include <algorithm>
#include <cstdio>

#include "analysis/stats/confidence_sequence.h"
#include "analysis/stats/intervals.h"
#include "engine/cli/cli_common.h"

namespace shc::cli {
namespace {

const char* EventName(campaign::StopEvent event) {
  return event == campaign::StopEvent::kSurvive ? "survive" : "fail";
}

void Accumulate(const campaign::RunSummary& part, campaign::RunSummary* total) {
  total->flown += part.flown;
  total->committed += part.committed;
  total->traces += part.traces;
  total->elapsed_s += part.elapsed_s;
  total->interrupted = part.interrupted;
  for (const auto& [name, n] : part.outcomes) total->outcomes[name] += n;
  total->errors.insert(total->errors.end(), part.errors.begin(), part.errors.end());
}

}  // namespace

std::optional<campaign::StoppingSpec> StoppingOrThrow(const campaign::Campaign& c, const std::string& until,
                                                      bool until_given, const campaign::Slice& slice) {
  campaign::StoppingSpec stopping = c.spec.adaptive.stopping;
  if (until_given) {
    std::vector<std::string> arms;
    for (const ArmDefinition& a : c.spec.arms) arms.push_back(a.name);
    Result<campaign::StoppingRule> rule = campaign::ParseStoppingRule(until, arms, Diagnostic{"", 0, 0, "--until", ""});
    if (!rule.ok()) throw InputError(rule.errors());
    stopping.rule = rule.value();
  }
  if (!stopping.rule) return std::nullopt;
  if (slice.count != 1) {
    throw InputError("--shard", "cannot be combined with a stopping rule (--until or [stopping]): the rule needs "
                                "the outcomes of every flight in the design's order");
  }
  return stopping;
}

Result<campaign::RunSummary> RunCampaignWithStopping(const campaign::Campaign& c, const FlightContext& context,
                                                     campaign::SqliteStore* store, campaign::RunOptions options,
                                                     const std::optional<campaign::StoppingSpec>& stopping) {
  if (!stopping) return campaign::RunCampaign(c, context, store, options);
  const campaign::StoppingRule& rule = *stopping->rule;
  campaign::OutcomeTally tally(store);
  if (options.resume) {
    Result<std::vector<FlightRecord>> rows = store->ReadFlights();
    if (!rows.ok()) return rows.errors();
    for (const FlightRecord& r : rows.value()) tally.Remember(r);
  }
  const std::int64_t end = std::min(c.spec.flights, options.slice.limit.value_or(c.spec.flights));
  std::fprintf(stderr, "stopping rule: %s, checked every %lld flights on the %.4g beta-mixture confidence sequence\n",
               rule.text.c_str(), static_cast<long long>(stopping->batch_flights), stopping->confidence);
  campaign::RunSummary total;
  bool met = false;
  std::int64_t limit = 0;
  stats::Interval sequence{}, wilson{};
  campaign::OutcomeTally::Count count;
  while (limit < end && !met) {
    limit = std::min(end, limit + stopping->batch_flights);
    options.slice.limit = limit;
    Result<campaign::RunSummary> part = campaign::RunCampaign(c, context, &tally, options);
    if (!part.ok()) return part;
    if (total.tasks == 0) total.skipped = part.value().skipped;
    options.resume = true;  // the next batch skips what this one committed
    Accumulate(part.value(), &total);
    total.tasks = part.value().tasks;
    if (part.value().interrupted) return total;
    count = tally.CountEvents(rule.arm, rule.event, limit);
    const stats::Proportion proportion = stats::MakeProportion(count.k, count.n);
    sequence = stats::BetaMixtureSequence(proportion, stopping->confidence).value_or(stats::Interval{});
    wilson = stats::WilsonInterval(proportion, stopping->confidence).value_or(stats::Interval{});
    met = count.n > 0 && campaign::RuleMet(rule, sequence.lower, sequence.upper);
  }
  std::fprintf(stderr,
               "stopping: %s after flight %lld (%s); P(%s) in arm %s: %llu of %llu = %.6f, %.4g confidence "
               "sequence [%.6f, %.6f] (half-width %.6f); fixed-n Wilson [%.6f, %.6f], not valid after a "
               "data-dependent stop\n",
               met ? "rule met" : "rule NOT met", static_cast<long long>(limit - 1),
               met ? "stopped" : "flights exhausted", EventName(rule.event), rule.arm.c_str(),
               static_cast<unsigned long long>(count.k), static_cast<unsigned long long>(count.n),
               count.n > 0 ? static_cast<double>(count.k) / static_cast<double>(count.n) : 0.0, stopping->confidence,
               sequence.lower, sequence.upper, 0.5 * (sequence.upper - sequence.lower), wilson.lower, wilson.upper);
  return total;
}

}  // namespace shc::cli
