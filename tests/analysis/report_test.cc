// Report numbers against direct SQL counts on the same database, published interval values, "not
// measured" rates, schema-version refusal, and the gate grammar.

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "analysis/report/database.h"
#include "analysis/report/format.h"
#include "analysis/report/gates.h"
#include "analysis/report/render.h"
#include "analysis/report/report.h"
#include "tests/support/direct_sql.h"
#include "tests/support/results_db.h"

namespace shc::report {
namespace {

using nlohmann::json;
using test::SyntheticFlight;
using test::TestDatabase;
using test::TestFlight;

// Exact comparisons of doubles that both sides compute with the same formula from the same inputs
// may still differ in the last bits through summation order: 1e-12 relative is far below the 4
// printed decimals.
constexpr double kSumTolerance = 1e-12;
// Published interval ends are given to 3 decimals: half a unit of the last digit.
constexpr double kPublishedRounding = 0.0005;
// The type-7 median is one interpolation between two stored doubles on both sides: a few ulps.
constexpr double kInterpolationTolerance = 1e-15;
// Gate thresholds just above/below a value are written with std::to_string (6 decimals, rounding
// up to 5e-7): a step of 1e-5 stays on the intended side.
constexpr double kGateStep = 1e-5;

std::string TempPath(const std::string& name) { return test::TempPath("shc_report_test", name); }

// Direct SQL on the `flight` table (not the views the report reads).
class Sql : public test::DirectSql {
 public:
  using DirectSql::DirectSql;
  std::uint64_t Count(const std::string& where) {
    return static_cast<std::uint64_t>(Number("SELECT COUNT(*) FROM flight WHERE " + where));
  }
};

const json& Arm(const json& report, const std::string& name) {
  for (const json& a : report["campaigns"][0]["arms"]) {
    if (a["name"] == name) return a;
  }
  throw std::runtime_error("no arm " + name);
}

void ExpectProportion(const json& p, std::uint64_t k, std::uint64_t n, const std::string& what) {
  EXPECT_EQ(p["k"].get<std::uint64_t>(), k) << what;
  EXPECT_EQ(p["n"].get<std::uint64_t>(), n) << what;
  if (n == 0) {
    EXPECT_TRUE(p["p"].is_null()) << what;
    EXPECT_TRUE(p["wilson_95"].is_null()) << what;
    EXPECT_TRUE(p["clopper_pearson_95"].is_null()) << what;
  } else {
    EXPECT_DOUBLE_EQ(p["p"].get<double>(), static_cast<double>(k) / static_cast<double>(n)) << what;
    const double lo = p["wilson_95"][0].get<double>(), hi = p["wilson_95"][1].get<double>();
    EXPECT_LE(lo, p["p"].get<double>()) << what;
    EXPECT_GE(hi, p["p"].get<double>()) << what;
  }
}

json Build(const std::string& path) {
  Result<json> r = BuildReport(path);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : FormatDiagnostics(r.errors()));
  return r.ok() ? r.value() : json();
}

TEST(ReportDatabase, SupportedVersionIsTheSchemaFilesVersion) {
  const std::string sql = test::ReadSchemaSql(SHC_SOURCE_DIR);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(sql, m, std::regex(R"(PRAGMA user_version = (\d+);)")));
  EXPECT_EQ(std::stoi(m[1]), kSupportedSchemaVersion);
}

TEST(ReportDatabase, RefusesUnknownSchemaVersionNamingTheFile) {
  const std::string path = TempPath("newer.sqlite");
  {
    TestDatabase db(path, SHC_SOURCE_DIR);
    db.Add(SyntheticFlight(0, "shc"));
    db.Exec("COMMIT");
    db.Exec("PRAGMA user_version = 7");
    db.Exec("BEGIN");
  }
  const Result<DatabaseContents> r = ReadDatabase(path);
  ASSERT_FALSE(r.ok());
  const std::string message = FormatDiagnostics(r.errors());
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("schema version 7"), std::string::npos) << message;
}

