#pragma once
/// @file
/// The versioning rule of the results database (schemas/results.sql), shared by the store and the
/// report. `PRAGMA user_version` is the schema version. Every change to the schema raises it by one
/// and adds schemas/migrations/<k>_to_<k+1>.sql, the SQL that takes a version-k database to
/// version k + 1 (CONTRIBUTING.md, "Adding a record field"). A build reads only its own version:
/// an older database is refused with the commands that migrate a copy of it; a newer one is
/// refused with the advice to use a newer shc.

#include <cstdint>
#include <string>

namespace shc {

/// The schema version this build writes and reads; equals the `PRAGMA user_version` of
/// schemas/results.sql (tested).
inline constexpr int kResultsSchemaVersion = 2;

/// "" if `found` is `current`, else the rule the database at `path` breaks, with what to do.
/// `current` is a parameter only so that the migration message can be tested before a second
/// version exists; callers pass kResultsSchemaVersion.
std::string SchemaVersionProblem(std::int64_t found, const std::string& path,
                                 int current = kResultsSchemaVersion);

}  // namespace shc
