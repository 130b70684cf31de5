#include "analysis/report/report.h"
#include "analysis/report/survival.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <set>
#include <span>
#include <vector>

#include "analysis/stats/curves.h"
#include "analysis/stats/intervals.h"
#include "analysis/stats/paired.h"
#include "analysis/stats/quantiles.h"
#include "analysis/stats/rate.h"
#include "engine/common/check.h"
#include "engine/common/version.h"

namespace shc::report {
namespace {

using nlohmann::json;

json OptionalJson(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json IntervalJson(const std::optional<stats::Interval>& i) {
  return i ? json::array({i->lower, i->upper}) : json(nullptr);
}

std::uint64_t U(std::int64_t v) {
  SHC_CHECK(v >= 0) << "negative count " << v;
  return static_cast<std::uint64_t>(v);
}

// Events per flight hour with the Garwood interval; null fields when the exposure is 0.
json RateJson(std::uint64_t count, double exposure_h) {
  const stats::Rate rate{count, exposure_h};
  json j;
  j["count"] = count;
  j["exposure_h"] = exposure_h;
  j["per_hour"] = OptionalJson(rate.value());
  j["garwood_95"] = IntervalJson(stats::GarwoodInterval(rate, kConfidence));
  j["upper_95"] = OptionalJson(stats::RateUpperBound(rate, kConfidence));
  return j;
}

json DistributionJson(const std::vector<double>& values) {
  json j;
  const std::optional<stats::DistributionSummary> s = stats::Summarize(values);
  j["n"] = values.size();
  j["min"] = s ? json(s->min) : json(nullptr);
  j["median"] = s ? json(s->median) : json(nullptr);
  j["p95"] = s ? json(s->p95) : json(nullptr);
  j["max"] = s ? json(s->max) : json(nullptr);
  j["mean"] = s ? json(s->mean) : json(nullptr);
  if (s && s->upper_95_95) {
    j["wilks_95_95"] = {{"value", s->upper_95_95->value},
                        {"order", s->upper_95_95->order},
                        {"confidence", s->upper_95_95->confidence}};
  } else {
    j["wilks_95_95"] = nullptr;  // N < 59: the sample maximum is not yet a 95 %/95 % bound
  }
  return j;
}

// Index of the bin of `v` among edges e[0] < … < e[m]; values outside are clamped to the end bins.
int BinIndex(std::span<const double> edges, double v) {
  const int bins = static_cast<int>(edges.size()) - 1;
  SHC_CHECK(bins >= 1) << "need at least two edges";
  const auto it = std::upper_bound(edges.begin(), edges.end(), v);
  const int i = static_cast<int>(std::distance(edges.begin(), it)) - 1;
  return std::clamp(i, 0, bins - 1);
}

bool Safe(const FlightRow& f) { return f.outcome == "reached_goal"; }

// Counts k of n while iterating.
struct Counter {
  std::uint64_t k = 0, n = 0;
  void Add(bool event) {
    ++n;
    if (event) ++k;
  }
  json Json() const { return ProportionJson(k, n); }
};

json ConvergenceJson(const std::vector<bool>& outcomes) {
  json points = json::array();
  const std::vector<std::uint64_t> checkpoints = stats::LogSpacedCheckpoints(outcomes.size());
  for (const stats::ConvergencePoint& c : stats::ConvergenceCurve(outcomes, checkpoints, kConfidence)) {
    points.push_back({{"n", c.proportion.n},
                      {"k", c.proportion.k},
                      {"p", c.p},
                      {"wilson_95", json::array({c.wilson.lower, c.wilson.upper})}});
  }
  return points;
}

json RocJson(const std::vector<double>& negatives, const std::vector<double>& positives) {
  const stats::RocCurve roc = stats::ComputeRoc(negatives, positives);
  json j;
  j["negatives"] = negatives.size();
  j["positives"] = positives.size();
  j["auc"] = OptionalJson(roc.auc);
  j["points_total"] = roc.points.size();
  json points = json::array();
  const std::size_t total = roc.points.size();
  const std::size_t keep = std::min(total, kMaxRocPoints);
  std::size_t last = total;  // index of the last point pushed
  for (std::size_t i = 0; i < keep; ++i) {
    // Evenly spaced indices ending at total − 1.
    const std::size_t index = keep == 1 ? total - 1 : (i * (total - 1)) / (keep - 1);
    if (index == last) continue;
    last = index;
    const stats::RocPoint& p = roc.points[index];
    points.push_back({{"threshold", p.threshold},
                      {"false_positive", p.false_positive.k},
                      {"true_positive", p.true_positive.k},
                      {"fpr", OptionalJson(p.false_positive.p())},
                      {"tpr", OptionalJson(p.true_positive.p())}});
  }
  j["points"] = points;
  return j;
}

struct Bins {
  std::vector<double> lambda{std::begin(kLambdaEdges), std::end(kLambdaEdges)};
  std::vector<double> fault_time;  // empty when no faulty flight has an onset
  std::vector<double> delay{std::begin(kDelayEdges), std::end(kDelayEdges)};
};

json BinLabel(std::span<const double> edges, int i) {
  return json::array({edges[i], edges[i + 1]});
}

// P(detect) (faulty flights), P(false alarm) (fault-free flights, as the headline rate) and
// P(safe) (all flights) per bin of `value`; the last bin is open-ended.
json WorldStratum(std::span<const FlightRow> rows, std::span<const double> edges, double (*value)(const FlightRow&)) {
  const int nbins = static_cast<int>(edges.size());
  std::vector<Counter> detect(edges.size()), false_alarm(edges.size()), safe(edges.size());
  for (const FlightRow& f : rows) {
    const double v = value(f);
    int b = nbins - 1;
    while (b > 0 && v < edges[static_cast<std::size_t>(b)]) --b;
    const auto i = static_cast<std::size_t>(b);
    if (f.is_fault_free) {
      false_alarm[i].Add(f.false_alarm);
    } else {
      detect[i].Add(f.detected);
    }
    safe[i].Add(Safe(f));
  }
  json out = json::array();
  for (std::size_t i = 0; i < edges.size(); ++i) {
    out.push_back({{"lower", edges[i]},
                   {"upper", i + 1 < edges.size() ? json(edges[i + 1]) : json(nullptr)},
                   {"n", safe[i].n},
                   {"p_detect", detect[i].Json()},
                   {"p_false_alarm", false_alarm[i].Json()},
                   {"p_safe", safe[i].Json()}});
  }
  return out;
}

json WorldStrataJson(std::span<const FlightRow> rows) {
  return {{"wind_speed_m_s", WorldStratum(rows, kWindSpeedEdges, [](const FlightRow& f) { return f.wind_speed_m_s; })},
          {"w20_m_s", WorldStratum(rows, kW20Edges, [](const FlightRow& f) { return f.w20_m_s; })}};
}

json ArmReport(const std::string& arm, std::span<const FlightRow> rows, const ViewCounts& v,
               const Bins& bins) {
  json j;
  j["name"] = arm;
  j["flights"] = v.flights;
  j["faulty_flights"] = v.faulty;
  j["fault_free_flights"] = v.fault_free;

  // ---- detection and false alarms (v_detection, v_false_alarm) ----
  j["p_detect"] = ProportionJson(U(v.detected), U(v.faulty));
  j["p_missed"] = ProportionJson(U(v.missed), U(v.faulty));
  j["p_false_alarm"] = ProportionJson(U(v.false_alarm_fault_free), U(v.fault_free));
  std::uint64_t ff_alarms = 0;
  double ff_exposure_s = 0.0;
  for (const FlightRow& f : rows) {
    if (!f.is_fault_free) continue;
    ff_alarms += U(f.false_alarm_count);
    ff_exposure_s += f.pre_onset_s;
  }
  if (v.fault_free > 0) {
    j["false_alarm_per_hour"] = RateJson(ff_alarms, ff_exposure_s / 3600.0);
  } else {
    j["false_alarm_per_hour"] = RateJson(0, 0.0);  // not measured: per_hour and intervals null
  }
  j["pre_onset_alarms_all_flights"] = {
      {"flights", ProportionJson(U(v.false_alarm_flights), U(v.flights))},
      {"rate", RateJson(U(v.alarm_count), v.exposure_h)}};

  // ---- isolation (v_isolation, v_isolation_confusion) ----
  j["p_isolation"] = ProportionJson(U(v.correct_isolation), U(v.isolation_n));
  j["p_wrong_isolation"] = ProportionJson(U(v.wrong_isolation), U(v.isolation_n));
  Counter isolation_given_detected, safe_detected, safe_missed, safe_fault_free;
  for (const FlightRow& f : rows) {
    if (f.is_fault_free) {
      safe_fault_free.Add(Safe(f));
      continue;
    }
    if (f.detected) {
      isolation_given_detected.Add(f.correct_isolation);
      safe_detected.Add(Safe(f));
    } else {
      safe_missed.Add(Safe(f));
    }
  }
  j["p_isolation_given_detected"] = isolation_given_detected.Json();
  {
    json confusion;
    json true_names = json::array(), isolated_names = json::array();
    for (int a = 0; a < kNumActuators; ++a) {
      true_names.push_back(kActuatorNames[a]);
      isolated_names.push_back(kActuatorNames[a]);
    }
    isolated_names.push_back("none");
    json counts = json::array(), proportions = json::array();
    for (int t = 0; t < kNumActuators; ++t) {
      std::int64_t row_total = 0;
      std::vector<std::int64_t> row(kNumActuators + 1, 0);
      for (int i = -1; i < kNumActuators; ++i) {
        const auto it = v.confusion.find({t, i});
        const std::int64_t n = it == v.confusion.end() ? 0 : it->second;
        row[i < 0 ? kNumActuators : i] = n;
        row_total += n;
      }
      json count_row = json::array(), proportion_row = json::array();
      for (std::int64_t n : row) {
        count_row.push_back(n);
        proportion_row.push_back(ProportionJson(U(n), U(row_total)));
      }
      counts.push_back(count_row);
      proportions.push_back(proportion_row);
    }
    confusion["true_actuators"] = true_names;
    confusion["isolated_actuators"] = isolated_names;
    confusion["counts"] = counts;
    confusion["row_proportions"] = proportions;
    j["confusion"] = confusion;
  }

  // ---- outcomes (v_outcomes) and conditional safety ----
  json outcomes;
  for (const char* name : kOutcomeNames) {
    const auto it = v.outcomes.find(name);
    outcomes[name] = ProportionJson(U(it == v.outcomes.end() ? 0 : it->second), U(v.flights));
  }
  j["outcomes"] = outcomes;
  j["p_safe_given_detected"] = safe_detected.Json();
  j["p_safe_given_missed"] = safe_missed.Json();
  j["p_safe_fault_free"] = safe_fault_free.Json();

  // ---- distributions ----
  j["detection_delay_s"] = DistributionJson(v.detection_delays_s);
  std::vector<double> lambda_signed, lambda_abs, bias_signed, bias_abs;
  for (const FlightRow& f : rows) {
    if (f.is_fault_free) continue;
    if (f.lambda_hat && f.fault_lambda) {
      lambda_signed.push_back(*f.lambda_hat - *f.fault_lambda);
      lambda_abs.push_back(std::abs(lambda_signed.back()));
    }
    if (f.bias_hat && f.fault_bias) {
      bias_signed.push_back(*f.bias_hat - *f.fault_bias);
      bias_abs.push_back(std::abs(bias_signed.back()));
    }
  }
  j["lambda_error"] = {{"signed", DistributionJson(lambda_signed)}, {"abs", DistributionJson(lambda_abs)}};
  j["bias_error"] = {{"signed", DistributionJson(bias_signed)}, {"abs", DistributionJson(bias_abs)}};

  // ---- detection-deadline budget: P(safe) per detection-delay bin ----
  {
    const std::size_t nbins = bins.delay.size();  // the last bin is open-ended
    std::vector<Counter> per_bin(nbins);
    std::vector<Counter> cumulative(nbins);
    for (const FlightRow& f : rows) {
      if (f.is_fault_free || !f.detected || !f.detection_delay_s) continue;
      const auto it = std::upper_bound(bins.delay.begin(), bins.delay.end(), *f.detection_delay_s);
      const std::size_t b = it == bins.delay.begin() ? 0 : static_cast<std::size_t>(it - bins.delay.begin()) - 1;
      per_bin[b].Add(Safe(f));
      for (std::size_t c = b; c < nbins; ++c) cumulative[c].Add(Safe(f));
    }
    json table = json::array();
    for (std::size_t b = 0; b < nbins; ++b) {
      table.push_back({{"lower_s", bins.delay[b]},
                       {"upper_s", b + 1 < nbins ? json(bins.delay[b + 1]) : json(nullptr)},
                       {"p_safe", per_bin[b].Json()},
                       {"p_safe_cumulative", cumulative[b].Json()}});
    }
    j["deadline"] = {{"bins", table}, {"missed", safe_missed.Json()}};
  }

  // ---- recoverability map and stratified table ----
  {
    const int nl = static_cast<int>(bins.lambda.size()) - 1;
    const int nt = bins.fault_time.size() >= 2 ? static_cast<int>(bins.fault_time.size()) - 1 : 0;
    struct Cell {
      Counter detect, isolate, safe;
    };
    std::vector<Cell> cells(static_cast<std::size_t>(kNumActuators * nl * std::max(nt, 1)));
    std::uint64_t unbinned = 0;
    for (const FlightRow& f : rows) {
      if (f.is_fault_free) continue;
      if (nt == 0 || !f.fault_lambda || !f.t_fault_s || f.fault_actuator < 0 ||
          f.fault_actuator >= kNumActuators) {
        ++unbinned;
        continue;
      }
      const int l = BinIndex(bins.lambda, *f.fault_lambda);
      const int t = BinIndex(bins.fault_time, *f.t_fault_s);
      Cell& c = cells[static_cast<std::size_t>((f.fault_actuator * nl + l) * nt + t)];
      c.detect.Add(f.detected);
      c.isolate.Add(f.correct_isolation);
      c.safe.Add(Safe(f));
    }
    json map = json::array(), strata = json::array();
    for (int a = 0; a < kNumActuators; ++a) {
      json grid = json::array();
      for (int l = 0; l < nl; ++l) {
        json row = json::array();
        for (int t = 0; t < nt; ++t) {
          const Cell& c = cells[static_cast<std::size_t>((a * nl + l) * nt + t)];
          row.push_back(c.safe.Json());
          strata.push_back({{"actuator", kActuatorNames[a]},
                            {"lambda_bin", BinLabel(bins.lambda, l)},
                            {"fault_time_bin_s", BinLabel(bins.fault_time, t)},
                            {"n", c.safe.n},
                            {"p_detect", c.detect.Json()},
                            {"p_isolation", c.isolate.Json()},
                            {"p_safe", c.safe.Json()}});
        }
        grid.push_back(row);
      }
      map.push_back({{"actuator", kActuatorNames[a]}, {"p_safe", grid}});
    }
    j["recoverability"] = {{"maps", map}, {"unbinned_faulty_flights", unbinned}};
    j["stratified"] = strata;
  }
  j["world_strata"] = WorldStrataJson(rows);

  // ---- convergence of the headline rates vs N (flight-index order) ----
  {
    std::vector<bool> detect, false_alarm, safe;
    for (const FlightRow& f : rows) {
      safe.push_back(Safe(f));
      if (f.is_fault_free) {
        false_alarm.push_back(f.false_alarm);
      } else {
        detect.push_back(f.detected);
      }
    }
    j["convergence"] = {{"p_detect", ConvergenceJson(detect)},
                        {"p_false_alarm", ConvergenceJson(false_alarm)},
                        {"p_safe", ConvergenceJson(safe)}};
  }

  // ---- ROC of the WSSR threshold ----
  {
    std::vector<double> negatives, positives;
    for (const FlightRow& f : rows) {
      if (f.wssr_max_pre_onset && std::isfinite(*f.wssr_max_pre_onset)) negatives.push_back(*f.wssr_max_pre_onset);
      if (!f.is_fault_free && f.wssr_max_post_onset && std::isfinite(*f.wssr_max_post_onset)) {
        positives.push_back(*f.wssr_max_post_onset);
      }
    }
    j["roc"] = RocJson(negatives, positives);
  }
  return j;
}

json PairedJson(const std::string& first, std::span<const FlightRow> a, const std::string& second,
                std::span<const FlightRow> b) {
  std::map<std::int64_t, bool> safe_b;
  for (const FlightRow& f : b) safe_b[f.flight_index] = Safe(f);
  std::vector<bool> x, y;
  for (const FlightRow& f : a) {
    const auto it = safe_b.find(f.flight_index);
    if (it == safe_b.end()) continue;
    x.push_back(Safe(f));
    y.push_back(it->second);
  }
  const stats::PairedTable table = stats::TabulatePairs(x, y);
  json j;
  j["first"] = first;
  j["second"] = second;
  j["pairs"] = table.n();
  j["both_safe"] = table.both;
  j["only_first_safe"] = table.only_first;
  j["only_second_safe"] = table.only_second;
  j["neither_safe"] = table.neither;
  j["p_safe_first"] = ProportionJson(table.first().k, table.first().n);
  j["p_safe_second"] = ProportionJson(table.second().k, table.second().n);
  j["mcnemar_exact_p"] = table.n() > 0 ? json(stats::McNemarExact(table).p_value) : json(nullptr);
  const std::optional<stats::PairedDifference> d = stats::NewcombePairedDifference(table, kConfidence);
  j["difference"] = d ? json{{"estimate", d->estimate},
                             {"newcombe_95", json::array({d->interval.lower, d->interval.upper})}}
                      : json(nullptr);
  return j;
}

std::string Hex(std::uint64_t v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

// "0 of N ⇒ p ≤ x at 95 %" for every failure-like proportion of an arm with no event.
void AddZeroFailures(const json& arm, json* out) {
  std::vector<std::pair<std::string, const json*>> metrics = {
      {"p_false_alarm", &arm["p_false_alarm"]},
      {"p_missed", &arm["p_missed"]},
      {"p_wrong_isolation", &arm["p_wrong_isolation"]}};
  for (const char* name : kOutcomeNames) {
    if (std::string(name) != "reached_goal") {
      metrics.emplace_back(std::string("outcome.") + name, &arm["outcomes"][name]);
    }
  }
  for (const auto& [metric, p] : metrics) {
    if (!p->contains("zero_failure_upper_95")) continue;
    const double bound = (*p)["zero_failure_upper_95"].get<double>();
    char statement[160];
    std::snprintf(statement, sizeof statement, "0 of %llu => p <= %.3g at 95 %%",
                  static_cast<unsigned long long>((*p)["n"].get<std::uint64_t>()), bound);
    out->push_back({{"arm", arm["name"]},
                    {"metric", metric},
                    {"n", (*p)["n"]},
                    {"upper_95", bound},
                    {"statement", statement}});
  }
}

}  // namespace

json ProportionJson(std::uint64_t k, std::uint64_t n) {
  const stats::ProportionEstimate e = stats::Estimate(k, n, kConfidence);
  json j;
  j["k"] = k;
  j["n"] = n;
  j["p"] = OptionalJson(e.p);
  j["wilson_95"] = IntervalJson(e.wilson);
  j["clopper_pearson_95"] = IntervalJson(e.clopper_pearson);
  if (k == 0 && n > 0) j["zero_failure_upper_95"] = *stats::ZeroFailureUpperBound(n, kConfidence);
  return j;
}

json ComputeReport(const DatabaseContents& contents) {
  json report;
  report["report_version"] = kReportVersion;
  report["generator"] = std::string("shc ") + kEngineVersion + " (git " + kGitRevision + ")";
  report["database"] = {{"path", contents.path}, {"schema_version", contents.schema_version}};
  report["confidence"] = kConfidence;
  report["campaigns"] = json::array();
  report["gates"] = nullptr;

  for (const CampaignRow& c : contents.campaigns) {
    // Rows of this campaign, grouped by arm (the contents are ordered by campaign, arm, index).
    std::map<std::string, std::span<const FlightRow>> by_arm;
    {
      std::size_t i = 0;
      const std::vector<FlightRow>& all = contents.flights;
      while (i < all.size()) {
        std::size_t e = i;
        while (e < all.size() && all[e].campaign_id == all[i].campaign_id && all[e].arm == all[i].arm) ++e;
        if (all[i].campaign_id == c.id) by_arm[all[i].arm] = std::span<const FlightRow>(all.data() + i, e - i);
        i = e;
      }
    }
    // Arm order: the campaign's list, then any other arm present in the flights.
    std::vector<std::string> arms = c.arms;
    for (const auto& [name, rows] : by_arm) {
      if (std::find(arms.begin(), arms.end(), name) == arms.end()) arms.push_back(name);
    }

    Bins bins;
    {
      std::optional<double> lo, hi;
      for (const auto& [name, rows] : by_arm) {
        for (const FlightRow& f : rows) {
          if (f.is_fault_free || !f.t_fault_s) continue;
          lo = lo ? std::min(*lo, *f.t_fault_s) : *f.t_fault_s;
          hi = hi ? std::max(*hi, *f.t_fault_s) : *f.t_fault_s;
        }
      }
      if (lo) {
        const int n = *hi > *lo ? kFaultTimeBins : 1;
        for (int b = 0; b <= n; ++b) {
          bins.fault_time.push_back(b == n ? *hi : *lo + (*hi - *lo) * b / n);
        }
      }
    }

    std::set<std::int64_t> distinct;
    std::size_t rows_total = 0;
    for (const auto& [name, rows] : by_arm) {
      rows_total += rows.size();
      for (const FlightRow& f : rows) distinct.insert(f.flight_index);
    }

    json cj;
    cj["id"] = c.id;
    cj["name"] = c.name;
    cj["spec_hash"] = c.spec_hash;
    cj["seed_hex"] = Hex(c.seed);
    cj["engine_version"] = c.engine_version;
    cj["git_sha"] = c.git_sha;
    cj["model_hash"] = c.model_hash;
    cj["lnn_hash"] = c.lnn_hash;
    cj["created_at"] = c.created_at;
    cj["planned_flights"] = c.planned_flights;
    cj["stored_flights"] = distinct.size();
    cj["stored_rows"] = rows_total;
    cj["bins"] = {{"lambda_edges", bins.lambda},
                  {"fault_time_edges_s", bins.fault_time},
                  {"delay_edges_s", bins.delay}};
    static const ViewCounts kEmpty;
    json arm_reports = json::array();
    json zero_failures = json::array();
    for (const std::string& arm : arms) {
      const auto view = contents.views.find({c.id, arm});
      const auto rows = by_arm.find(arm);
      const json a = ArmReport(arm, rows == by_arm.end() ? std::span<const FlightRow>() : rows->second,
                               view == contents.views.end() ? kEmpty : view->second, bins);
      AddZeroFailures(a, &zero_failures);
      arm_reports.push_back(a);
    }
    cj["arms"] = arm_reports;
    json paired = json::array();
    for (std::size_t i = 0; i < arms.size(); ++i) {
      for (std::size_t k = i + 1; k < arms.size(); ++k) {
        const auto a = by_arm.find(arms[i]);
        const auto b = by_arm.find(arms[k]);
        paired.push_back(PairedJson(arms[i], a == by_arm.end() ? std::span<const FlightRow>() : a->second,
                                    arms[k], b == by_arm.end() ? std::span<const FlightRow>() : b->second));
      }
    }
    cj["paired"] = paired;
    cj["zero_failure"] = zero_failures;
    cj["zero_failure_runs_needed_95"] = {{"1e-2", stats::ZeroFailureRunsNeeded(1e-2)},
                                         {"1e-3", stats::ZeroFailureRunsNeeded(1e-3)},
                                         {"1e-4", stats::ZeroFailureRunsNeeded(1e-4)}};
    report["campaigns"].push_back(cj);
  }
  return report;
}

Result<json> BuildReport(const std::string& database_path) {
  Result<DatabaseContents> contents = ReadDatabase(database_path);
  if (!contents.ok()) return contents.errors();
  json report = ComputeReport(contents.value());
  if (std::vector<Diagnostic> e = AddSurvival(database_path, &report); !e.empty()) return e;  // survival.h
  return report;
}

}  // namespace shc::report