TEST(ReportDatabase, RefusesFilesThatAreNotShcDatabases) {
  const std::string text = TempPath("text.sqlite");
  std::ofstream(text) << "not a database at all, just some text that is long enough to be a header\n";
  EXPECT_FALSE(ReadDatabase(text).ok());
  const std::string other = TempPath("other.sqlite");
  {
    sqlite3* db = nullptr;
    sqlite3_open(other.c_str(), &db);
    sqlite3_exec(db, "CREATE TABLE t (x INTEGER)", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  const Result<DatabaseContents> r = ReadDatabase(other);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(FormatDiagnostics(r.errors()).find("not an shc results database"), std::string::npos);
  EXPECT_FALSE(ReadDatabase(TempPath("missing.sqlite")).ok());
}

// 950 of 1000 faulty flights detected → Wilson [0.935, 0.962] (docs/metrics.md §2); 0 of 299
// fault-free flights with a false alarm → Clopper–Pearson zero-failure bound < 0.01.
TEST(Report, PublishedIntervalValues) {
  const std::string path = TempPath("published.sqlite");
  {
    TestDatabase db(path, SHC_SOURCE_DIR);
    for (int i = 0; i < 1000; ++i) {
      FlightRecord f = TestFlight(i);
      f.fault_actuator = i % 4;
      f.fault_kind = "abrupt";
      f.t_fault = 5.0;
      f.fault_lambda = 0.5;
      f.detected = i < 950;
      if (f.detected) f.detection_delay_s = 0.1;
      db.Add(f);
    }
    for (int i = 1000; i < 1299; ++i) {
      db.Add(TestFlight(i));
    }
  }
  const json report = Build(path);
  const json& a = Arm(report, "shc");
  ExpectProportion(a["p_detect"], 950, 1000, "p_detect");
  EXPECT_NEAR(a["p_detect"]["wilson_95"][0].get<double>(), 0.935, kPublishedRounding);
  EXPECT_NEAR(a["p_detect"]["wilson_95"][1].get<double>(), 0.962, kPublishedRounding);
  ExpectProportion(a["p_false_alarm"], 0, 299, "p_false_alarm");
  EXPECT_LT(a["p_false_alarm"]["zero_failure_upper_95"].get<double>(), 0.01);
  EXPECT_GT(a["p_false_alarm"]["zero_failure_upper_95"].get<double>(), 0.0099);
  // The zero-failure statement is listed.
  bool listed = false;
  for (const json& z : report["campaigns"][0]["zero_failure"]) listed = listed || z["metric"] == "p_false_alarm";
  EXPECT_TRUE(listed);
  // The Markdown prints the same rounded numbers.
  const std::string md = RenderMarkdown(report);
  EXPECT_NE(md.find("950/1000"), std::string::npos);
  EXPECT_NE(md.find(FormatInterval(a["p_detect"]["wilson_95"])), std::string::npos);
}

TEST(Report, NoFaultFreeFlightsMeansFalseAlarmNotMeasured) {
  const std::string path = TempPath("no_fault_free.sqlite");
  {
    TestDatabase db(path, SHC_SOURCE_DIR);
    for (int i = 0; i < 50; ++i) {
      FlightRecord f = SyntheticFlight(i, "shc");
      if (f.fault_actuator < 0) {
        f.fault_actuator = 1;
        f.fault_kind = "abrupt";
        f.t_fault = 4.0;
        f.fault_lambda = 0.3;
        f.false_alarm = false;
        f.false_alarm_count = 0;
      }
      db.Add(f);
    }
  }
  const json report = Build(path);
  const json& a = Arm(report, "shc");
  EXPECT_EQ(a["fault_free_flights"].get<int>(), 0);
  ExpectProportion(a["p_false_alarm"], 0, 0, "p_false_alarm");
  EXPECT_FALSE(a["p_false_alarm"].contains("zero_failure_upper_95"));
  EXPECT_TRUE(a["false_alarm_per_hour"]["per_hour"].is_null());
  EXPECT_TRUE(a["false_alarm_per_hour"]["garwood_95"].is_null());
  EXPECT_TRUE(a["false_alarm_per_hour"]["upper_95"].is_null());
  EXPECT_TRUE(a["convergence"]["p_false_alarm"].empty());
  const std::string md = RenderMarkdown(report);
  EXPECT_NE(md.find("| shc: P(false alarm) | 0/0 | not measured | not measured | not measured |"), std::string::npos) << md;
}

// The report's counts equal counts taken directly from the flight table with SQL.
TEST(Report, NumbersEqualDirectSqlCounts) {
  const std::string path = TempPath("counts.sqlite");
  constexpr int kFlights = 600;
  const std::vector<std::string> arms = {"shc", "no_ftc"};
  {
    TestDatabase db(path, SHC_SOURCE_DIR, arms, kFlights);
    for (const std::string& arm : arms) {
      for (int i = 0; i < kFlights; ++i) db.Add(SyntheticFlight(i, arm));
    }
  }
  const json report = Build(path);
  Sql sql(path);
  EXPECT_EQ(report["campaigns"][0]["stored_flights"].get<int>(), kFlights);
  for (const std::string& arm : arms) {
    SCOPED_TRACE(arm);
    const json& a = Arm(report, arm);
    const std::string in_arm = "arm = '" + arm + "'";
    const std::string faulty = in_arm + " AND fault_actuator <> -1";
    const std::string fault_free = in_arm + " AND fault_actuator = -1";
    const std::uint64_t n_faulty = sql.Count(faulty), n_free = sql.Count(fault_free);
    ASSERT_GT(n_faulty, 100u);
    ASSERT_GT(n_free, 50u);
    EXPECT_EQ(a["flights"].get<std::uint64_t>(), sql.Count(in_arm));
    ExpectProportion(a["p_detect"], sql.Count(faulty + " AND detected = 1"), n_faulty, "p_detect");
    ExpectProportion(a["p_missed"], sql.Count(faulty + " AND detected = 0"), n_faulty, "p_missed");
    ExpectProportion(a["p_false_alarm"], sql.Count(fault_free + " AND false_alarm = 1"), n_free, "p_false_alarm");
    EXPECT_EQ(a["false_alarm_per_hour"]["count"].get<double>(),
              sql.Number("SELECT SUM(false_alarm_count) FROM flight WHERE " + fault_free));
    EXPECT_NEAR(a["false_alarm_per_hour"]["exposure_h"].get<double>(),
                sql.Number("SELECT SUM(flight_time_s) / 3600.0 FROM flight WHERE " + fault_free),
                kSumTolerance * a["false_alarm_per_hour"]["exposure_h"].get<double>());
    ExpectProportion(a["p_isolation"], sql.Count(faulty + " AND isolated_actuator = fault_actuator"), n_faulty,
                     "p_isolation");
    ExpectProportion(a["p_isolation_given_detected"],
                     sql.Count(faulty + " AND detected = 1 AND isolated_actuator = fault_actuator"),
                     sql.Count(faulty + " AND detected = 1"), "p_isolation_given_detected");
    ExpectProportion(a["p_wrong_isolation"],
                     sql.Count(faulty + " AND isolated_actuator <> -1 AND isolated_actuator <> fault_actuator"),
                     n_faulty, "p_wrong_isolation");
    for (const char* outcome : kOutcomeNames) {
      ExpectProportion(a["outcomes"][outcome], sql.Count(in_arm + " AND outcome = '" + outcome + "'"),
                       sql.Count(in_arm), outcome);
    }
    ExpectProportion(a["p_safe_given_detected"], sql.Count(faulty + " AND detected = 1 AND outcome = 'reached_goal'"),
                     sql.Count(faulty + " AND detected = 1"), "safe|detected");
    ExpectProportion(a["p_safe_given_missed"], sql.Count(faulty + " AND detected = 0 AND outcome = 'reached_goal'"),
                     sql.Count(faulty + " AND detected = 0"), "safe|missed");
    // Confusion matrix cells.
    for (int t = 0; t < kNumActuators; ++t) {
      for (int i = -1; i < kNumActuators; ++i) {
        const std::uint64_t n = sql.Count(in_arm + " AND fault_actuator = " + std::to_string(t) +
                                          " AND isolated_actuator = " + std::to_string(i));
        EXPECT_EQ(a["confusion"]["counts"][t][i < 0 ? 4 : i].get<std::uint64_t>(), n) << t << "," << i;
      }
    }
    // Detection delay: N, max and the type-7 median recomputed from the SQL column.
    std::vector<double> delays = sql.Column("SELECT detection_delay_s FROM flight WHERE " + faulty +
                                            " AND detected = 1 ORDER BY detection_delay_s");
    const json& d = a["detection_delay_s"];
    ASSERT_EQ(d["n"].get<std::size_t>(), delays.size());
    EXPECT_EQ(d["max"].get<double>(), delays.back());
    const double h = 0.5 * static_cast<double>(delays.size() - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(h));
    const double median = delays[lo] + (h - static_cast<double>(lo)) * (delays[std::min(lo + 1, delays.size() - 1)] - delays[lo]);
    EXPECT_NEAR(d["median"].get<double>(), median, kInterpolationTolerance);
    EXPECT_FALSE(d["wilks_95_95"].is_null());  // N ≥ 59
    // ROC sample sizes.
    EXPECT_EQ(a["roc"]["negatives"].get<std::uint64_t>(), sql.Count(in_arm + " AND wssr_max_pre_onset IS NOT NULL"));
    EXPECT_EQ(a["roc"]["positives"].get<std::uint64_t>(), sql.Count(faulty + " AND wssr_max_post_onset IS NOT NULL"));
    EXPECT_LE(a["roc"]["points"].size(), kMaxRocPoints);
    // Strata partition the faulty flights.
    std::uint64_t strata_total = 0;
    for (const json& s : a["stratified"]) strata_total += s["n"].get<std::uint64_t>();
    EXPECT_EQ(strata_total + a["recoverability"]["unbinned_faulty_flights"].get<std::uint64_t>(), n_faulty);
    // Convergence ends at the full sample.
    EXPECT_EQ(a["convergence"]["p_detect"].back()["n"].get<std::uint64_t>(), n_faulty);
    EXPECT_EQ(a["convergence"]["p_detect"].back()["k"], a["p_detect"]["k"]);
  }
  // Paired table from a direct SQL join on flight_index.
  const json& pair = report["campaigns"][0]["paired"][0];
  EXPECT_EQ(pair["first"], "shc");
  EXPECT_EQ(pair["second"], "no_ftc");
  const std::string join = "SELECT COUNT(*) FROM flight a JOIN flight b ON a.flight_index = b.flight_index "
                           "WHERE a.arm = 'shc' AND b.arm = 'no_ftc' AND ";
  EXPECT_EQ(pair["pairs"].get<double>(), kFlights);
  EXPECT_EQ(pair["only_first_safe"].get<double>(), sql.Number(join + "a.outcome = 'reached_goal' AND b.outcome <> 'reached_goal'"));
  EXPECT_EQ(pair["only_second_safe"].get<double>(), sql.Number(join + "a.outcome <> 'reached_goal' AND b.outcome = 'reached_goal'"));
  EXPECT_EQ(pair["both_safe"].get<double>(), sql.Number(join + "a.outcome = 'reached_goal' AND b.outcome = 'reached_goal'"));
  EXPECT_LT(pair["mcnemar_exact_p"].get<double>(), 0.05);  // the synthetic no_ftc arm is 25 points worse
}

// ---- gates ----

TEST(Gates, ParsesTheDocumentedExamples) {
  const Result<std::vector<Gate>> g = ParseGateFile(
      "# comment\ngates = [\n  \"lower95(p_detect) >= 0.99\",\n  \"upper95(p_false_alarm) <= 0.01\",\n"
      "  \"p(outcome.reached_goal, arm=shc) >= 0.9\",\n  \"lower95(p_detect, method=clopper_pearson) > 0.5\",\n"
      "  \"upper95(false_alarm_per_hour) <= 10\",\n  \"p95(detection_delay_s) <= 1.5\",\n]\n",
      "gates.toml");
  ASSERT_TRUE(g.ok()) << FormatDiagnostics(g.errors());
  ASSERT_EQ(g.value().size(), 6u);
  EXPECT_EQ(g.value()[0].statistic, "lower95");
  EXPECT_EQ(g.value()[0].metric, "p_detect");
  EXPECT_EQ(g.value()[0].line, 3);
  EXPECT_EQ(g.value()[2].arm.value(), "shc");
  EXPECT_EQ(g.value()[3].method, "clopper_pearson");
  EXPECT_EQ(g.value()[3].comparator, ">");
  EXPECT_DOUBLE_EQ(g.value()[5].threshold, 1.5);
}

TEST(Gates, BadFilesNameFileLineAndRule) {
  auto errors = [](const std::string& text) {
    const Result<std::vector<Gate>> g = ParseGateFile(text, "g.toml");
    EXPECT_FALSE(g.ok()) << text;
    return g.ok() ? std::string() : FormatDiagnostics(g.errors());
  };
  EXPECT_NE(errors("gates = [\n\"lower95(p_detekt) >= 0.99\"]\n").find("g.toml:2"), std::string::npos);
  EXPECT_NE(errors("gates = [\n\"lower95(p_detekt) >= 0.99\"]\n").find("unknown metric 'p_detekt'"), std::string::npos);
  EXPECT_NE(errors("gates = [\"median(p_detect) >= 0.9\"]").find("does not apply"), std::string::npos);
  EXPECT_NE(errors("gates = [\"p(p_detect) => 0.9\"]").find("comparator"), std::string::npos);
  EXPECT_NE(errors("gates = [\"p(p_detect) >= abc\"]").find("threshold"), std::string::npos);
  EXPECT_NE(errors("gates = [\"p(p_detect, method=wilson) >= 0.9\"]").find("method applies only"), std::string::npos);
  EXPECT_NE(errors("gates = [\"p(p_detect, colour=red) >= 0.9\"]").find("unknown or repeated option"), std::string::npos);
  EXPECT_NE(errors("gates = [1]").find("must be a string"), std::string::npos);
  EXPECT_NE(errors("gates = []").find("at least one"), std::string::npos);
  EXPECT_NE(errors("gate = [\"p(p_detect) >= 0.9\"]").find("unknown key"), std::string::npos);
  EXPECT_NE(errors("gates = [\"p(p_detect) >= 0.9\"\n").find("TOML syntax error"), std::string::npos);
  // All errors at once.
  const std::string both = errors("gates = [\n\"p(x) >= 1\",\n\"q(p_detect) >= 1\"]\n");
  EXPECT_NE(both.find("g.toml:2"), std::string::npos);
  EXPECT_NE(both.find("g.toml:3"), std::string::npos);
}

TEST(Gates, EvaluatePassFailAndNotMeasured) {
  const std::string path = TempPath("gates.sqlite");
  {
    TestDatabase db(path, SHC_SOURCE_DIR, {"shc", "no_ftc"});
    for (int i = 0; i < 300; ++i) {
      db.Add(SyntheticFlight(i, "shc"));
      db.Add(SyntheticFlight(i, "no_ftc"));
    }
  }
  const json report = Build(path);
  const double p_detect = Arm(report, "shc")["p_detect"]["p"].get<double>();
  const double lower = Arm(report, "shc")["p_detect"]["wilson_95"][0].get<double>();
  auto evaluate = [&](const std::string& gate) {
    const Result<std::vector<Gate>> g = ParseGateFile("gates = [\"" + gate + "\"]", "g.toml");
    EXPECT_TRUE(g.ok()) << gate;
    return EvaluateGates(g.value(), report, "g.toml");
  };
  EXPECT_TRUE(evaluate("p(p_detect) >= " + std::to_string(p_detect - kGateStep)).value()["passed"].get<bool>());
  EXPECT_FALSE(evaluate("lower95(p_detect) >= " + std::to_string(lower + kGateStep)).value()["passed"].get<bool>());
  EXPECT_TRUE(evaluate("lower95(p_detect) >= " + std::to_string(lower - kGateStep)).value()["passed"].get<bool>());
  // Without arm the gate is checked in both arms.
  EXPECT_EQ(evaluate("n(p_detect) > 0").value()["results"].size(), 2u);
  // shc is safer than no_ftc in the synthetic data.
  const double safe_shc = Arm(report, "shc")["outcomes"]["reached_goal"]["p"].get<double>();
  const json r = evaluate("p(outcome.reached_goal) >= " + std::to_string(safe_shc - kGateStep)).value();
  EXPECT_FALSE(r["passed"].get<bool>());
  EXPECT_TRUE(r["results"][0]["passed"].get<bool>());
  EXPECT_FALSE(r["results"][1]["passed"].get<bool>());
  // Unknown arm: an input error naming the gate's line.
  const Result<json> unknown = evaluate("p(p_detect, arm=oracle) >= 0.5");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(FormatDiagnostics(unknown.errors()).find("g.toml:1"), std::string::npos);
  EXPECT_NE(FormatDiagnostics(unknown.errors()).find("no arm 'oracle'"), std::string::npos);
}

TEST(Gates, NotMeasuredFails) {
  const std::string path = TempPath("gates_nm.sqlite");
  {
    TestDatabase db(path, SHC_SOURCE_DIR);
    FlightRecord f = SyntheticFlight(1, "shc");
    f.fault_actuator = 0;
    f.fault_kind = "abrupt";
    f.t_fault = 3.0;
    f.fault_lambda = 0.5;
    db.Add(f);
  }
  const json report = Build(path);
  const Result<std::vector<Gate>> g = ParseGateFile("gates = [\"upper95(p_false_alarm) <= 0.01\"]", "g.toml");
  ASSERT_TRUE(g.ok());
  const json r = EvaluateGates(g.value(), report, "g.toml").value();
  EXPECT_FALSE(r["passed"].get<bool>());
  EXPECT_TRUE(r["results"][0]["value"].is_null());
}

}  // namespace
}  // namespace shc::report
