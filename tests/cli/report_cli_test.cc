// End-to-end tests of `shc report`: formats, exit codes (0, 2, 3), atomic output, agreement of
// Markdown and HTML with the JSON, and the HTML rendered by headless Chromium.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analysis/report/format.h"
#include "tests/support/results_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

using nlohmann::json;
using test::ReadAll;


const std::string kShc = SHC_CLI;

class ReportCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(test::FreshDirectory("report_cli"));
    db_ = new std::string(*dir_ + "/campaign.sqlite");
    test::TestDatabase db(*db_, SHC_SOURCE_DIR, {"shc", "no_ftc"}, 400);
    for (const char* arm : {"shc", "no_ftc"}) {
      for (int i = 0; i < 400; ++i) db.Add(test::SyntheticFlight(i, arm));
    }
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete db_;
  }
  static std::string Path(const std::string& name) { return *dir_ + "/" + name; }
  // Writes `source` to the file `name` of the test directory and runs it with python3 on `args`.
  static test::CommandResult RunPython(const std::string& name, const std::string& source, const std::string& args) {
    test::WriteFile(Path(name), source);
    return test::Run("python3 " + Path(name) + " " + args);
  }
  static std::string* dir_;
  static std::string* db_;
};
std::string* ReportCli::dir_ = nullptr;
std::string* ReportCli::db_ = nullptr;

std::string F4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}
std::string Interval(const json& i) { return i.is_null() ? "not measured" : "[" + F4(i[0]) + ", " + F4(i[1]) + "]"; }

