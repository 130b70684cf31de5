#pragma once
/// @file
/// Renders a report document (report.h) as JSON, Markdown or one self-contained HTML file (inline
/// CSS and inline SVG plots from gnuplot; no scripts, no external resources, opens offline). The
/// three formats print the strings of one Layout (format.h), so their numbers agree.

#include <string>

#include <nlohmann/json.hpp>

namespace shc::report {

enum class Format { kHtml, kMarkdown, kJson };

/// Pretty-printed JSON (2-space indent), newline-terminated; described by schemas/report.schema.json.
std::string RenderJson(const nlohmann::json& report);

/// GitHub-flavoured Markdown with the sections of SectionIds() as anchored headings; no plots
/// (they are in the HTML).
std::string RenderMarkdown(const nlohmann::json& report);

/// The HTML document. Runs gnuplot once for all plots (plots.h).
/// @throws std::runtime_error if gnuplot is missing or fails (nothing is written by the caller).
std::string RenderHtml(const nlohmann::json& report);

/// Dispatches on `format`.
std::string Render(const nlohmann::json& report, Format format);

}  // namespace shc::report
