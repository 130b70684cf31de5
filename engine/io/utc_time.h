#pragma once
/// @file
/// Wall-clock time stamps written into files, as ISO 8601 UTC ("2026-12-19T04:40:12Z"): the
/// writer lock's record and the campaign row's created_at. Never for numerical code, which
/// reads no clock.

#include <string>

namespace shc::io {

/// The current time, to the second, ISO 8601 UTC.
std::string UtcNow();

}  // namespace shc::io
