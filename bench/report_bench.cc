// Benchmark of `shc report` on a synthetic database (issue 6: a 10 000-flight report in <= 10 s).
//
//   shc_report_bench [FLIGHTS=10000] [ARMS=shc,no_ftc] [DB_PATH]
//
// Builds a results database of FLIGHTS synthetic flights per arm by plain SQL inserts of plausible
// rows (tests/support/results_db.h: 20 % fault-free, uniform actuator, onset, λ; the schema is
// schemas/results.sql), then times the report stages: reading the views, the statistics, and
// rendering JSON, Markdown and HTML (gnuplot included). Wall-clock times, one run each; a
// benchmark, not a test. If DB_PATH is given the database is kept there (for timing the CLI).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/report/database.h"
#include "analysis/report/render.h"
#include "analysis/report/report.h"
#include "tests/support/results_db.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace shc;
  const int flights = argc > 1 ? std::atoi(argv[1]) : 10000;
  std::vector<std::string> arms;
  {
    std::stringstream ss(argc > 2 ? argv[2] : "shc,no_ftc");
    for (std::string arm; std::getline(ss, arm, ',');) arms.push_back(arm);
  }
  const bool keep = argc > 3;
  const std::string path =
      keep ? std::string(argv[3])
           : (std::filesystem::temp_directory_path() / ("shc_report_bench_" + std::to_string(::getpid()) + ".sqlite")).string();
  std::filesystem::remove(path);

  auto t = std::chrono::steady_clock::now();
  {
    test::TestDatabase db(path, SHC_SOURCE_DIR, arms, flights);
    for (const std::string& arm : arms) {
      for (int i = 0; i < flights; ++i) db.Add(test::SyntheticFlight(i, arm));
    }
  }
  const double generate_s = Seconds(t);

  t = std::chrono::steady_clock::now();
  const Result<report::DatabaseContents> contents = report::ReadDatabase(path);
  const double read_s = Seconds(t);
  if (!contents.ok()) {
    std::fprintf(stderr, "%s", FormatDiagnostics(contents.errors()).c_str());
    return 1;
  }
  t = std::chrono::steady_clock::now();
  const nlohmann::json document = report::ComputeReport(contents.value());
  const double compute_s = Seconds(t);

  double render_s[3] = {0, 0, 0};
  std::size_t bytes[3] = {0, 0, 0};
  const report::Format formats[3] = {report::Format::kJson, report::Format::kMarkdown, report::Format::kHtml};
  for (int f = 0; f < 3; ++f) {
    t = std::chrono::steady_clock::now();
    bytes[f] = report::Render(document, formats[f]).size();
    render_s[f] = Seconds(t);
  }
  std::printf("flights per arm      %d\narms                 %zu\nrows                 %zu\n", flights, arms.size(),
              contents.value().flights.size());
  std::printf("generate database    %.3f s (not part of the report)\n", generate_s);
  std::printf("read views           %.3f s\n", read_s);
  std::printf("compute statistics   %.3f s\n", compute_s);
  std::printf("render json          %.3f s (%zu bytes)\n", render_s[0], bytes[0]);
  std::printf("render md            %.3f s (%zu bytes)\n", render_s[1], bytes[1]);
  std::printf("render html          %.3f s (%zu bytes, gnuplot included)\n", render_s[2], bytes[2]);
  std::printf("report total (html)  %.3f s\n", read_s + compute_s + render_s[2]);
  if (!keep) std::filesystem::remove(path);
  return 0;
}
