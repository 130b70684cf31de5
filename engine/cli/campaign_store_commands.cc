// shc campaign hash <db> | shc campaign merge <db>... -o <out> | shc campaign keys
// (`campaign run` and `campaign check` live in their own file and share the `campaign` subcommand.)

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/campaign/spec.h"
#include "engine/campaign/store.h"
#include "engine/cli/cli_common.h"

namespace shc::cli {
namespace {

struct HashOptions {
  std::string database;
};

struct MergeOptions {
  std::vector<std::string> inputs;
  std::string output;
};

void RunHash(const HashOptions& o) {
  Result<std::string> hash = campaign::ContentHash(o.database);
  if (!hash.ok()) throw InputError(hash.errors());
  std::printf("%s\n", hash.value().c_str());
}

void RunMerge(const MergeOptions& o) {
  CheckOutputsOrThrow({{"-o", o.output}}, o.inputs);
  Result<campaign::MergeSummary> merged = campaign::Merge(o.inputs, o.output);
  if (!merged.ok()) throw InputError(merged.errors());
  std::fprintf(stderr, "merged %d databases, %lld flights, into %s\n", merged.value().inputs,
               static_cast<long long>(merged.value().flights), o.output.c_str());
  std::printf("%s\n", merged.value().content_hash.c_str());
}

}  // namespace

void RegisterCampaignStoreCommands(CLI::App& app) {
  CLI::App* campaign = GetOrAddCampaignCommand(app);

  auto hash_options = std::make_shared<HashOptions>();
  CLI::App* hash = campaign->add_subcommand(
      "hash", "Print the content hash of a results database's flight rows (16 hex digits; ignores "
              "wall-clock columns, row order and batching)");
  hash->add_option("database", hash_options->database, "Results database (.sqlite)")->required();
  hash->callback([hash_options] { RunHash(*hash_options); });

  auto merge_options = std::make_shared<MergeOptions>();
  CLI::App* merge = campaign->add_subcommand(
      "merge", "Merge shard databases of one campaign into a new database; prints its content hash");
  merge->add_option("inputs", merge_options->inputs, "Shard databases (.sqlite)")->required();
  merge->add_option("-o,--output", merge_options->output, "New database to write (must not exist)")->required();
  merge->callback([merge_options] { RunMerge(*merge_options); });

  CLI::App* keys = campaign->add_subcommand(
      "keys", "Print every key of the campaign spec format with its type, rule, default and meaning "
              "(the table of docs/campaign-format.md, from the spec's field list)");
  keys->callback([] { std::fputs(campaign::CampaignSpecKeysMarkdown().c_str(), stdout); });
}

}  // namespace shc::cli
