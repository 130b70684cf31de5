// Benchmark of `shc campaign merge` (issue 7, docs/SCALING.md): the cost of merging per-rank or
// per-job shard databases of a 10^5-flight campaign.
//
//   shc_merge_bench [FLIGHTS=100000] [SHARDS=8] [DIR=/tmp/shc_merge_bench]
//
// Writes SHARDS databases with SqliteStore (the campaign's own writer, batches of 256 rows,
// synchronous = FULL) holding plausible FlightRecords (arm shc; 20 % fault-free; a ~300-byte
// parameters_json; shard k holds flight_index % SHARDS == k, as --shard k+1/SHARDS would), then
// times Merge of all of them into one database and ContentHash of the result. Wall-clock, one run
// each; a benchmark, not a test. The files are kept in DIR (removed at the start).

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "engine/campaign/store.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

shc::FlightRecord Plausible(std::int64_t index, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  shc::FlightRecord r;
  r.flight_index = index;
  r.arm = "shc";
  r.seed = rng();
  const bool faulty = u(rng) > 0.2;
  char params[400];
  std::snprintf(params, sizeof params,
                "{\"applied\":{\"fault\":{\"actuator\":%d,\"bias\":%.17g,\"kind\":\"abrupt\",\"lambda\":%.17g,"
                "\"time_s\":%.17g},\"initial\":{\"position_offset_m\":%.17g},\"seed\":%llu},\"sampled\":{"
                "\"fault\":{\"actuator\":%d,\"lambda\":%.17g,\"time_s\":%.17g}}}",
                static_cast<int>(index % 4), u(rng) * 0.2 - 0.1, u(rng), 0.5 + 5 * u(rng), 0.05 * u(rng),
                static_cast<unsigned long long>(r.seed), static_cast<int>(index % 4), u(rng), u(rng));
  r.parameters_json = params;
  if (faulty) {
    r.fault_actuator = static_cast<int>(index % 4);
    r.fault_kind = "abrupt";
    r.t_fault = 0.5 + 5 * u(rng);
    r.fault_lambda = u(rng);
    r.fault_bias = 0.2 * u(rng) - 0.1;
    r.detected = u(rng) > 0.1;
    if (r.detected) {
      r.t_alarm = *r.t_fault + 0.1 * u(rng);
      r.t_detect = *r.t_alarm + 0.2;
      r.detection_delay_s = *r.t_detect - *r.t_fault;
      r.isolated_actuator = r.fault_actuator;
      r.t_isolate = *r.t_detect + 0.3;
      r.lambda_hat = *r.fault_lambda + 0.05 * (u(rng) - 0.5);
      r.bias_hat = 0.0;
    }
  }
  const double o = u(rng);
  r.outcome = o < 0.8 ? shc::FlightOutcome::kReachedGoal
                      : (o < 0.95 ? shc::FlightOutcome::kTimeout : shc::FlightOutcome::kLostControl);
  r.flight_time_s = r.outcome == shc::FlightOutcome::kLostControl ? 10 * u(rng) : 60.0;
  r.wssr_max_pre_onset = 10 * u(rng);
  r.wssr_max_post_onset = 100 * u(rng);
  r.in_safety_region_at_detection = u(rng) > 0.5;
  r.reference_reachable = true;
  r.min_clearance_m = 3 * u(rng);
  r.max_tracking_error_m = u(rng);
  r.final_position_error_m = 0.1 * u(rng);
  r.time_saturated_s = u(rng);
  r.wall_ms = 40 * u(rng);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace shc::campaign;
  using shc::Result;
  const std::int64_t flights = argc > 1 ? std::atoll(argv[1]) : 100000;
  const int shards = argc > 2 ? std::atoi(argv[2]) : 8;
  const std::string dir = argc > 3 ? argv[3] : "/tmp/shc_merge_bench";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);

  CampaignInfo info;
  info.name = "merge_bench";
  info.spec_text = "[campaign]\nname = \"merge_bench\"\n";
  info.spec_hash = "0123456789abcdef";
  info.seed = 1;
  info.engine_version = "bench";
  info.git_sha = "bench";
  info.model_hash = "fedcba9876543210";
  info.lnn_hash = "0000000000000000";
  info.planned_flights = flights;
  info.arms = {"shc"};

  std::vector<std::string> inputs;
  auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < shards; ++k) {
    inputs.push_back(dir + "/shard-" + std::to_string(k + 1) + ".sqlite");
    auto created = SqliteStore::Create(inputs.back(), info);
    if (!created.ok()) {
      std::fprintf(stderr, "create %s failed\n", inputs.back().c_str());
      return 1;
    }
    SqliteStore& store = *created.value();
    std::mt19937_64 rng(static_cast<std::uint64_t>(k) + 1);
    int staged = 0;
    for (std::int64_t i = k; i < flights; i += shards) {
      if (!store.Write(Plausible(i, rng)).ok()) return 1;
      if (++staged == 256) {
        if (!store.Commit().ok()) return 1;
        staged = 0;
      }
    }
    if (!store.Commit().ok()) return 1;
  }
  const double write_s = Seconds(start);
  std::uintmax_t shard_bytes = 0;
  for (const std::string& in : inputs) shard_bytes += std::filesystem::file_size(in);

  const std::string output = dir + "/merged.sqlite";
  start = std::chrono::steady_clock::now();
  Result<MergeSummary> merged = Merge(inputs, output);
  const double merge_s = Seconds(start);
  if (!merged.ok()) {
    std::fprintf(stderr, "merge failed: %s\n", merged.errors().front().ToString().c_str());
    return 1;
  }
  start = std::chrono::steady_clock::now();
  Result<std::string> hash = ContentHash(output);
  const double hash_s = Seconds(start);
  if (!hash.ok()) return 1;

  std::printf("flights %lld, shards %d\n", static_cast<long long>(flights), shards);
  std::printf("write shards (SqliteStore, 256-row batches): %.2f s, %.1f MB in total\n", write_s,
              static_cast<double>(shard_bytes) / 1e6);
  std::printf("merge: %.2f s (%.0f rows/s), output %.1f MB, %lld rows, content hash %s\n", merge_s,
              static_cast<double>(merged.value().flights) / merge_s,
              static_cast<double>(std::filesystem::file_size(output)) / 1e6,
              static_cast<long long>(merged.value().flights), merged.value().content_hash.c_str());
  std::printf("content hash of the output alone: %.2f s (%s)\n", hash_s, hash.value().c_str());
  return 0;
}
