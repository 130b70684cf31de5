#include "engine/campaign/runner.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "engine/common/check.h"
#include "engine/common/tsan.h"
#include "engine/planning/path.h"

namespace shc::campaign {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Applied == sampled (docs/metrics.md §4), checked twice: the FlightSpec handed to Fly
// against the draws, and the ground truth the flight recorded against the FlightSpec.
std::string ReadBackMismatch(const FlightSpec& flight, const std::string& sampled_json,
                             const std::string& applied_json, const FlightRecord& r) {
  std::string out;
  auto add = [&out](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  if (applied_json != sampled_json) add("FlightSpec differs from the sampled parameters");
  if (r.seed != flight.seed) add("recorded seed differs");
  if (r.flight_index != flight.flight_index) add("recorded flight index differs");
  const model::ActuatorFault& f = flight.fault;
  if (f.active()) {
    if (r.fault_actuator != f.actuator) add("recorded fault actuator differs");
    if (r.fault_kind != model::FaultKindName(f.kind)) add("recorded fault kind differs");
    if (r.t_fault != f.onset_s) add("recorded fault time differs");
    if (r.fault_lambda != f.effectiveness) add("recorded lambda differs");
    if (r.fault_bias != f.bias) add("recorded bias differs");
  } else if (r.fault_actuator != -1 || r.fault_kind != "none" || r.t_fault) {
    add("a fault was recorded in a fault-free flight");
  }
  return out;
}

FlightRecord ErrorRecord(const FlightSpec& flight, const ArmDefinition& arm, const std::string& message) {
  FlightRecord r;
  r.flight_index = flight.flight_index;
  r.arm = arm.name;
  r.seed = flight.seed;
  if (flight.fault.active()) {
    r.fault_actuator = flight.fault.actuator;
    r.fault_kind = model::FaultKindName(flight.fault.kind);
    r.t_fault = flight.fault.onset_s;
    r.fault_lambda = flight.fault.effectiveness;
    r.fault_bias = flight.fault.bias;
  }
  r.outcome = FlightOutcome::kError;
  r.message = message;
  return r;
}

// ---- traces ----------------------------------------------------------------------------------

const char* const kTraceSignals[] = {
    "px_m",       "py_m",       "pz_m",       "ref_px_m",   "ref_py_m",   "ref_pz_m",
    "roll_rad",   "pitch_rad",  "yaw_rad",    "v_left",     "v_right",    "v_back",
    "v_tail",     "v_rotor",    "u_left",     "u_right",    "u_back",     "u_tail",
    "u_rotor",    "wssr",       "res_left",   "res_right",  "res_back",   "res_tail",
    "isolated",   "lambda_hat", "wind_n_m_s", "wind_e_m_s", "wind_d_m_s", "turb_u_m_s", "turb_v_m_s",
    "turb_w_m_s"};
constexpr int kTraceSignalCount = sizeof(kTraceSignals) / sizeof(kTraceSignals[0]);

void TraceValues(const TraceRow& row, double* v) {
  int k = 0;
  for (int i = 0; i < 3; ++i) v[k++] = row.position(i);
  for (int i = 0; i < 3; ++i) v[k++] = row.reference(i);
  for (int i = 0; i < 3; ++i) v[k++] = row.attitude(i);
  for (int i = 0; i < 5; ++i) v[k++] = row.command(i);
  for (int i = 0; i < 5; ++i) v[k++] = row.actuator(i);
  v[k++] = row.wssr;
  for (int i = 0; i < 4; ++i) v[k++] = row.isolation_residual[static_cast<std::size_t>(i)];
  v[k++] = row.isolated;
  v[k++] = row.lambda_hat;
  for (int i = 0; i < 3; ++i) v[k++] = row.wind_ned(i);
  for (int i = 0; i < 3; ++i) v[k++] = row.turbulence(i);
  SHC_CHECK(k == kTraceSignalCount) << "trace signal table out of date";
}

// A ResultSink in front of the store that also writes retained traces. Rows are staged here and
// handed to the store at Commit, after the traces of the batch were committed through a second
// connection: the store's write transaction is never open while the trace connection writes, and
// a kill between the two commits leaves only trace rows of flights that --resume flies again
// (INSERT OR REPLACE makes that idempotent). Used only by the writer thread, except Stage.
class TracingSink final : public ResultSink {
 public:
  TracingSink(ResultSink* inner, sqlite3* db) : inner_(inner), db_(db) {}
  ~TracingSink() override { sqlite3_close(db_); }

  static Result<std::unique_ptr<TracingSink>> Open(ResultSink* inner, const std::string& path) {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      const std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close(db);
      return std::vector<Diagnostic>{{path, 0, 0, "", "cannot open for traces: " + message}};
    }
    sqlite3_busy_timeout(db, 10000);
    return std::make_unique<TracingSink>(inner, db);
  }

  // Any worker thread: the trace of a record that will be pushed next.
  void Stage(const FlightRecord& record, std::vector<TraceRow> trace) {
    std::lock_guard<std::mutex> lock(mutex_);
    traces_[FlightKey{record.flight_index, record.arm}] = std::move(trace);
  }

  Status Write(const FlightRecord& record) override {
    staged_.push_back(record);
    return Done{};
  }

  Status Commit() override {
    if (staged_.empty()) return Done{};
    if (Status s = WriteTraces(); !s.ok()) return s;
    for (const FlightRecord& r : staged_) {
      if (Status s = inner_->Write(r); !s.ok()) {
        staged_.clear();
        return s;
      }
    }
    staged_.clear();
    return inner_->Commit();
  }

  Result<std::set<FlightKey>> CommittedFlights() override { return inner_->CommittedFlights(); }

 private:
  Status Fail(const std::string& what) {
    const std::string message = what + ": " + sqlite3_errmsg(db_);
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    return std::vector<Diagnostic>{{sqlite3_db_filename(db_, "main"), 0, 0, "", message}};
  }

  Status WriteTraces() {
    std::vector<std::pair<FlightKey, std::vector<TraceRow>>> batch;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const FlightRecord& r : staged_) {
        auto it = traces_.find(FlightKey{r.flight_index, r.arm});
        if (it == traces_.end()) continue;
        batch.emplace_back(it->first, std::move(it->second));
        traces_.erase(it);
      }
    }
    if (batch.empty()) return Done{};
    if (sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) != SQLITE_OK) return Fail("begin");
    sqlite3_stmt* insert = nullptr;
    if (sqlite3_prepare_v2(db_,
                           "INSERT OR REPLACE INTO trace (flight_index, arm, signal, t_s, value) "
                           "VALUES (?1, ?2, ?3, ?4, ?5)",
                           -1, &insert, nullptr) != SQLITE_OK) {
      return Fail("prepare trace insert");
    }
    for (const auto& [key, trace] : batch) {
      for (const TraceSample& s : TraceSamples(trace)) {
        sqlite3_bind_int64(insert, 1, key.flight_index);
        sqlite3_bind_text(insert, 2, key.arm.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(insert, 3, s.signal, -1, SQLITE_STATIC);
        sqlite3_bind_double(insert, 4, s.t_s);
        if (std::isfinite(s.value)) {
          sqlite3_bind_double(insert, 5, s.value);
        } else {
          sqlite3_bind_null(insert, 5);
        }
        if (sqlite3_step(insert) != SQLITE_DONE) {
          sqlite3_finalize(insert);
          return Fail("insert trace");
        }
        sqlite3_reset(insert);
      }
    }
    sqlite3_finalize(insert);
    if (sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) return Fail("commit traces");
    return Done{};
  }

  ResultSink* inner_;
  sqlite3* db_;
  std::vector<FlightRecord> staged_;
  std::mutex mutex_;
  std::map<FlightKey, std::vector<TraceRow>> traces_;
};

