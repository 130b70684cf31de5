#include "engine/common/schema_version.h"

namespace shc {

std::string SchemaVersionProblem(std::int64_t found, const std::string& path, int current) {
  const std::string have = std::to_string(found), want = std::to_string(current);
  if (found == current) return "";
  if (found > current) {
    return "schema version " + have + " is newer than this shc reads (" + want +
           "); use the shc that wrote it or a newer one";
  }
  if (found < 1) return "unknown schema version " + have + " (this shc reads version " + want + ")";
  // The original stays as it is: the migration runs on a copy.
  const std::string copy = path + ".v" + want;
  std::string steps = "cp '" + path + "' '" + copy + "'";
  for (std::int64_t k = found; k < current; ++k) {
    steps += " && sqlite3 '" + copy + "' < schemas/migrations/" + std::to_string(k) + "_to_" +
             std::to_string(k + 1) + ".sql";
  }
  return "schema version " + have + " is older than this shc reads (" + want +
         "); migrate a copy from the shc source tree with: " + steps + " (or use the shc that wrote it)";
}

}  // namespace shc
