#pragma once
/// @file
/// The layout of the report shared by the Markdown and HTML renderers: sections (with the fixed
/// ids of SectionIds()), paragraphs, tables of formatted strings and plot specifications, all built
/// from the report JSON by one function, so both formats print the same strings. Number format:
/// proportions and their interval ends with 4 decimals, other values with 4 significant digits,
/// JSON null as "not measured".

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shc::report {

/// One line (or band) of a plot. `lower`/`upper` empty: no band / error bar.
struct PlotSeries {
  std::string title;
  std::vector<double> x, y, lower, upper;
};

/// What plots.h draws with gnuplot.
struct PlotSpec {
  enum class Kind { kLines, kErrorBars, kHeatmap };
  std::string id;  ///< unique in the document, [a-z0-9-]
  Kind kind = Kind::kLines;
  std::string title, x_label, y_label;
  bool log_x = false;
  bool unit_x = false;  ///< x range [0, 1]
  bool unit_y = false;  ///< y range [0, 1]
  std::vector<PlotSeries> series;
  // kErrorBars and kHeatmap: category labels of the x (and heatmap y) positions 0, 1, ...
  std::vector<std::string> x_categories, y_categories;
  // kHeatmap: value per [y][x] in [0, 1] (nullopt: no data) and the text written in the cell.
  std::vector<std::vector<std::optional<double>>> cells;
  std::vector<std::vector<std::string>> cell_text;
};

struct Table {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct Block {
  enum class Kind { kText, kTable, kPlot };
  Kind kind = Kind::kText;
  std::string text;  ///< kText
  Table table;       ///< kTable
  PlotSpec plot;     ///< kPlot
};

struct Section {
  std::string id;
  std::string title;
  std::vector<Block> blocks;
};

/// The whole document: title line, then the sections of SectionIds() in order.
struct Layout {
  std::string title;
  std::vector<Section> sections;
};

/// Builds the layout from a report document (report.h), including its `gates` member if set: one
/// function per section, listed in order in format.cc's kSections. The document is read with
/// .at(), so a key the report does not have throws std::out_of_range (a bug, not bad input).
Layout LayoutReport(const nlohmann::json& report);

/// Section ids of the HTML (element ids) and Markdown (anchors), in document order.
std::vector<std::string> SectionIds();

/// "0.9500" for a number with 4 decimals; "not measured" for null.
std::string FormatProbability(const nlohmann::json& value);
/// "[0.9351, 0.9616]" or "not measured".
std::string FormatInterval(const nlohmann::json& interval);
/// 4 significant digits ("1.235", "0.0001235", "1.235e+04"); "not measured" for null.
std::string FormatValue(const nlohmann::json& value);
/// "k/n".
std::string FormatCount(const nlohmann::json& proportion);

}  // namespace shc::report
