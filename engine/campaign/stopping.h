#pragma once
/// @file
/// Sequential stopping of a campaign (docs/adaptive.md §1): a rule such as
///   halfwidth(P(survive), arm=shc) <= 0.01
/// checked at batch boundaries while flights are taken in the design's fixed order 0, 1, 2, …
/// The rule is evaluated after flights [0, L) for L = B, 2B, 3B, … (B = batch_flights) and the
/// run stops at the first L where it holds (or when the flights run out). Since every flight is a
/// pure function of (spec, index) and the check sees exactly the rows of [0, L), the stop point
/// does not depend on the thread count, the completion order or timing.
///
/// The interval the rule reads must stay valid at a data-dependent stop, so it is a time-uniform
/// confidence sequence (analysis/stats/confidence_sequence.h), not a fixed-n interval; this module
/// only parses the rule and counts outcomes (it computes no interval: campaign does not use stats).
///
/// Grammar (spaces anywhere between tokens):
///   rule  := BOUND "(" "P(" EVENT ")" [ "," "arm" "=" ARM ] ")" OP NUMBER
///   BOUND := halfwidth | width | lower | upper      (of the confidence sequence)
///   EVENT := survive | fail                         (fail = not survive)
///   OP    := <= | < | >= | >
/// `survive` is Survived(): the outcome reached_goal (the report's P(safe)), not yet the record's
/// `survived` field of the [safety] monitor (docs/outcomes.md), which the report's P(survive)
/// counts; the search's boundary uses the same predicate. The arm defaults to the spec's first
/// arm and must be one of the spec's arms.
///
/// Thread-safety: the parse functions are pure; OutcomeTally is a ResultSink (one writer thread).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/campaign/store.h"
#include "engine/common/result.h"
#include "engine/shc/flight.h"

namespace shc::campaign {

enum class StopBound { kHalfwidth, kWidth, kLower, kUpper };
enum class StopEvent { kSurvive, kFail };
enum class StopComparison { kLess, kLessEqual, kGreater, kGreaterEqual };

/// One parsed rule.
struct StoppingRule {
  std::string text;  ///< as written
  StopBound bound = StopBound::kHalfwidth;
  StopEvent event = StopEvent::kSurvive;
  std::string arm = "shc";  ///< the arm's name (spec arms)
  StopComparison comparison = StopComparison::kLessEqual;
  double threshold = 0.0;
};

/// The `[stopping]` table (or `--until`): rule, batch size, confidence level.
struct StoppingSpec {
  std::optional<StoppingRule> rule;   ///< absent: no sequential stopping
  std::int64_t batch_flights = 100;   ///< flights between checks, ≥ 1
  double confidence = 0.95;           ///< level of the confidence sequence, in (0, 1)
};

/// Parses `text` for a campaign flying `arms` (the first is the default arm). A broken rule is
/// one Diagnostic naming `key` ("--until" or "stopping.rule") at (file, line, column).
Result<StoppingRule> ParseStoppingRule(std::string_view text, const std::vector<std::string>& arms,
                                       const Diagnostic& where);

/// The value the rule compares: halfwidth = (upper − lower)/2, width, lower or upper.
double BoundValue(const StoppingRule& rule, double lower, double upper);
/// Whether the rule holds for the interval [lower, upper] of P(event).
bool RuleMet(const StoppingRule& rule, double lower, double upper);

/// The outcome the report calls safe (reached the goal). The one place that says what "survive"
/// means, so that it can switch to a record field of its own.
bool Survived(const FlightRecord& record);

/// Whether the record counts as the rule's event.
bool IsEvent(StopEvent event, const FlightRecord& record);

/// A ResultSink that forwards to `inner` and remembers, per arm and flight index, whether the
/// flight survived; Count() gives k (events) of n over the flights [0, limit).
class OutcomeTally final : public ResultSink {
 public:
  explicit OutcomeTally(ResultSink* inner) : inner_(inner) {}
  Status Write(const FlightRecord& record) override;
  Status Commit() override { return inner_->Commit(); }
  Result<std::set<FlightKey>> CommittedFlights() override { return inner_->CommittedFlights(); }
  /// Records a row already committed (--resume) without writing it.
  void Remember(const FlightRecord& record);
  struct Count {
    std::uint64_t k = 0;
    std::uint64_t n = 0;
  };
  Count CountEvents(const std::string& arm, StopEvent event, std::int64_t limit) const;

 private:
  ResultSink* inner_;
  // [arm][flight_index]: −1 not seen, 0 failed, 1 survived.
  std::map<std::string, std::vector<signed char>> survived_;
};

}  // namespace shc::campaign
