// The report's survival sections equal direct SQL on the `flight` table (analysis/report/survival.h).

#include "analysis/report/survival.h"

#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/report/report.h"
#include "tests/support/direct_sql.h"
#include "tests/support/results_db.h"

namespace shc::report {
namespace {

using nlohmann::json;

std::string TempPath(const std::string& name) { return test::TempPath("shc_survival_test", name); }

// Direct SQL on the `flight` table (not the views the report reads).
class Sql : public test::DirectSql {
 public:
  using DirectSql::DirectSql;
  std::int64_t Count(const std::string& sql) { return std::stoll(Rows(sql).at(0).at(0)); }
};

// Arms in an order that is not the names' order (the view pairs arms by name; the report by the
// campaign's list), so the pairing is checked in both directions.
const std::vector<std::string> kArms = {"shc", "no_ftc", "oracle_fdd"};
constexpr int kFlights = 300;

// Survival and mission drawn independently per arm from counter-based uniforms, so every cell of
// every 2 × 2 table is populated.
FlightRecord Flight(int i, int arm) {
  FlightRecord f = test::SyntheticFlight(i, kArms[arm]);
  const auto u = static_cast<std::uint64_t>(i);
  f.survived = test::Uniform(u, 100 + arm) < 0.8 - 0.1 * arm;
  f.mission_complete = f.survived && test::Uniform(u, 200 + arm) < 0.7;
  if (!f.survived) f.safety_violation = "corridor";
  if (f.fault_actuator >= 0) f.recovered = f.survived && test::Uniform(u, 300 + arm) < 0.6;
  return f;
}

class SurvivalReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("survival.sqlite");
    test::TestDatabase db(path_, SHC_SOURCE_DIR, kArms, kFlights);
    for (int i = 0; i < kFlights; ++i) {
      for (int a = 0; a < static_cast<int>(kArms.size()); ++a) db.Add(Flight(i, a));
    }
    db.Close();
    Result<json> built = BuildReport(path_);
    ASSERT_TRUE(built.ok());
    report_ = built.value();
    ASSERT_EQ(report_.at("survival").size(), 1u);
  }
  std::string path_;
  json report_;
};

TEST_F(SurvivalReportTest, PerArmProportionsEqualSql) {
  Sql sql(path_);
  const json& arms = report_["survival"][0]["arms"];
  ASSERT_EQ(arms.size(), kArms.size());
  for (std::size_t a = 0; a < kArms.size(); ++a) {
    const std::string where = " FROM flight WHERE arm = '" + kArms[a] + "'";
    EXPECT_EQ(arms[a]["name"], kArms[a]);
    EXPECT_EQ(arms[a]["p_survive"]["k"].get<std::int64_t>(), sql.Count("SELECT SUM(survived)" + where));
    EXPECT_EQ(arms[a]["p_survive"]["n"].get<std::int64_t>(), sql.Count("SELECT COUNT(*)" + where));
    EXPECT_EQ(arms[a]["p_mission"]["k"].get<std::int64_t>(), sql.Count("SELECT SUM(mission_complete)" + where));
    EXPECT_EQ(arms[a]["p_recovered"]["k"].get<std::int64_t>(),
              sql.Count("SELECT SUM(recovered)" + where + " AND fault_actuator <> -1"));
    EXPECT_EQ(arms[a]["p_recovered"]["n"].get<std::int64_t>(),
              sql.Count("SELECT COUNT(*)" + where + " AND fault_actuator <> -1"));
    EXPECT_EQ(arms[a]["p_survive"], ProportionJson(arms[a]["p_survive"]["k"], arms[a]["p_survive"]["n"]));
  }
}

