# Statistical report of a results database (docs/design.md §7): reads schemas/results.sql views,
# computes every rate with its intervals, renders HTML (gnuplot SVG), Markdown and JSON, and
# evaluates --require gates. Does file I/O and runs gnuplot as a subprocess: not a numerical module.
shc_add_library(report
  SOURCES database.cc report.cc format.cc markdown.cc html.cc plots.cc gates.cc survival.cc
  DEPS shc::stats shc::common SQLite::SQLite3 nlohmann_json::nlohmann_json
  PRIVATE_DEPS shc::io tomlplusplus::tomlplusplus SQLite::SQLite3)
