#include "analysis/report/survival.h"

#include <sqlite3.h>

#include <algorithm>
#include <map>
#include <memory>
#include <optional>

#include "analysis/report/database.h"
#include "analysis/report/report.h"
#include "analysis/stats/paired.h"
#include "engine/io/read_only_database.h"

namespace shc::report {
namespace {

using json = nlohmann::json;

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};

// Runs `sql` and calls `row(stmt)` for every row; returns "" or SQLite's message.
template <class RowFn>
std::string Query(sqlite3* db, const char* sql, RowFn row) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK) return sqlite3_errmsg(db);
  std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)> statement(raw, &sqlite3_finalize);
  for (;;) {
    const int rc = sqlite3_step(raw);
    if (rc == SQLITE_DONE) return "";
    if (rc != SQLITE_ROW) return sqlite3_errmsg(db);
    row(raw);
  }
}

std::string Text(sqlite3_stmt* s, int c) {
  const unsigned char* t = sqlite3_column_text(s, c);
  return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
}
json Nullable(sqlite3_stmt* s, int c) {
  return sqlite3_column_type(s, c) == SQLITE_NULL ? json(nullptr) : json(sqlite3_column_double(s, c));
}

// One flight's pair of arms as v_safety_pairs gives it (arm_a < arm_b by name).
struct Pair {
  std::int64_t flight_index = 0;
  std::string arm_a, arm_b;
  int actuator = -1;
  std::string kind;
  json t_fault, lambda, bias;
  bool survived_a = false, survived_b = false, mission_a = false, mission_b = false;
  std::string outcome_a, outcome_b, violation_a, violation_b;
};

std::string ActuatorName(int a) { return a >= 0 && a < kNumActuators ? kActuatorNames[a] : "none"; }

json TableJson(const stats::PairedTable& t) {
  return json{{"pairs", t.n()},
              {"both", t.both},
              {"only_first", t.only_first},
              {"only_second", t.only_second},
              {"neither", t.neither},
              {"mcnemar_exact_p", t.n() > 0 ? json(stats::McNemarExact(t).p_value) : json(nullptr)}};
}

// The pair (first, second) in campaign arm order from the rows of v_safety_pairs.
json PairJson(const std::string& db, const std::string& first, const std::string& second,
              const std::vector<Pair>& rows) {
  std::vector<bool> s1, s2, m1, m2;
  json discordant = json::array();
  std::uint64_t discordant_total = 0;
  for (const Pair& p : rows) {
    const bool flip = p.arm_a != first;  // the view orders by name; the report by the campaign's list
    if ((flip ? p.arm_b : p.arm_a) != first || (flip ? p.arm_a : p.arm_b) != second) continue;
    const bool sf = flip ? p.survived_b : p.survived_a, ss = flip ? p.survived_a : p.survived_b;
    s1.push_back(sf);
    s2.push_back(ss);
    m1.push_back(flip ? p.mission_b : p.mission_a);
    m2.push_back(flip ? p.mission_a : p.mission_b);
    if (sf == ss) continue;
    if (++discordant_total > kMaxDiscordantListed) continue;
    discordant.push_back(json{{"flight_index", p.flight_index},
                              {"fault_actuator", ActuatorName(p.actuator)},
                              {"fault_kind", p.kind},
                              {"t_fault_s", p.t_fault},
                              {"fault_lambda", p.lambda},
                              {"fault_bias", p.bias},
                              {"survived", sf ? first : second},
                              {"outcome_first", flip ? p.outcome_b : p.outcome_a},
                              {"outcome_second", flip ? p.outcome_a : p.outcome_b},
                              {"violation_first", flip ? p.violation_b : p.violation_a},
                              {"violation_second", flip ? p.violation_a : p.violation_b},
                              {"replay_first", ReplayCommand(db, p.flight_index, first)},
                              {"replay_second", ReplayCommand(db, p.flight_index, second)}});
  }
  return json{{"first", first},
              {"second", second},
              {"survive", TableJson(stats::TabulatePairs(s1, s2))},
              {"mission", TableJson(stats::TabulatePairs(m1, m2))},
              {"discordant_survival", discordant},
              {"discordant_survival_total", discordant_total}};
}