TEST_F(ReportCli, WritesEachFormat) {
  for (const char* format : {"html", "md", "json"}) {
    const std::string out = Path(std::string("r.") + format);
    const auto r = test::Run(kShc + " report " + *db_ + " -o " + out + " --format " + format);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(out)) << format;
  }
  const json j = json::parse(ReadAll(Path("r.json")));
  EXPECT_EQ(j["report_version"], 1);
  EXPECT_EQ(j["campaigns"][0]["arms"].size(), 2u);
  EXPECT_TRUE(j["gates"].is_null());
  // No temporary file is left beside the outputs.
  for (const auto& e : std::filesystem::directory_iterator(*dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

// Every proportion row printed by Markdown and HTML carries the JSON's k/n, p and both intervals.
TEST_F(ReportCli, MarkdownAndHtmlAgreeWithJson) {
  ASSERT_EQ(test::Run(kShc + " report " + *db_ + " -o " + Path("a.json") + " --format json").exit_code, 0);
  ASSERT_EQ(test::Run(kShc + " report " + *db_ + " -o " + Path("a.md") + " --format md").exit_code, 0);
  ASSERT_EQ(test::Run(kShc + " report " + *db_ + " -o " + Path("a.html")).exit_code, 0);
  const json j = json::parse(ReadAll(Path("a.json")));
  const std::string md = ReadAll(Path("a.md"));
  const std::string html = ReadAll(Path("a.html"));
  int checked = 0;
  for (const json& a : j["campaigns"][0]["arms"]) {
    const std::string arm = a["name"];
    std::vector<std::pair<std::string, json>> rows = {
        {"P(detect)", a["p_detect"]},           {"P(missed)", a["p_missed"]},
        {"P(false alarm)", a["p_false_alarm"]}, {"P(correct isolation)", a["p_isolation"]},
        {"P(safe | detected)", a["p_safe_given_detected"]}, {"P(safe | missed)", a["p_safe_given_missed"]}};
    for (const auto& [name, p] : a["outcomes"].items()) rows.emplace_back(name, p);
    for (const auto& [label, p] : rows) {
      const std::string count = p["k"].dump() + "/" + p["n"].dump();
      const std::string pv = p["p"].is_null() ? "not measured" : F4(p["p"]);
      std::string md_label = arm + ": " + label;  // Markdown escapes a pipe inside a cell
      for (std::size_t i = md_label.find('|'); i != std::string::npos; i = md_label.find('|', i + 2)) md_label.insert(i, "\\");
      const std::string md_row = "| " + md_label + " | " + count + " | " + pv + " | " +
                                 Interval(p["wilson_95"]) + " | " + Interval(p["clopper_pearson_95"]) + " |";
      std::string html_label = arm + ": " + label;
      const std::string html_row = "<td>" + html_label + "</td><td>" + count + "</td><td>" + pv + "</td><td>" +
                                   Interval(p["wilson_95"]) + "</td><td>" + Interval(p["clopper_pearson_95"]) + "</td>";
      EXPECT_NE(md.find(md_row), std::string::npos) << md_row;
      EXPECT_NE(html.find(html_row), std::string::npos) << html_row;
      ++checked;
    }
  }
  EXPECT_GE(checked, 26);
}

TEST_F(ReportCli, UnknownSchemaVersionIsRefusedWithExit2) {
  const std::string db = Path("v9.sqlite");
  std::filesystem::copy_file(*db_, db, std::filesystem::copy_options::overwrite_existing);
  ASSERT_EQ(test::Run("sqlite3 " + db + " 'PRAGMA user_version = 9'").exit_code, 0);
  const std::string out = Path("v9.html");
  const auto r = test::Run(kShc + " report " + db + " -o " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(db), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("schema version 9"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(ReportCli, BadInputsExit2AndWriteNothing) {
  const std::string out = Path("bad.html");
  EXPECT_EQ(test::Run(kShc + " report " + Path("missing.sqlite") + " -o " + out).exit_code, 2);
  EXPECT_EQ(test::Run(kShc + " report " + *db_ + " -o " + out + " --format pdf").exit_code, 2);
  std::ofstream(Path("bad.toml")) << "gates = [\n  \"lower95(p_detect) >= 0.99\",\n  \"lower95(p_detekt) >= 0.99\",\n]\n";
  const auto r = test::Run(kShc + " report " + *db_ + " -o " + out + " --require " + Path("bad.toml"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(Path("bad.toml") + ":3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown metric"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(ReportCli, FailingGateExits3PassingExits0) {
  std::ofstream(Path("pass.toml")) << "gates = [\n  \"n(p_detect) >= 100\",\n  \"upper95(p_false_alarm) <= 0.2\",\n"
                                      "  \"p(outcome.reached_goal, arm=shc) >= 0.3\",\n]\n";
  const auto pass = test::Run(kShc + " report " + *db_ + " -o " + Path("pass.json") + " --format json --require " + Path("pass.toml"));
  EXPECT_EQ(pass.exit_code, 0) << pass.err;
  EXPECT_TRUE(json::parse(ReadAll(Path("pass.json")))["gates"]["passed"].get<bool>());

  std::ofstream(Path("fail.toml")) << "gates = [\n  \"n(p_detect) >= 100\",\n  \"lower95(p_detect) >= 0.999\",\n]\n";
  const auto fail = test::Run(kShc + " report " + *db_ + " -o " + Path("fail.html") + " --require " + Path("fail.toml"));
  EXPECT_EQ(fail.exit_code, 3) << fail.err;
  EXPECT_NE(fail.err.find(Path("fail.toml") + ":3: lower95(p_detect) >= 0.999"), std::string::npos) << fail.err;
  EXPECT_EQ(fail.err.find("n(p_detect) >= 100  ["), std::string::npos) << "a passing gate is not listed";
  // The report is still written, with the gate results in it.
  EXPECT_NE(ReadAll(Path("fail.html")).find("FAIL"), std::string::npos);
}

// A report of shard databases merged by `shc campaign merge` equals the report of one database
// holding the same flights.
TEST_F(ReportCli, MergedShardsReportLikeOneDatabase) {
  const test::CommandResult help = test::Run(kShc + " campaign merge --help");
  ASSERT_EQ(help.exit_code, 0) << "shc campaign merge is missing or broken: " << help.err;
  const std::string a = Path("shard_a.sqlite"), b = Path("shard_b.sqlite"), merged = Path("merged.sqlite");
  std::filesystem::remove(merged);
  {
    test::TestDatabase da(a, SHC_SOURCE_DIR, {"shc", "no_ftc"}, 400);
    test::TestDatabase db(b, SHC_SOURCE_DIR, {"shc", "no_ftc"}, 400);
    for (const char* arm : {"shc", "no_ftc"}) {
      for (int i = 0; i < 400; ++i) (i % 2 == 0 ? da : db).Add(test::SyntheticFlight(i, arm));
    }
  }
  const auto m = test::Run(kShc + " campaign merge " + a + " " + b + " -o " + merged);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  ASSERT_EQ(test::Run(kShc + " report " + merged + " -o " + Path("merged.json") + " --format json").exit_code, 0);
  ASSERT_EQ(test::Run(kShc + " report " + *db_ + " -o " + Path("whole.json") + " --format json").exit_code, 0);
  json jm = json::parse(ReadAll(Path("merged.json")));
  json jw = json::parse(ReadAll(Path("whole.json")));
  // SQLite sums the view's pre-onset exposure in storage order, which merging changes: compare it
  // to 1e-12 relative (rounding of a sum of 400 terms), everything else exactly.
  constexpr double kSumOrderTolerance = 1e-12;
  for (std::size_t i = 0; i < jw["campaigns"][0]["arms"].size(); ++i) {
    json& am = jm["campaigns"][0]["arms"][i];
    json& aw = jw["campaigns"][0]["arms"][i];
    const json rm = am["pre_onset_alarms_all_flights"]["rate"], rw = aw["pre_onset_alarms_all_flights"]["rate"];
    EXPECT_EQ(rm["count"], rw["count"]);
    EXPECT_NEAR(rm["exposure_h"].get<double>(), rw["exposure_h"].get<double>(),
                kSumOrderTolerance * rw["exposure_h"].get<double>());
    am["pre_onset_alarms_all_flights"].erase("rate");
    aw["pre_onset_alarms_all_flights"].erase("rate");
  }
  EXPECT_EQ(jm["campaigns"][0]["arms"], jw["campaigns"][0]["arms"]);
  EXPECT_EQ(jm["campaigns"][0]["paired"], jw["campaigns"][0]["paired"]);
  EXPECT_EQ(jm["campaigns"][0]["stored_flights"].get<int>(), 400);
}

// The JSON validates against schemas/report.schema.json (with and without gates). Needs Python's
// jsonschema module, which scripts/setup installs (python3-jsonschema): without it the test fails.
TEST_F(ReportCli, JsonValidatesAgainstTheSchema) {
  ASSERT_EQ(test::Run("python3 -c 'import jsonschema'").exit_code, 0)
      << "python3 jsonschema is missing: run scripts/setup (it installs python3-jsonschema)";
  std::ofstream(Path("schema_gates.toml")) << "gates = [\"lower95(p_detect) >= 0.5\", \"p95(detection_delay_s) <= 100\"]\n";
  ASSERT_EQ(test::Run(kShc + " report " + *db_ + " -o " + Path("s1.json") + " --format json").exit_code, 0);
  ASSERT_NE(test::Run(kShc + " report " + *db_ + " -o " + Path("s2.json") + " --format json --require " +
                Path("schema_gates.toml")).exit_code, 2);
  const auto r = RunPython("validate.py",
                           "import json, sys, jsonschema\n"
                           "schema = json.load(open(sys.argv[1]))\n"
                           "jsonschema.Draft202012Validator.check_schema(schema)\n"
                           "for f in sys.argv[2:]: jsonschema.validate(json.load(open(f)), schema, cls=jsonschema.Draft202012Validator)\n",
                           std::string(SHC_SOURCE_DIR) + "/schemas/report.schema.json " + Path("s1.json") + " " +
                               Path("s2.json"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// The HTML renders in headless Chromium; every section is present, every inline SVG parses as
// XML, and nothing refers to an external resource. Chromium is installed by scripts/setup: its
// absence fails the test.
TEST_F(ReportCli, HtmlRendersInHeadlessChromium) {
  const std::string html_path = Path("chromium.html");
  ASSERT_EQ(test::Run(kShc + " report " + *db_ + " -o " + html_path).exit_code, 0);
  const std::string html = ReadAll(html_path);

  for (const std::string& id : report::SectionIds()) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\">"), std::string::npos) << id;
  }
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  const std::regex href(R"(href=\"([^\"]*)\")");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), href); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ((*it)[1].str().rfind("#", 0), 0u) << "external reference " << (*it)[1];
  }

  // Each inline <svg> is well-formed XML (Python's standard-library parser).
  std::size_t svgs = 0;
  for (std::size_t i = html.find("<svg"); i != std::string::npos; i = html.find("<svg", i + 1)) ++svgs;
  ASSERT_GE(svgs, 5u);
  const auto parsed = RunPython("check_svg.py",
                                "import re, sys, xml.etree.ElementTree as ET\n"
                                "html = open(sys.argv[1], encoding='utf-8').read()\n"
                                "svgs = re.findall(r'<svg.*?</svg>', html, re.S)\n"
                                "for s in svgs: ET.fromstring(s)\n"
                                "print(len(svgs))\n",
                                html_path);
  ASSERT_EQ(parsed.exit_code, 0) << parsed.err;
  EXPECT_EQ(std::stoul(parsed.out), svgs);

  const auto which = test::Run("command -v chromium");
  ASSERT_EQ(which.exit_code, 0) << "chromium is not installed (scripts/setup installs it)";
  const std::string png = Path("report.png");
  const std::string profile = Path("chromium-profile");
  const auto shot = test::Run("timeout 180 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                        "--disable-background-networking --disable-component-update --disable-sync "
                        "--disable-dev-shm-usage --user-data-dir=" + profile +
                        " --screenshot=" + png + " --window-size=1200,4000 file://" + html_path);
  ASSERT_TRUE(std::filesystem::exists(png)) << "exit " << shot.exit_code << "\n" << shot.err;
  const std::string bytes = ReadAll(png);
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(bytes[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(bytes[at + 3]));
  };
  EXPECT_EQ(be32(16), 1200u);
  EXPECT_EQ(be32(20), 4000u);
  // Non-trivial: many distinct scanlines (a blank page has one). Decoded with Python's zlib.
  const auto rows = RunPython("check_png.py",
                              "import sys, zlib, struct\n"
                              "d = open(sys.argv[1], 'rb').read()\n"
                              "i, idat, w = 8, b'', 0\n"
                              "while i < len(d):\n"
                              "  n, t = struct.unpack('>I4s', d[i:i+8])\n"
                              "  if t == b'IHDR': w, h, depth, color = struct.unpack('>IIBB', d[i+8:i+18])\n"
                              "  if t == b'IDAT': idat += d[i+8:i+8+n]\n"
                              "  i += 12 + n\n"
                              "raw = zlib.decompress(idat)\n"
                              "bpp = {2: 3, 6: 4, 0: 1, 4: 2}[color]\n"
                              "stride = 1 + w * bpp\n"
                              "rows = {raw[r*stride+1:(r+1)*stride] for r in range(len(raw)//stride)}\n"
                              "print(len(rows))\n",
                              png);
  ASSERT_EQ(rows.exit_code, 0) << rows.err;
  EXPECT_GT(std::stoul(rows.out), 200u) << "the screenshot looks blank";
}

}  // namespace
}  // namespace shc
