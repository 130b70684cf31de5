// Every shipped campaign spec validates against schemas/campaign.schema.json, checked by a small
// validator for exactly the JSON Schema 2020-12 keywords that schema uses (it fails on any other
// keyword, so it cannot silently ignore a rule). It also loads with the strict spec reader.

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "engine/campaign/spec.h"

namespace shc::campaign {
namespace {

using Json = nlohmann::json;

Json ToJson(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    Json j = Json::object();
    for (const auto& [k, v] : *t) j[std::string(k.str())] = ToJson(v);
    return j;
  }
  if (const auto* a = n.as_array()) {
    Json j = Json::array();
    for (const toml::node& e : *a) j.push_back(ToJson(e));
    return j;
  }
  if (const auto* s = n.as_string()) return s->get();
  if (const auto* i = n.as_integer()) return i->get();
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* b = n.as_boolean()) return b->get();
  return nullptr;
}

class SubsetValidator {
 public:
  explicit SubsetValidator(Json root) : root_(std::move(root)) {}

  // Errors of `value` against `schema` at `where`; empty when valid.
  std::vector<std::string> Validate(const Json& value, const Json& schema, const std::string& where) const {
    std::vector<std::string> errors;
    for (const auto& [keyword, arg] : schema.items()) {
      if (kIgnored.count(keyword) != 0) continue;
      if (kImplemented.count(keyword) == 0) {
        errors.push_back(where + ": schema keyword '" + keyword + "' is not implemented by the test validator");
      }
    }
    auto fail = [&](const std::string& what) { errors.push_back(where + ": " + what); };
    if (schema.contains("$ref")) {
      const std::string ref = schema["$ref"];
      const std::string prefix = "#/$defs/";
      if (ref.rfind(prefix, 0) != 0) {
        fail("unsupported $ref " + ref);
      } else {
        Append(&errors, Validate(value, root_["$defs"][ref.substr(prefix.size())], where));
      }
    }
    if (schema.contains("anyOf")) {
      bool any = false;
      for (const Json& option : schema["anyOf"]) any = any || Validate(value, option, where).empty();
      if (!any) fail("matches none of anyOf");
    }
    if (schema.contains("type") && !HasType(value, schema["type"])) fail("wrong type " + value.dump());
    if (schema.contains("enum")) {
      bool found = false;
      for (const Json& e : schema["enum"]) found = found || e == value;
      if (!found) fail("not in enum: " + value.dump());
    }
    if (schema.contains("const") && schema["const"] != value) fail("not the const " + schema["const"].dump());
    if (value.is_number()) {
      const double v = value.get<double>();
      if (schema.contains("minimum") && v < schema["minimum"].get<double>()) fail("below minimum");
      if (schema.contains("maximum") && v > schema["maximum"].get<double>()) fail("above maximum");
      if (schema.contains("exclusiveMinimum") && v <= schema["exclusiveMinimum"].get<double>()) fail("not above exclusiveMinimum");
    }
    if (value.is_string() && schema.contains("minLength") &&
        value.get<std::string>().size() < schema["minLength"].get<std::size_t>()) {
      fail("shorter than minLength");
    }
    if (value.is_array()) {
      if (schema.contains("minItems") && value.size() < schema["minItems"].get<std::size_t>()) fail("too few items");
      if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<std::size_t>()) fail("too many items");
      if (schema.value("uniqueItems", false)) {
        std::set<std::string> seen;
        for (const Json& e : value) {
          if (!seen.insert(e.dump()).second) fail("duplicate item " + e.dump());
        }
      }
      if (schema.contains("items")) {
        for (std::size_t i = 0; i < value.size(); ++i) {
          Append(&errors, Validate(value[i], schema["items"], where + "[" + std::to_string(i) + "]"));
        }
      }
    }
    if (value.is_object()) {
      if (schema.contains("required")) {
        for (const Json& key : schema["required"]) {
          if (!value.contains(key.get<std::string>())) fail("missing required " + key.get<std::string>());
        }
      }
      const Json properties = schema.value("properties", Json::object());
      for (const auto& [key, v] : value.items()) {
        if (properties.contains(key)) {
          Append(&errors, Validate(v, properties[key], where + "." + key));
        } else if (schema.contains("additionalProperties") && !schema["additionalProperties"].get<bool>()) {
          fail("additional property " + key);
        }
      }
    }
    return errors;
  }

 private:
  static void Append(std::vector<std::string>* out, const std::vector<std::string>& more) {
    out->insert(out->end(), more.begin(), more.end());
  }
  static bool HasType(const Json& v, const Json& type) {
    const std::string t = type;
    if (t == "object") return v.is_object();
    if (t == "array") return v.is_array();
    if (t == "string") return v.is_string();
    if (t == "integer") return v.is_number_integer();
    if (t == "number") return v.is_number();
    if (t == "boolean") return v.is_boolean();
    return false;
  }

  inline static const std::set<std::string> kIgnored = {"$schema", "$id", "title", "description", "default", "$defs"};
  inline static const std::set<std::string> kImplemented = {
      "$ref", "anyOf", "type", "enum", "const", "minimum", "maximum", "exclusiveMinimum", "minLength",
      "minItems", "maxItems", "uniqueItems", "items", "required", "properties", "additionalProperties"};
  Json root_;
};

Json LoadSchema() {
  return Json::parse(std::ifstream(std::string(SHC_SOURCE_DIR) + "/schemas/campaign.schema.json"));
}

std::vector<std::string> ShippedSpecs() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SHC_SOURCE_DIR) + "/campaigns")) {
    if (e.path().extension() == ".toml") out.push_back(e.path().string());
  }
  return out;
}

TEST(CampaignSchemaSubsetTest, EveryShippedSpecValidatesAgainstTheSchemaAndTheStrictReader) {
  const Json schema = LoadSchema();
  const SubsetValidator validator(schema);
  const std::vector<std::string> specs = ShippedSpecs();
  ASSERT_GE(specs.size(), 4u);
  for (const std::string& path : specs) {
    SCOPED_TRACE(path);
    const Json spec = ToJson(toml::parse_file(path));
    const std::vector<std::string> errors = validator.Validate(spec, schema, "$");
    EXPECT_TRUE(errors.empty()) << errors.front();
    const Result<CampaignSpec> loaded = LoadCampaignSpec(path);
    EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : FormatDiagnostics(loaded.errors()));
  }
}

TEST(CampaignSchemaSubsetTest, TheValidatorRejectsWhatTheSchemaForbids) {
  const Json schema = LoadSchema();
  const SubsetValidator validator(schema);
  const Json good = ToJson(toml::parse_file(std::string(SHC_SOURCE_DIR) + "/campaigns/demo.toml"));
  ASSERT_TRUE(validator.Validate(good, schema, "$").empty());
  std::vector<Json> bad(6, good);
  bad[0]["campaign"]["colour"] = "red";
  bad[1]["campaign"]["design"] = "grid";
  bad[2]["campaign"]["arms"] = Json::array();
  bad[3]["fault"]["lambda"] = {{"dist", "beta"}};
  bad[4]["campaign"].erase("seed");
  bad[5]["fault"]["fault_free_share"] = 1.5;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_FALSE(validator.Validate(bad[i], schema, "$").empty()) << i;
  }
}

}  // namespace
}  // namespace shc::campaign
