// Markdown and JSON rendering, and the format dispatch.

#include <string>

#include "analysis/report/format.h"
#include "analysis/report/render.h"

namespace shc::report {
namespace {

// Pipes and newlines would break a Markdown table cell.
std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

std::string RenderJson(const nlohmann::json& report) { return report.dump(2) + "\n"; }

std::string RenderMarkdown(const nlohmann::json& report) {
  const Layout layout = LayoutReport(report);
  std::string md = "# " + layout.title + "\n\n";
  for (const Section& s : layout.sections) {
    md += "<a id=\"" + s.id + "\"></a>\n\n## " + s.title + "\n\n";
    for (const Block& b : s.blocks) {
      switch (b.kind) {
        case Block::Kind::kText:
          md += b.text + "\n\n";
          break;
        case Block::Kind::kTable: {
          if (!b.table.caption.empty()) md += "**" + Cell(b.table.caption) + "**\n\n";
          md += "|";
          for (const std::string& h : b.table.header) md += " " + Cell(h) + " |";
          md += "\n|";
          for (std::size_t i = 0; i < b.table.header.size(); ++i) md += "---|";
          md += "\n";
          for (const auto& row : b.table.rows) {
            md += "|";
            for (const std::string& c : row) md += " " + Cell(c) + " |";
            md += "\n";
          }
          md += "\n";
          break;
        }
        case Block::Kind::kPlot:
          md += "*Plot: " + b.plot.title + " (in the HTML report).*\n\n";
          break;
      }
    }
  }
  return md;
}

std::string Render(const nlohmann::json& report, Format format) {
  switch (format) {
    case Format::kHtml:
      return RenderHtml(report);
    case Format::kMarkdown:
      return RenderMarkdown(report);
    case Format::kJson:
      return RenderJson(report);
  }
  return RenderJson(report);
}

}  // namespace shc::report
