// End-to-end: `shc campaign hash` and `shc campaign merge`, exit codes 0 and 2 with messages that
// name the file and the rule, and no output file on refusal.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "engine/campaign/store.h"
#include "tests/campaign/store_test_support.h"
#include "tests/support/run_command.h"

namespace shc::campaign {
namespace {

namespace fs = std::filesystem;

const std::string kShc = SHC_CLI;

std::vector<FlightRecord> Shard(const std::vector<FlightRecord>& all, int i) {
  std::vector<FlightRecord> out;
  for (const FlightRecord& r : all) {
    if (r.flight_index % 3 == i) out.push_back(r);
  }
  return out;
}

TEST(CampaignStoreCliTest, HashPrintsTheContentHash) {
  const std::string dir = shc::test::FreshDirectory("cli_hash");
  test::WriteDatabase(dir + "/a.sqlite", test::MakeRecords(20), 6);
  const shc::test::CommandResult r = shc::test::Run(kShc + " campaign hash " + dir + "/a.sqlite");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, ContentHashOfRecords(test::MakeRecords(20)) + "\n");

  const shc::test::CommandResult help = shc::test::Run(kShc + " campaign --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("hash"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("merge"), std::string::npos) << help.out;
}

TEST(CampaignStoreCliTest, HashRefusesBadDatabasesWithExitTwo) {
  const std::string dir = shc::test::FreshDirectory("cli_hash_bad");
  std::ofstream(dir + "/text.sqlite") << std::string(1000, 'x');
  test::WriteDatabase(dir + "/newer.sqlite", {test::MakeRecord(1)}, 1);
  ASSERT_EQ(test::RawExec(dir + "/newer.sqlite", "PRAGMA user_version = 7"), "");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"missing.sqlite", "no such file"},
      {"text.sqlite", "not an shc results database"},
      {"newer.sqlite", "user_version: schema version 7 is newer"},
  };
  for (const auto& [file, rule] : cases) {
    const shc::test::CommandResult r = shc::test::Run(kShc + " campaign hash " + dir + "/" + file);
    EXPECT_EQ(r.exit_code, 2) << file;
    EXPECT_NE(r.err.find(dir + "/" + file + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(rule), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(shc::test::Run(kShc + " campaign hash").exit_code, 2) << "the database argument is required";
}

TEST(CampaignStoreCliTest, MergeShardsAndRefuseMismatchesAndDuplicates) {
  const std::string dir = shc::test::FreshDirectory("cli_merge");
  const std::vector<FlightRecord> all = test::MakeRecords(30, {"shc", "oracle_fdd"});
  test::WriteDatabase(dir + "/single.sqlite", all, 30);
  std::string shards;
  for (int i = 0; i < 3; ++i) {
    const std::string path = dir + "/s" + std::to_string(i) + ".sqlite";
    test::WriteDatabase(path, Shard(all, i), 4);
    shards += " " + path;
  }
  const shc::test::CommandResult merged = shc::test::Run(kShc + " campaign merge" + shards + " -o " + dir + "/all.sqlite");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const std::string single = ContentHash(dir + "/single.sqlite").value();
  EXPECT_EQ(merged.out, single + "\n");
  EXPECT_EQ(shc::test::Run(kShc + " campaign hash " + dir + "/all.sqlite").out, single + "\n");

  // Mismatched campaign: another model.
  CampaignInfo other = test::TestCampaign();
  other.model_hash = "9999999999999999";
  test::WriteDatabase(dir + "/other.sqlite", {test::MakeRecord(100)}, 1, other);
  shc::test::CommandResult r = shc::test::Run(kShc + " campaign merge " + dir + "/s0.sqlite " + dir +
                                              "/other.sqlite -o " + dir + "/bad.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir + "/other.sqlite: campaign.model_hash: differs from " + dir + "/s0.sqlite"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/bad.sqlite"));

  // Duplicates: a shard given with the single database that contains it.
  r = shc::test::Run(kShc + " campaign merge " + dir + "/single.sqlite " + dir + "/s1.sqlite -o " + dir + "/bad.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir + "/s1.sqlite: flight: flight 1 (oracle_fdd) is also in " + dir + "/single.sqlite"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more duplicate flights"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/bad.sqlite"));

  // Existing output, missing input, missing -o.
  r = shc::test::Run(kShc + " campaign merge" + shards + " -o " + dir + "/all.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir + "/all.sqlite: -o: already exists"), std::string::npos) << r.err;
  r = shc::test::Run(kShc + " campaign merge " + dir + "/nope.sqlite -o " + dir + "/bad.sqlite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir + "/nope.sqlite: no such file"), std::string::npos) << r.err;
  EXPECT_EQ(shc::test::Run(kShc + " campaign merge" + shards).exit_code, 2);
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find("bad.sqlite"), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace shc::campaign