TEST_F(SurvivalReportTest, McNemarCountsAndDiscordantPairsEqualSql) {
  Sql sql(path_);
  const json& paired = report_["survival"][0]["paired"];
  ASSERT_EQ(paired.size(), 3u);
  for (const json& p : paired) {
    const std::string first = p["first"], second = p["second"];
    const std::string join = " FROM flight a JOIN flight b ON a.flight_index = b.flight_index WHERE a.arm = '" +
                             first + "' AND b.arm = '" + second + "'";
    for (const char* column : {"survived", "mission_complete"}) {
      const json& t = p[std::string(column) == "survived" ? "survive" : "mission"];
      const std::string c = column;
      EXPECT_EQ(t["both"].get<std::int64_t>(), sql.Count("SELECT COUNT(*)" + join + " AND a." + c + " AND b." + c));
      EXPECT_EQ(t["only_first"].get<std::int64_t>(),
                sql.Count("SELECT COUNT(*)" + join + " AND a." + c + " AND NOT b." + c));
      EXPECT_EQ(t["only_second"].get<std::int64_t>(),
                sql.Count("SELECT COUNT(*)" + join + " AND NOT a." + c + " AND b." + c));
      EXPECT_EQ(t["neither"].get<std::int64_t>(),
                sql.Count("SELECT COUNT(*)" + join + " AND NOT a." + c + " AND NOT b." + c));
      EXPECT_GT(t["only_first"].get<int>() * t["only_second"].get<int>(), 0) << "the data exercise both cells";
    }
    const auto rows = sql.Rows("SELECT a.flight_index, a.outcome, b.outcome, CASE WHEN a.survived THEN '" + first +
                               "' ELSE '" + second + "' END" + join + " AND a.survived <> b.survived ORDER BY a.flight_index");
    ASSERT_EQ(p["discordant_survival_total"].get<std::size_t>(), rows.size());
    ASSERT_EQ(p["discordant_survival"].size(), rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const json& d = p["discordant_survival"][r];
      EXPECT_EQ(std::to_string(d["flight_index"].get<std::int64_t>()), rows[r][0]);
      EXPECT_EQ(d["outcome_first"], rows[r][1]);
      EXPECT_EQ(d["outcome_second"], rows[r][2]);
      EXPECT_EQ(d["survived"], rows[r][3]);
      EXPECT_EQ(d["replay_first"], ReplayCommand(path_, d["flight_index"], first));
      EXPECT_EQ(d["replay_first"], "shc replay " + path_ + " --flight " + rows[r][0] + " --arm " + first);
    }
  }
}

TEST_F(SurvivalReportTest, TheLayoutPutsBothSectionsAfterTheSummary) {
  const Layout layout = LayoutReport(report_);
  ASSERT_GE(layout.sections.size(), 3u);
  EXPECT_EQ(layout.sections[0].id, "summary");
  EXPECT_EQ(layout.sections[1].id, "survival");
  EXPECT_EQ(layout.sections[2].id, "discordant");
  std::set<std::string> ids;
  for (const Section& s : layout.sections) ids.insert(s.id);
  for (const std::string& id : SectionIds()) EXPECT_EQ(ids.count(id), 1u) << id;
  // The summary's headline table carries P(survive) and P(mission) per arm (the last two columns).
  const Table* headline = nullptr;
  for (const Block& b : layout.sections[0].blocks) {
    if (b.kind == Block::Kind::kTable && b.table.caption.find("Headline") != std::string::npos) headline = &b.table;
  }
  ASSERT_NE(headline, nullptr);
  ASSERT_EQ(headline->header.size(), 10u);
  EXPECT_EQ(headline->header[8], "P(survive)");
  EXPECT_EQ(headline->header[9], "P(mission)");
  ASSERT_EQ(headline->rows.size(), kArms.size());
  for (std::size_t a = 0; a < kArms.size(); ++a) {
    const json& arm = report_.at("survival").at(0).at("arms").at(a);
    ASSERT_EQ(headline->rows[a][0], arm.at("name").get<std::string>());
    EXPECT_EQ(headline->rows[a][8], FormatProbability(arm.at("p_survive").at("p")) + " " +
                                        FormatInterval(arm.at("p_survive").at("wilson_95")));
    EXPECT_EQ(headline->rows[a][9], FormatProbability(arm.at("p_mission").at("p")) + " " +
                                        FormatInterval(arm.at("p_mission").at("wilson_95")));
  }
}

}  // namespace
}  // namespace shc::report
