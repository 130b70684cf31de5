#pragma once
/// @file
/// `shc fly --plot out.svg`: one SVG (gnuplot, `set terminal svg`) with the chapter's figures for
/// one flight — FDD (Figs. 7–9: WSSR with the threshold, the four isolation residuals, λ̂) and the
/// path (Figs. 11–14: the trajectory projected on the x–y, x–z and y–z planes with the reference
/// sequence, the path nodes, the sphere obstacles and — in lmi mode — the reachable set of every
/// planned reference, before and after reconfiguration, projected on each plane). Needs gnuplot on PATH (scripts/setup installs
/// gnuplot-nox). Written atomically; an error names the file.

#include <string>

#include "engine/shc/flight.h"

namespace shc::cli {

/// Renders `result.trace` (non-empty) for `scene`; WSSR threshold `threshold` drawn as a line.
/// @throws InputError if gnuplot fails or the output cannot be written.
void WriteFlightPlot(const FlightResult& result, const Scene& scene, double threshold, const std::string& path);

}  // namespace shc::cli