// Not-survived faulty flights per arm by onset bin (equal width over the campaign's onsets).
json UnsurvivedOnsets(sqlite3* db, std::int64_t campaign, const std::vector<std::string>& arms, std::string* error) {
  std::optional<double> lo, hi;
  std::vector<std::tuple<std::string, double, bool, double>> rows;  // arm, onset, survived, path fraction
  const std::string sql = "SELECT arm, t_fault_s, survived, COALESCE(fault_path_fraction, -1) FROM v_flight_fdd WHERE fault_actuator <> -1 AND "
                          "t_fault_s IS NOT NULL AND campaign_id = " + std::to_string(campaign);
  *error = Query(db, sql.c_str(), [&](sqlite3_stmt* s) {
    const double t = sqlite3_column_double(s, 1);
    rows.emplace_back(Text(s, 0), t, sqlite3_column_int64(s, 2) != 0, sqlite3_column_double(s, 3));
    lo = lo ? std::min(*lo, t) : t;
    hi = hi ? std::max(*hi, t) : t;
  });
  json out = {{"edges_s", json::array()}, {"arms", json::array()}, {"path_fraction_edges", json::array()}};
  if (!lo) return out;
  const int n = *hi > *lo ? kUnsurvivedOnsetBins : 1;
  for (int b = 0; b <= n; ++b) out["edges_s"].push_back(b == n ? *hi : *lo + (*hi - *lo) * b / n);
  for (int b = 0; b <= kUnsurvivedOnsetBins; ++b) out["path_fraction_edges"].push_back(double(b) / kUnsurvivedOnsetBins);
  for (const std::string& arm : arms) {
    std::vector<std::uint64_t> lost(n, 0), total(n, 0);
    std::vector<std::uint64_t> path_lost(kUnsurvivedOnsetBins, 0), path_total(kUnsurvivedOnsetBins, 0);
    for (const auto& [a, t, survived, fraction] : rows) {
      if (a != arm) continue;
      const int b = std::min(n - 1, static_cast<int>(n * (t - *lo) / std::max(*hi - *lo, 1e-300)));
      ++total[b];
      if (!survived) ++lost[b];
      if (fraction < 0.0) continue;  // fault-free or a one-node scene: no position along a path
      const int p = std::min(kUnsurvivedOnsetBins - 1, static_cast<int>(kUnsurvivedOnsetBins * fraction));
      ++path_total[p];
      if (!survived) ++path_lost[p];
    }
    out["arms"].push_back(json{{"name", arm}, {"not_survived", lost}, {"faulty", total},
                               {"not_survived_by_path", path_lost}, {"faulty_by_path", path_total}});
  }
  return out;
}

}  // namespace

std::string ReplayCommand(const std::string& database_path, std::int64_t flight_index, const std::string& arm) {
  return "shc replay " + database_path + " --flight " + std::to_string(flight_index) + " --arm " + arm;
}

