// The self-contained HTML report.

#include <map>
#include <string>
#include <vector>

#include "analysis/report/format.h"
#include "analysis/report/plots.h"
#include "analysis/report/render.h"

namespace shc::report {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 2em auto; max-width: 1150px; color: #222; }
h1 { border-bottom: 2px solid #444; }
h2 { border-bottom: 1px solid #aaa; margin-top: 2em; }
nav a { margin-right: 0.8em; }
table { border-collapse: collapse; margin: 0.8em 0 1.4em 0; font-size: 0.85em; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #eee; }
figure { margin: 0.5em 0 1.5em 0; }
figure svg { max-width: 100%; height: auto; }
)";

}  // namespace

std::string RenderHtml(const nlohmann::json& report) {
  const Layout layout = LayoutReport(report);
  std::vector<PlotSpec> plots;
  for (const Section& s : layout.sections) {
    for (const Block& b : s.blocks) {
      if (b.kind == Block::Kind::kPlot) plots.push_back(b.plot);
    }
  }
  const std::map<std::string, std::string> svgs = RenderPlots(plots);

  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                     Escape(layout.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<h1>" + Escape(layout.title) + "</h1>\n<nav>";
  for (const Section& s : layout.sections) html += "<a href=\"#" + s.id + "\">" + Escape(s.title) + "</a> ";
  html += "</nav>\n";
  for (const Section& s : layout.sections) {
    html += "<section id=\"" + s.id + "\">\n<h2>" + Escape(s.title) + "</h2>\n";
    for (const Block& b : s.blocks) {
      switch (b.kind) {
        case Block::Kind::kText:
          html += "<p>" + Escape(b.text) + "</p>\n";
          break;
        case Block::Kind::kTable: {
          html += "<table>\n";
          if (!b.table.caption.empty()) html += "<caption>" + Escape(b.table.caption) + "</caption>\n";
          html += "<tr>";
          for (const std::string& h : b.table.header) html += "<th>" + Escape(h) + "</th>";
          html += "</tr>\n";
          for (const auto& row : b.table.rows) {
            html += "<tr>";
            for (const std::string& c : row) html += "<td>" + Escape(c) + "</td>";
            html += "</tr>\n";
          }
          html += "</table>\n";
          break;
        }
        case Block::Kind::kPlot:
          html += "<figure id=\"plot-" + b.plot.id + "\">\n" + svgs.at(b.plot.id) + "\n<figcaption>" +
                  Escape(b.plot.title) + "</figcaption>\n</figure>\n";
          break;
      }
    }
    html += "</section>\n";
  }
  html += "</body>\n</html>\n";
  return html;
}

}  // namespace shc::report