bool HasArm(const CampaignSpec& spec, const std::string& arm) {
  return std::any_of(spec.arms.begin(), spec.arms.end(), [&arm](const ArmDefinition& a) { return arm == a.name; });
}

// Queue capacity when traces are kept: a 60 s trace at every = 5 is 600 rows × 26 signals; 64
// waiting records keep that to a few tens of MB.
constexpr std::size_t kTraceQueueCapacity = 64;

}  // namespace

std::vector<Diagnostic> ValidateSlice(const Slice& slice, std::int64_t flights) {
  std::vector<Diagnostic> out;
  if (slice.count < 1 || slice.index < 1 || slice.index > slice.count) {
    out.push_back({"", 0, 0, "--shard",
                   "must be i/N with 1 <= i <= N (got " + std::to_string(slice.index) + "/" +
                       std::to_string(slice.count) + ")"});
  } else if (slice.count > flights) {
    out.push_back({"", 0, 0, "--shard",
                   "N must not exceed the spec's " + std::to_string(flights) + " flights (got " +
                       std::to_string(slice.count) + ")"});
  }
  if (slice.limit && (*slice.limit < 1 || *slice.limit > flights)) {
    out.push_back({"", 0, 0, "--limit",
                   "must be in [1, " + std::to_string(flights) + "] (got " + std::to_string(*slice.limit) + ")"});
  }
  return out;
}

