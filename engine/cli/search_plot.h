#pragma once
// The boundary plot of `shc campaign search --plot FILE` (docs/adaptive.md §2): λ*(onset) per
// actuator (one panel each) and arm (one curve each), the k-seed band as error bars, over λ × onset
// [s] (the recoverability map's axes), drawn by gnuplot as SVG. Worst-case results plot nothing.

#include <string>

#include <nlohmann/json.hpp>

namespace shc::cli {

/// Draws `result` (the JSON of campaign search, mode boundary) into `path` (written atomically).
/// @throws InputError naming --plot if gnuplot fails.
void WriteBoundaryPlot(const nlohmann::json& result, const std::string& path);

}  // namespace shc::cli
