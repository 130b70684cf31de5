// shc report <db> -o FILE [--format html|md|json] [--require gates.toml]

#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "analysis/report/gates.h"
#include "analysis/report/render.h"
#include "analysis/report/report.h"
#include "engine/cli/cli_common.h"

namespace shc::cli {
namespace {

struct ReportOptions {
  std::string database;
  std::string output;
  std::string format = "html";
  std::string require;
};

void RunReport(const ReportOptions& o) {
  static const std::map<std::string, report::Format> kFormats = {
      {"html", report::Format::kHtml}, {"md", report::Format::kMarkdown}, {"json", report::Format::kJson}};
  const auto format = kFormats.find(o.format);
  if (format == kFormats.end()) throw InputError("--format", "must be html, md or json (got '" + o.format + "')");

  CheckOutputsOrThrow({{"-o", o.output}}, {o.database, o.require});
  // Bad gate files are reported before any work (exit 2).
  std::vector<report::Gate> gates;
  if (!o.require.empty()) {
    Result<std::vector<report::Gate>> loaded = report::LoadGates(o.require);
    if (!loaded.ok()) throw InputError(loaded.errors());
    gates = loaded.value();
  }
  Result<nlohmann::json> built = report::BuildReport(o.database);
  if (!built.ok()) throw InputError(built.errors());
  nlohmann::json document = std::move(built).value();

  bool gates_passed = true;
  if (!gates.empty()) {
    Result<nlohmann::json> evaluated = report::EvaluateGates(gates, document, o.require);
    if (!evaluated.ok()) throw InputError(evaluated.errors());
    document["gates"] = evaluated.value();
    gates_passed = document["gates"]["passed"].get<bool>();
  }

  // Rendered completely in memory, then written atomically: nothing half-written on error.
  WriteOutput(o.output, report::Render(document, format->second));

  std::size_t arms = 0;
  for (const auto& c : document["campaigns"]) arms += c["arms"].size();
  std::fprintf(stderr, "report: wrote %s (%s, %zu campaign(s), %zu arm(s))\n", o.output.c_str(), o.format.c_str(),
               document["campaigns"].size(), arms);
  if (!gates.empty()) {
    std::string failed;
    int n_failed = 0;
    for (const auto& r : document["gates"]["results"]) {
      if (r["passed"].get<bool>()) continue;
      ++n_failed;
      const std::string value = r["value"].is_null() ? "not measured" : r["value"].dump();
      failed += "  " + r["location"].get<std::string>() + ": " + r["gate"].get<std::string>() + "  [arm " +
                r["arm"].get<std::string>() + ": value " + value + "]\n";
    }
    if (!gates_passed) {
      throw GateFailure("report: " + std::to_string(n_failed) + " of " +
                        std::to_string(document["gates"]["results"].size()) + " gate check(s) failed:\n" +
                        failed.substr(0, failed.empty() ? 0 : failed.size() - 1));
    }
    std::fprintf(stderr, "report: all %zu gate check(s) passed\n", document["gates"]["results"].size());
  }
}

}  // namespace

void RegisterReportCommands(CLI::App& app) {
  auto options = std::make_shared<ReportOptions>();
  CLI::App* sub = app.add_subcommand(
      "report", "Statistical report of a results database: HTML (inline SVG plots), Markdown or JSON");
  sub->add_option("database", options->database, "Results database (SQLite, schemas/results.sql)")
      ->required();
  sub->add_option("-o,--output", options->output, "Output file (written atomically)")->required();
  sub->add_option("--format", options->format, "html | md | json")->default_str("html");
  sub->add_option("--require", options->require,
                  "Gate file (TOML, docs/REPORT.md): exit 3 if a gate fails");
  sub->callback([options] { RunReport(*options); });
}

}  // namespace shc::cli
