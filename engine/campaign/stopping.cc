#include "engine/campaign/stopping.h"

#include <cctype>
#include <charconv>
#include <cmath>

#include "engine/common/check.h"

namespace shc::campaign {
namespace {

// A tiny tokenizer over the rule text: words, numbers and punctuation, spaces skipped.
class Cursor {
 public:
  explicit Cursor(std::string_view text) : text_(text) {}
  void Skip() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool Literal(std::string_view token) {
    Skip();
    if (text_.substr(pos_, token.size()) != token) return false;
    pos_ += token.size();
    return true;
  }
  // Letters, digits, '_' (and '-' with `dash`: arm names, arm_spec.cc).
  std::string Word(bool dash = false) {
    Skip();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_' ||
                                   (dash && text_[pos_] == '-'))) {
      ++pos_;
    }
    return std::string(text_.substr(start, pos_ - start));
  }
  std::optional<double> Number() {
    Skip();
    double value = 0.0;
    const char* begin = text_.data() + pos_;
    const auto [end, ec] = std::from_chars(begin, text_.data() + text_.size(), value);
    if (ec != std::errc() || !std::isfinite(value)) return std::nullopt;
    pos_ += static_cast<std::size_t>(end - begin);
    return value;
  }
  bool AtEnd() {
    Skip();
    return pos_ == text_.size();
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

constexpr const char* kGrammar =
    "must be BOUND(P(EVENT)[, arm=ARM]) OP NUMBER with BOUND one of halfwidth, width, lower, upper; "
    "EVENT survive or fail; OP one of <=, <, >=, >; e.g. \"halfwidth(P(survive), arm=shc) <= 0.01\"";

std::optional<StopBound> BoundFromWord(const std::string& w) {
  if (w == "halfwidth") return StopBound::kHalfwidth;
  if (w == "width") return StopBound::kWidth;
  if (w == "lower") return StopBound::kLower;
  if (w == "upper") return StopBound::kUpper;
  return std::nullopt;
}

std::optional<StopComparison> ReadComparison(Cursor* c) {
  if (c->Literal("<=")) return StopComparison::kLessEqual;
  if (c->Literal(">=")) return StopComparison::kGreaterEqual;
  if (c->Literal("<")) return StopComparison::kLess;
  if (c->Literal(">")) return StopComparison::kGreater;
  return std::nullopt;
}

}  // namespace

Result<StoppingRule> ParseStoppingRule(std::string_view text, const std::vector<std::string>& arms,
                                       const Diagnostic& where) {
  SHC_CHECK(!arms.empty()) << "a campaign has at least one arm";
  auto fail = [&](const std::string& rule) {
    Diagnostic d = where;
    d.rule = rule + " (got \"" + std::string(text) + "\")";
    return Result<StoppingRule>(std::vector<Diagnostic>{d});
  };
  StoppingRule rule;
  rule.text = std::string(text);
  rule.arm = arms.front();
  Cursor c(text);
  const std::optional<StopBound> bound = BoundFromWord(c.Word());
  if (!bound || !c.Literal("(") || !c.Literal("P") || !c.Literal("(")) return fail(kGrammar);
  rule.bound = *bound;
  const std::string event = c.Word();
  if (event != "survive" && event != "fail") return fail(kGrammar);
  rule.event = event == "survive" ? StopEvent::kSurvive : StopEvent::kFail;
  if (!c.Literal(")")) return fail(kGrammar);
  if (c.Literal(",")) {
    if (c.Word() != "arm" || !c.Literal("=")) return fail(kGrammar);
    const std::string name = c.Word(/*dash=*/true);
    bool flown = false;
    for (const std::string& a : arms) flown = flown || a == name;
    if (!flown) return fail("arm '" + name + "' is not one of the campaign's arms");
    rule.arm = name;
  }
  if (!c.Literal(")")) return fail(kGrammar);
  const std::optional<StopComparison> comparison = ReadComparison(&c);
  const std::optional<double> threshold = c.Number();
  if (!comparison || !threshold || !c.AtEnd()) return fail(kGrammar);
  if (*threshold < 0.0 || *threshold > 1.0) return fail("the threshold must be in [0, 1]");
  rule.comparison = *comparison;
  rule.threshold = *threshold;
  return rule;
}

double BoundValue(const StoppingRule& rule, double lower, double upper) {
  switch (rule.bound) {
    case StopBound::kHalfwidth: return 0.5 * (upper - lower);
    case StopBound::kWidth: return upper - lower;
    case StopBound::kLower: return lower;
    case StopBound::kUpper: return upper;
  }
  return 0.0;
}

bool RuleMet(const StoppingRule& rule, double lower, double upper) {
  const double v = BoundValue(rule, lower, upper);
  switch (rule.comparison) {
    case StopComparison::kLess: return v < rule.threshold;
    case StopComparison::kLessEqual: return v <= rule.threshold;
    case StopComparison::kGreater: return v > rule.threshold;
    case StopComparison::kGreaterEqual: return v >= rule.threshold;
  }
  return false;
}

bool Survived(const FlightRecord& record) { return record.outcome == FlightOutcome::kReachedGoal; }

bool IsEvent(StopEvent event, const FlightRecord& record) {
  return event == StopEvent::kSurvive ? Survived(record) : !Survived(record);
}

Status OutcomeTally::Write(const FlightRecord& record) {
  Status status = inner_->Write(record);
  if (status.ok()) Remember(record);
  return status;
}

void OutcomeTally::Remember(const FlightRecord& record) {
  SHC_CHECK(record.flight_index >= 0) << "negative flight index";
  std::vector<signed char>& row = survived_[record.arm];
  const auto i = static_cast<std::size_t>(record.flight_index);
  if (row.size() <= i) row.resize(i + 1, -1);
  row[i] = Survived(record) ? 1 : 0;
}

OutcomeTally::Count OutcomeTally::CountEvents(const std::string& arm, StopEvent event, std::int64_t limit) const {
  Count count;
  const auto it = survived_.find(arm);
  if (it == survived_.end()) return count;
  const std::vector<signed char>& row = it->second;
  const std::size_t end = std::min(row.size(), static_cast<std::size_t>(std::max<std::int64_t>(limit, 0)));
  for (std::size_t i = 0; i < end; ++i) {
    if (row[i] < 0) continue;
    ++count.n;
    if ((row[i] == 1) == (event == StopEvent::kSurvive)) ++count.k;
  }
  return count;
}

}  // namespace shc::campaign