std::vector<Diagnostic> AddSurvival(const std::string& path, json* report) {
  std::string error;
  std::unique_ptr<sqlite3, DbCloser> db(io::OpenReadOnlyDatabase(path, &error));
  if (!db) return {Diagnostic{path, 0, 0, "", error}};
  auto fail = [&](const char* what) { return std::vector<Diagnostic>{Diagnostic{path, 0, 0, what, error}}; };
  json survival = json::array();
  for (const json& c : (*report)["campaigns"]) {
    const std::int64_t id = c.at("id").get<std::int64_t>();
    std::vector<std::string> arms;
    for (const json& a : c.at("arms")) arms.push_back(a.at("name").get<std::string>());
    std::map<std::string, json> per_arm;
    const std::string where = " WHERE campaign_id = " + std::to_string(id);
    error = Query(db.get(), ("SELECT arm, n, survived, mission_complete, n_faulty, recovered FROM v_survival" + where).c_str(),
                  [&](sqlite3_stmt* s) {
                    const auto n = static_cast<std::uint64_t>(sqlite3_column_int64(s, 1));
                    const auto faulty = static_cast<std::uint64_t>(sqlite3_column_int64(s, 4));
                    per_arm[Text(s, 0)] = json{
                        {"name", Text(s, 0)},
                        {"flights", n},
                        {"p_survive", ProportionJson(static_cast<std::uint64_t>(sqlite3_column_int64(s, 2)), n)},
                        {"p_mission", ProportionJson(static_cast<std::uint64_t>(sqlite3_column_int64(s, 3)), n)},
                        {"p_recovered", ProportionJson(static_cast<std::uint64_t>(sqlite3_column_int64(s, 5)), faulty)}};
                  });
    if (!error.empty()) return fail("v_survival");
    std::vector<Pair> pairs;
    error = Query(db.get(),
                  ("SELECT flight_index, arm_a, arm_b, fault_actuator, fault_kind, t_fault_s, fault_lambda, fault_bias, "
                   "survived_a, survived_b, mission_a, mission_b, outcome_a, outcome_b, violation_a, violation_b "
                   "FROM v_safety_pairs" + where + " ORDER BY flight_index").c_str(),
                  [&](sqlite3_stmt* s) {
                    Pair p;
                    p.flight_index = sqlite3_column_int64(s, 0);
                    p.arm_a = Text(s, 1);
                    p.arm_b = Text(s, 2);
                    p.actuator = sqlite3_column_int(s, 3);
                    p.kind = Text(s, 4);
                    p.t_fault = Nullable(s, 5);
                    p.lambda = Nullable(s, 6);
                    p.bias = Nullable(s, 7);
                    p.survived_a = sqlite3_column_int(s, 8) != 0;
                    p.survived_b = sqlite3_column_int(s, 9) != 0;
                    p.mission_a = sqlite3_column_int(s, 10) != 0;
                    p.mission_b = sqlite3_column_int(s, 11) != 0;
                    p.outcome_a = Text(s, 12);
                    p.outcome_b = Text(s, 13);
                    p.violation_a = Text(s, 14);
                    p.violation_b = Text(s, 15);
                    pairs.push_back(std::move(p));
                  });
    if (!error.empty()) return fail("v_safety_pairs");
    json cj = {{"campaign_id", id}, {"name", c.at("name")}, {"arms", json::array()}, {"paired", json::array()}};
    for (const std::string& arm : arms) {
      const auto it = per_arm.find(arm);
      if (it != per_arm.end()) cj["arms"].push_back(it->second);
    }
    for (std::size_t i = 0; i < arms.size(); ++i) {
      for (std::size_t k = i + 1; k < arms.size(); ++k) cj["paired"].push_back(PairJson(path, arms[i], arms[k], pairs));
    }
    cj["unsurvived_onsets"] = UnsurvivedOnsets(db.get(), id, arms, &error);
    if (!error.empty()) return fail("flight");
    survival.push_back(cj);
  }
  (*report)["survival"] = survival;
  return {};
}

namespace {

std::string Short(const json& proportion) {
  return FormatCount(proportion) + " = " + FormatProbability(proportion.at("p"));
}

std::string Pairs(const json& t) {
  return t.at("both").dump() + " / " + t.at("only_first").dump() + " / " + t.at("only_second").dump() + " / " +
         t.at("neither").dump();
}

Block TableOf(Table t) {
  Block b;
  b.kind = Block::Kind::kTable;
  b.table = std::move(t);
  return b;
}

Block TextOf(std::string text) {
  Block b;
  b.text = std::move(text);
  return b;
}

}  // namespace