std::int64_t SliceSize(const Slice& slice, std::int64_t flights) {
  const std::int64_t n = slice.limit ? std::min(*slice.limit, flights) : flights;
  const std::int64_t first = slice.index - 1;
  return first >= n ? 0 : (n - first + slice.count - 1) / slice.count;
}

std::int64_t SliceFlight(const Slice& slice, std::int64_t position) {
  return slice.index - 1 + position * slice.count;
}

bool InSlice(const Slice& slice, std::int64_t flights, std::int64_t flight_index) {
  const std::int64_t n = slice.limit ? std::min(*slice.limit, flights) : flights;
  return flight_index >= 0 && flight_index < n && flight_index % slice.count == slice.index - 1;
}

FlightResult FlySpec(const FlightContext& context, const FlightSpec& flight, const std::string& sampled_json,
                     const ArmDefinition& arm) {
  const auto start = Clock::now();
  FlightResult result;
  const std::string applied_json = AppliedParametersJson(flight);
  try {
    result = Fly(context, flight, arm);
  } catch (const std::exception& e) {
    result = FlightResult{};
    result.record = ErrorRecord(flight, arm, std::string("exception: ") + e.what());
  } catch (...) {
    result = FlightResult{};
    result.record = ErrorRecord(flight, arm, "exception of unknown type");
  }
  FlightRecord& r = result.record;
  if (r.outcome != FlightOutcome::kError || r.message.rfind("exception", 0) != 0) {
    const std::string mismatch = ReadBackMismatch(flight, sampled_json, applied_json, r);
    if (!mismatch.empty()) {
      r = ErrorRecord(flight, arm, "applied parameters differ from the sampled ones: " + mismatch);
      result.trace.clear();
    }
  }
  Json parameters;
  parameters["sampled"] = Json::parse(sampled_json);
  parameters["applied"] = Json::parse(applied_json);
  r.parameters_json = parameters.dump();
  r.wall_ms = 1e3 * Seconds(start);
  return result;
}

namespace {

// The rules a sampled flight must keep for Fly to fly what the row will say it flew.
std::string BrokenFlightRule(const FlightSpec& f) {
  const model::ActuatorFault& fault = f.fault;
  if (fault.active()) {
    if (!(fault.onset_s >= 0.0 && fault.onset_s < f.duration_s)) return "fault time outside [0, duration_s)";
    if (!(fault.effectiveness >= 0.0 && fault.effectiveness <= 1.0)) return "lambda outside [0, 1]";
    if (!(fault.bias >= -1.0 && fault.bias <= 1.0)) return "bias outside [-1, 1]";
  }
  if (!(f.sensor_noise_scale >= 0.0) || !std::isfinite(f.sensor_noise_scale)) return "noise scale not finite and >= 0";
  if (!f.initial_position_offset_m.allFinite()) return "initial position offset not finite";
  return "";
}

}  // namespace

DryRunResult DryRun(const Campaign& campaign, std::int64_t max_flights) {
  const CampaignSpec& spec = campaign.spec;
  DryRunResult out;
  std::int64_t broken = 0;
  auto fail = [&](const std::string& key, const std::string& rule) {
    if (++broken <= 10) out.errors.push_back({spec.file, 0, 0, key, rule});
  };
  if (spec.scene.path.size() >= 2) {
    try {
      const planning::Polyline path(spec.scene.path);
      (void)path;
    } catch (const std::exception& e) {
      fail("scene.path", e.what());
    }
  }
  try {
    const Design design = MakeDesign(spec);
    out.sampled = std::min(spec.flights, max_flights);
    for (std::int64_t i = 0; i < out.sampled; ++i) {
      try {
        const std::string rule = BrokenFlightRule(FlightSpecFor(spec, design, i));
        if (!rule.empty()) fail("flight " + std::to_string(i), "sampled " + rule);
      } catch (const std::exception& e) {
        fail("flight " + std::to_string(i), std::string("sampling fails: ") + e.what());
      }
    }
  } catch (const std::exception& e) {
    fail("design", e.what());
  }
  if (broken > 10) out.errors.push_back({spec.file, 0, 0, "", "and " + std::to_string(broken - 10) + " more"});
  return out;
}

