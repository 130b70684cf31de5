#pragma once
/// @file
/// Draws PlotSpecs (format.h) with gnuplot (`set terminal svg`), run once as a subprocess on a
/// script and data files written to a fresh temporary directory that is removed afterwards.
/// Returns each plot as an inline-ready <svg> element: the XML prolog is dropped and every id
/// (and the references to it) is prefixed with the plot id, so many plots can share one HTML
/// document. No `mouse` option: the SVG has no script and no external reference.

#include <map>
#include <string>
#include <vector>

#include "analysis/report/format.h"

namespace shc::report {

/// Executable used for the plots (looked up on PATH).
inline constexpr const char* kGnuplot = "gnuplot";

/// plot id → <svg>…</svg>. @throws std::runtime_error naming the cause if gnuplot cannot be run,
/// fails, or does not write a plot.
std::map<std::string, std::string> RenderPlots(const std::vector<PlotSpec>& plots);

}  // namespace shc::report
