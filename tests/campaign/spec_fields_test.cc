// The campaign spec is described once (engine/campaign/spec_fields.h): its key list agrees with
// schemas/campaign.schema.json (every key described, no described key that does not exist), the
// reference table of docs/campaign-format.md is the one generated from it, and every shipped spec
// opens with the two-line header that points there.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/campaign/spec.h"

namespace shc::campaign {
namespace {

using Json = nlohmann::json;

std::string ReadFile(const std::string& relative) {
  std::ifstream in(std::string(SHC_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Dotted keys of the schema's objects: "fault" for the table, "fault.lambda" for its key.
void SchemaKeys(const Json& node, const std::string& prefix, std::set<std::string>* out) {
  if (!node.contains("properties")) return;
  for (const auto& [key, value] : node.at("properties").items()) {
    out->insert(prefix + key);
    if (value.value("type", "") == "object") SchemaKeys(value, prefix + key + ".", out);
  }
}

// The same from the field list; a family (plant.<section>.<parameter>) stands for its members,
// and their sections ("plant.body", "plant.scale") are objects of the schema.
std::set<std::string> FieldListKeys() {
  std::set<std::string> out;
  for (const SpecKey& k : CampaignSpecKeys()) {
    if (k.members.empty()) {
      out.insert(k.key);
      continue;
    }
    for (const std::string& m : k.members) {
      out.insert(m);
      for (std::size_t dot = m.find('.'); dot != std::string::npos; dot = m.find('.', dot + 1)) {
        out.insert(m.substr(0, dot));
      }
    }
  }
  return out;
}

std::string Difference(const std::set<std::string>& a, const std::set<std::string>& b) {
  std::string out;
  for (const std::string& k : a) {
    if (b.count(k) == 0) out += " " + k;
  }
  return out;
}

TEST(SpecFieldsTest, TheSchemaDescribesExactlyTheKeysOfTheFieldList) {
  std::set<std::string> schema;
  SchemaKeys(Json::parse(ReadFile("schemas/campaign.schema.json")), "", &schema);
  const std::set<std::string> fields = FieldListKeys();
  ASSERT_GT(fields.size(), 50u);
  EXPECT_EQ(Difference(fields, schema), "") << "keys of spec_fields.h that the schema does not describe";
  EXPECT_EQ(Difference(schema, fields), "") << "keys of the schema that spec_fields.h does not read";
}

// The resolved JSON (what the spec hash covers) has a value for every key of the list: tables as
// objects, keys as their members ([plant] holds the dispersed parameters, not the family).
TEST(SpecFieldsTest, TheResolvedSpecHasEveryKeyOfTheFieldList) {
  // robustness.toml has a world; [safety] and [obstacles] are resolved only when set, so set them.
  const std::string campaigns = std::string(SHC_SOURCE_DIR) + "/campaigns";
  const Result<CampaignSpec> spec = ParseCampaignSpec(
      ReadFile("campaigns/robustness.toml") +
          "\n[safety]\ngoal_tolerance_m = 1.0\ndeadline_s = 20.0\ncorridor_half_width_m = 5.0\n"
          "max_attitude_rad = 0.5\nmin_rotor_speed_fraction = 0.7\nsaturation_window_s = 1.0\n"
          "recovery_tolerance_m = 1.0\nhold_time_s = 1.0\n"
          "[obstacles]\ncenter_offset_m = 0.5\nradius_scale = 2.0\n",
      "robustness+safety.toml", campaigns);
  ASSERT_TRUE(spec.ok()) << FormatDiagnostics(spec.errors());
  ASSERT_TRUE(spec.value().has_world);
  const Json resolved = Json::parse(ResolvedSpecJson(spec.value()));
  std::set<std::string> json_keys;
  for (const auto& [table, members] : resolved.items()) {
    json_keys.insert(table);
    if (table == "plant") continue;
    for (const auto& [key, value] : members.items()) json_keys.insert(table + "." + key);
  }
  std::set<std::string> list_keys;
  for (const SpecKey& k : CampaignSpecKeys()) {
    // [arms] is resolved only when it defines an arm (a spec of shipped arms keeps its hash).
    // [stopping] and [search] say how a campaign is flown, not what a flight is: not resolved.
    if (k.members.empty() && k.key != "arms" && k.resolved) list_keys.insert(k.key);
  }
  EXPECT_EQ(Difference(list_keys, json_keys), "") << "keys the resolved spec leaves out";
  EXPECT_EQ(Difference(json_keys, list_keys), "") << "resolved values no key of the list names";
}

// The exception above: a spec that defines arms resolves [arms] with exactly its definitions, so
// they are in the spec hash; a spec of shipped arms has no [arms] (its hash is the one it had).
TEST(SpecFieldsTest, TheArmsTableIsResolvedExactlyWhenTheSpecDefinesArms) {
  const Result<CampaignSpec> user = LoadCampaignSpec(std::string(SHC_SOURCE_DIR) + "/campaigns/fdd-compare.toml");
  ASSERT_TRUE(user.ok()) << FormatDiagnostics(user.errors());
  const Json resolved = Json::parse(ResolvedSpecJson(user.value()));
  ASSERT_TRUE(resolved.contains("arms"));
  std::set<std::string> defined;
  for (const auto& [name, definition] : resolved.at("arms").items()) {
    defined.insert(name);
    for (const char* key : {"diagnosis", "reconfiguration", "planning"}) EXPECT_TRUE(definition.contains(key)) << name;
  }
  EXPECT_TRUE(defined.count("joint") == 1 && defined.count("oracle_late") == 1) << resolved.at("arms").dump();
  const Result<CampaignSpec> shipped = LoadCampaignSpec(std::string(SHC_SOURCE_DIR) + "/campaigns/demo.toml");
  ASSERT_TRUE(shipped.ok()) << FormatDiagnostics(shipped.errors());
  EXPECT_FALSE(Json::parse(ResolvedSpecJson(shipped.value())).contains("arms"));
}

TEST(SpecFieldsTest, TheFormatReferenceIsTheGeneratedTable) {
  const std::string doc = ReadFile("docs/campaign-format.md");
  const std::string begin = "<!-- keys: generated from engine/campaign/spec_fields.h -->\n";
  const std::string end = "<!-- keys: end -->";
  const std::size_t a = doc.find(begin);
  const std::size_t b = doc.find(end);
  ASSERT_NE(a, std::string::npos) << "docs/campaign-format.md has no '" << begin << "'";
  ASSERT_NE(b, std::string::npos);
  const std::string table = doc.substr(a + begin.size(), b - a - begin.size());
  EXPECT_EQ(table, CampaignSpecKeysMarkdown())
      << "docs/campaign-format.md's key table differs from the field list; the table to paste "
         "(also printed by `shc campaign keys`):\n"
      << CampaignSpecKeysMarkdown();
}

TEST(SpecFieldsTest, EveryKeyHasATypeAndADocLine) {
  for (const SpecKey& k : CampaignSpecKeys()) {
    EXPECT_FALSE(k.doc.empty()) << k.key;
    EXPECT_FALSE(k.type.empty()) << k.key;
  }
}

TEST(SpecFieldsTest, ShippedSpecsPointToTheFormatReference) {
  const std::string header = "# Campaign spec: the format, every key, its rule and default: docs/campaign-format.md.\n"
                             "# Check with `shc campaign check FILE`.\n";
  int specs = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SHC_SOURCE_DIR) + "/campaigns")) {
    if (e.path().extension() != ".toml") continue;
    ++specs;
    const std::string text = ReadFile("campaigns/" + e.path().filename().string());
    EXPECT_EQ(text.substr(0, header.size()), header) << e.path();
    EXPECT_EQ(text.find("[campaign]   name (required)"), std::string::npos)
        << e.path() << " still carries the copied key list";
  }
  EXPECT_GE(specs, 6);
}

}  // namespace
}  // namespace shc::campaign