FlightResult FlyTask(const Campaign& campaign, const Design& design, const FlightContext& context,
                     std::int64_t index, const ArmDefinition& arm, int trace_every) {
  SampledFlight sampled;
  try {
    sampled = SampleFlight(campaign.spec, design, index);
  } catch (const std::exception& e) {
    FlightSpec bare;
    bare.flight_index = index;
    bare.seed = FlightSeed(campaign.spec.seed, index);
    FlightResult result;
    result.record = ErrorRecord(bare, arm, std::string("exception while sampling: ") + e.what());
    return result;
  }
  sampled.flight.trace_every = trace_every;
  return FlySpec(context, sampled.flight, sampled.sampled_json, arm);
}

bool RetainTrace(const TraceSpec& traces, const FlightRecord& record) {
  switch (traces.policy) {
    case TracePolicy::kNone: return false;
    case TracePolicy::kAll: return true;
    case TracePolicy::kFirst: return record.flight_index < traces.first;
    case TracePolicy::kFailures: return record.outcome != FlightOutcome::kReachedGoal;
  }
  return false;
}

std::vector<TraceSample> TraceSamples(const std::vector<TraceRow>& trace) {
  std::vector<TraceSample> out;
  out.reserve(trace.size() * kTraceSignalCount);
  double v[kTraceSignalCount];
  for (const TraceRow& row : trace) {
    TraceValues(row, v);
    for (int k = 0; k < kTraceSignalCount; ++k) out.push_back({kTraceSignals[k], row.t, v[k]});
  }
  return out;
}