namespace {

// Both sections in one pass over report["survival"]; the section functions keep one each.
void LayoutBoth(const json& report, Section* survival_section, Section* discordant_section) {
  Section& survival = *survival_section;
  Section& discordant = *discordant_section;
  survival.blocks.push_back(TextOf(
      "Survived: no loss of control, collision, corridor exit or unrecovered saturation at any time. "
      "Mission: survived and at the goal within tolerance by the deadline. Recovered: back within the "
      "recovery tolerance of the reference at the end and held (faulty flights). Thresholds: [safety] "
      "of the spec (docs/outcomes.md). Intervals are two-sided 95 %."));
  discordant.blocks.push_back(TextOf(
      "Flights one arm survived and the other did not (common random numbers: the same seed in both). "
      "Each row's replay commands re-fly it from the database."));
  if (!report.contains("survival")) {  // ComputeReport alone: BuildReport adds it (AddSurvival)
    survival.blocks.push_back(TextOf("Not in this report document (no survival member)."));
    return;
  }
  const bool several = report.at("survival").size() > 1;
  for (const json& c : report.at("survival")) {
    const std::string prefix = several ? "campaign " + c.at("name").get<std::string>() + ": " : "";
    Table arms{prefix + "P(survive), P(mission), P(recovered | fault) per arm",
               {"arm", "flights", "P(survive)", "Wilson 95 %", "Clopper-Pearson 95 %", "P(mission)", "Wilson 95 %",
                "Clopper-Pearson 95 %", "P(recovered | fault)"},
               {}};
    for (const json& a : c.at("arms")) {
      const json& s = a.at("p_survive");
      const json& m = a.at("p_mission");
      arms.rows.push_back({a.at("name").get<std::string>(), a.at("flights").dump(), Short(s),
                           FormatInterval(s.at("wilson_95")), FormatInterval(s.at("clopper_pearson_95")), Short(m),
                           FormatInterval(m.at("wilson_95")), FormatInterval(m.at("clopper_pearson_95")),
                           Short(a.at("p_recovered"))});
    }
    survival.blocks.push_back(TableOf(arms));
    Table mcnemar{prefix + "Paired by flight: both / only first / only second / neither, exact McNemar p",
                  {"first", "second", "survive", "McNemar p (survive)", "mission", "McNemar p (mission)"},
                  {}};
    for (const json& p : c.at("paired")) {
      mcnemar.rows.push_back({p.at("first").get<std::string>(), p.at("second").get<std::string>(),
                              Pairs(p.at("survive")), FormatValue(p.at("survive").at("mcnemar_exact_p")),
                              Pairs(p.at("mission")), FormatValue(p.at("mission").at("mcnemar_exact_p"))});
      Table d{prefix + p.at("first").get<std::string>() + " vs " + p.at("second").get<std::string>() + ": " +
                  p.at("discordant_survival_total").dump() + " discordant flights" +
                  (p.at("discordant_survival_total").get<std::size_t>() > kMaxDiscordantListed
                       ? " (first " + std::to_string(kMaxDiscordantListed) + " listed)"
                       : ""),
              {"flight", "fault", "onset [s]", "λ", "ū", "survived", "outcome (first)", "outcome (second)",
               "replay (first)", "replay (second)"},
              {}};
      for (const json& f : p.at("discordant_survival")) {
        auto outcome = [&](const char* o, const char* v) {
          const std::string why = f.at(v).get<std::string>();
          return f.at(o).get<std::string>() + (why.empty() ? "" : " (" + why + ")");
        };
        d.rows.push_back({f.at("flight_index").dump(),
                          f.at("fault_actuator").get<std::string>() + " " + f.at("fault_kind").get<std::string>(),
                          FormatValue(f.at("t_fault_s")), FormatValue(f.at("fault_lambda")),
                          FormatValue(f.at("fault_bias")), f.at("survived").get<std::string>(),
                          outcome("outcome_first", "violation_first"), outcome("outcome_second", "violation_second"),
                          f.at("replay_first").get<std::string>(), f.at("replay_second").get<std::string>()});
      }
      discordant.blocks.push_back(TableOf(d));
    }
    survival.blocks.push_back(TableOf(mcnemar));
    const json& onsets = c.at("unsurvived_onsets");
    if (!onsets.at("arms").empty()) {
      Table where{prefix + "Faulty flights not survived by fault onset (not survived / faulty)", {"arm"}, {}};
      const json& e = onsets.at("edges_s");
      for (std::size_t b = 0; b + 1 < e.size(); ++b) {
        where.header.push_back("[" + FormatValue(e[b]) + ", " + FormatValue(e[b + 1]) + (b + 2 == e.size() ? "] s" : ") s"));
      }
      for (const json& a : onsets.at("arms")) {
        std::vector<std::string> row{a.at("name").get<std::string>()};
        for (std::size_t b = 0; b < a.at("faulty").size(); ++b) {
          row.push_back(a.at("not_survived")[b].dump() + "/" + a.at("faulty")[b].dump());
        }
        where.rows.push_back(row);
      }
      survival.blocks.push_back(TableOf(where));
      Table along{prefix + "Faulty flights not survived by where on the path the fault began (arc length / path length)",
                  {"arm"}, {}};
      const json& pe = onsets.at("path_fraction_edges");
      for (std::size_t b = 0; b + 1 < pe.size(); ++b) {
        along.header.push_back("[" + FormatValue(pe[b]) + ", " + FormatValue(pe[b + 1]) + (b + 2 == pe.size() ? "]" : ")"));
      }
      std::uint64_t on_path = 0;
      for (const json& a : onsets.at("arms")) {
        std::vector<std::string> row{a.at("name").get<std::string>()};
        for (std::size_t b = 0; b < a.at("faulty_by_path").size(); ++b) {
          on_path += a.at("faulty_by_path")[b].get<std::uint64_t>();
          row.push_back(a.at("not_survived_by_path")[b].dump() + "/" + a.at("faulty_by_path")[b].dump());
        }
        along.rows.push_back(row);
      }
      if (on_path > 0) survival.blocks.push_back(TableOf(along));
    }
  }
}

}  // namespace

void LayoutSurvival(const json& report, Section* x) {
  Section discordant;
  LayoutBoth(report, x, &discordant);
}

void LayoutDiscordant(const json& report, Section* x) {
  Section survival;
  LayoutBoth(report, &survival, x);
}

}  // namespace shc::report