std::string TraceCsv(const std::vector<TraceRow>& trace) {
  std::string out = "t_s";
  for (const char* s : kTraceSignals) out += std::string(",") + s;
  out += "\n";
  char buffer[40];
  double v[kTraceSignalCount];
  for (const TraceRow& row : trace) {
    std::snprintf(buffer, sizeof buffer, "%.17g", row.t);
    out += buffer;
    TraceValues(row, v);
    for (double x : v) {
      std::snprintf(buffer, sizeof buffer, ",%.17g", x);
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

std::string PlannedSetsCsv(const std::vector<PlannedSet>& sets) {
  std::string out =
      "plan,t_s,index,cx,cy,cz,r_xx,r_xy,r_xz,r_yy,r_yz,r_zz,ix,iy,iz,s_xx,s_xy,s_xz,s_yy,s_yz,s_zz\n";
  char buffer[40];
  auto add = [&](double x) {
    std::snprintf(buffer, sizeof buffer, ",%.17g", x);
    out += buffer;
  };
  auto add_upper = [&](const Matrix3d& m) {
    for (int i = 0; i < 3; ++i) {
      for (int j = i; j < 3; ++j) add(m(i, j));
    }
  };
  for (const PlannedSet& s : sets) {
    out += std::to_string(s.plan);
    add(s.t_s);
    out += "," + std::to_string(s.index);
    for (int i = 0; i < 3; ++i) add(s.centre(i));
    add_upper(s.reachable_shape);
    for (int i = 0; i < 3; ++i) add(s.invariant_centre(i));
    add_upper(s.invariant_shape);
    out += "\n";
  }
  return out;
}

Result<RunSummary> RunCampaign(const Campaign& campaign, const FlightContext& context, ResultSink* sink,
                               const RunOptions& options) {
  SHC_CHECK(sink != nullptr) << "RunCampaign needs a sink";
  const CampaignSpec& spec = campaign.spec;
  if (std::vector<Diagnostic> bad = ValidateSlice(options.slice, spec.flights); !bad.empty()) return bad;
  const auto start = Clock::now();

  std::set<FlightKey> committed;
  if (options.resume) {
    Result<std::set<FlightKey>> keys = sink->CommittedFlights();
    if (!keys.ok()) return keys.errors();
    committed = std::move(keys).value();
  }

  const bool tracing = spec.traces.policy != TracePolicy::kNone && !options.trace_database.empty();
  std::unique_ptr<TracingSink> tracing_sink;
  ResultSink* target = sink;
  BatchWriterOptions writer_options = options.writer;
  if (tracing) {
    Result<std::unique_ptr<TracingSink>> opened = TracingSink::Open(sink, options.trace_database);
    if (!opened.ok()) return opened.errors();
    tracing_sink = std::move(opened).value();
    target = tracing_sink.get();
    writer_options.queue_capacity = std::min(writer_options.queue_capacity, kTraceQueueCapacity);
  }
  const int trace_every = tracing ? spec.traces.every : 0;

  auto stopped = [&options] { return options.stop != nullptr && options.stop->load(); };
  const Design design = MakeDesign(spec);  // O(dims) beyond kMaxShuffledFlights flights
  const std::int64_t flights = SliceSize(options.slice, spec.flights);
  const std::int64_t arms = static_cast<std::int64_t>(spec.arms.size());
  RunSummary summary;
  summary.tasks = flights * arms;
  // O(committed rows), not O(slice): a slice of 2³¹ flights costs nothing here.
  for (const FlightKey& key : committed) {
    if (InSlice(options.slice, spec.flights, key.flight_index) && HasArm(spec, key.arm)) ++summary.skipped;
  }

  std::mutex tally_mutex;  // guards summary.outcomes, summary.errors, summary.traces, progress
  std::atomic<std::int64_t> done{0};
  std::atomic<bool> writer_failed{false};
  Clock::time_point last_report = start;
  auto report = [&](bool force) {
    if (!options.on_progress) return;
    std::unique_lock<std::mutex> lock(tally_mutex, std::defer_lock);
    if (force) {
      lock.lock();
    } else if (!lock.try_lock()) {
      return;
    }
    if (!force && std::chrono::duration<double>(Clock::now() - last_report).count() < options.progress_interval_s) {
      return;
    }
    last_report = Clock::now();
    Progress p;
    p.done = done.load();
    p.total = summary.tasks - summary.skipped;
    p.skipped = summary.skipped;
    p.elapsed_s = Seconds(start);
    p.outcomes = summary.outcomes;
    options.on_progress(p);
  };

  BatchWriter writer(target, writer_options);
  // Cancelled on a stop request or a writer failure, so that TBB stops splitting the range too:
  // without it the remaining (up to 2³¹) tasks would each be scheduled only to return at once.
  tbb::task_group_context work;
  tsan::ParallelHandoff handoff;  // what TBB's scheduler orders, made visible to ThreadSanitizer
  auto body = [&](const tbb::blocked_range<std::int64_t>& tbb_range) {
    const tsan::ParallelHandoff::Body in_loop(handoff);
    const tbb::blocked_range<std::int64_t> range = tsan::ReadTbbOwned(tbb_range);
    for (std::int64_t task = range.begin(); task != range.end(); ++task) {
      if (stopped() || writer_failed.load()) {
        work.cancel_group_execution();
        return;
      }
      const std::int64_t index = SliceFlight(options.slice, task / arms);
      const ArmDefinition& arm = spec.arms[static_cast<std::size_t>(task % arms)];
      if (committed.count(FlightKey{index, arm.name}) != 0) continue;
      FlightResult result = options.fly_task ? options.fly_task(index, arm, trace_every)
                                             : FlyTask(campaign, design, context, index, arm, trace_every);
      const bool keep_trace = tracing && RetainTrace(spec.traces, result.record);
      if (keep_trace) tracing_sink->Stage(result.record, std::move(result.trace));
      const std::string outcome = FlightOutcomeName(result.record.outcome);
      const bool error = result.record.outcome == FlightOutcome::kError;
      if (!writer.Push(std::move(result.record))) {
        writer_failed = true;
        return;
      }
      {
        std::lock_guard<std::mutex> lock(tally_mutex);
        ++summary.outcomes[outcome];
        if (error) summary.errors.push_back(FlightKey{index, arm.name});
        if (keep_trace) ++summary.traces;
      }
      ++done;
      report(false);
    }
  };
  {
    const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
    // An explicit --threads above the core count is honoured (TBB caps workers at the core count
    // otherwise); results do not depend on it either way.
    tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    tbb::task_arena arena(threads);
    arena.execute([&] {
      // Grain 1, simple partitioner: a flight costs tens of ms, so scheduling overhead is nil and a
      // stop request is seen after at most one flight per worker.
      if (stopped()) return;  // a signal during the set-up: fly nothing
      handoff.Start();
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, summary.tasks, 1), body, tbb::simple_partitioner(),
                        work);
      handoff.Finish();
    });
  }
  const Status closed = writer.Close();
  summary.flown = done.load();
  summary.committed = writer.committed_rows();
  summary.interrupted = stopped();
  summary.elapsed_s = Seconds(start);
  std::sort(summary.errors.begin(), summary.errors.end());
  report(true);
  if (!closed.ok()) return closed.errors();
  if (writer_failed) {
    return std::vector<Diagnostic>{{"", 0, 0, "", "the result writer stopped accepting rows"}};
  }
  return summary;
}

}  // namespace shc::campaign
