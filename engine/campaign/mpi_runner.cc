#include "engine/campaign/mpi_runner.h"

#define OMPI_SKIP_MPICXX 1
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <mpi.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <tbb/task_arena.h>

#include "engine/campaign/design.h"
#include "engine/common/check.h"

namespace shc::campaign {
namespace {

// Tags of the three messages: a task (3 × int64: flight index, arm, trace_every) from rank 0, the
// end of work (empty) from rank 0, a serialized FlightResult back to rank 0.
constexpr int kTagTask = 1;
constexpr int kTagStop = 2;
constexpr int kTagResult = 3;

// Every MPI call is made under this lock (MPI_THREAD_SERIALIZED). Waits poll with a short sleep
// instead of blocking inside MPI: OpenMPI's blocking calls spin a core, and rank 0's threads that
// wait for other ranks must leave the cores to the ranks that fly.
std::mutex g_mpi_mutex;
constexpr auto kPoll = std::chrono::microseconds(100);

// MPI's C macros (MPI_COMM_WORLD, MPI_CHAR, ...) are old-style casts in OpenMPI.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
MPI_Comm World() { return MPI_COMM_WORLD; }
MPI_Datatype Bytes() { return MPI_BYTE; }
MPI_Datatype Int64() { return MPI_INT64_T; }
MPI_Status* NoStatus() { return MPI_STATUS_IGNORE; }
#pragma GCC diagnostic pop

void Check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

void Wait(MPI_Request* request) {
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(g_mpi_mutex);
      int done = 0;
      Check(MPI_Test(request, &done, NoStatus()), "MPI_Test");
      if (done != 0) return;
    }
    std::this_thread::sleep_for(kPoll);
  }
}

void Send(const void* data, int count, MPI_Datatype type, int dest, int tag) {
  MPI_Request request;
  {
    std::lock_guard<std::mutex> lock(g_mpi_mutex);
    Check(MPI_Isend(data, count, type, dest, tag, World(), &request), "MPI_Isend");
  }
  Wait(&request);
}

// Receives the next message from `source` with `tag` (MPI_ANY_TAG: any) as bytes; *tag_out is
// the tag received.
std::string Receive(int source, int tag, int* tag_out) {
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(g_mpi_mutex);
      int ready = 0;
      MPI_Status status;
      Check(MPI_Iprobe(source, tag, World(), &ready, &status), "MPI_Iprobe");
      if (ready != 0) {
        int count = 0;
        Check(MPI_Get_count(&status, Bytes(), &count), "MPI_Get_count");
        std::string bytes(static_cast<std::size_t>(count), '\0');
        Check(MPI_Recv(bytes.data(), count, Bytes(), status.MPI_SOURCE, status.MPI_TAG, World(), NoStatus()),
              "MPI_Recv");
        if (tag_out != nullptr) *tag_out = status.MPI_TAG;
        return bytes;
      }
    }
    std::this_thread::sleep_for(kPoll);
  }
}

// ---- wire form ---------------------------------------------------------------------------------

class Writer {
 public:
  template <class T>
  void Put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    out_.append(p, sizeof v);
  }
  void PutString(const std::string& s) {
    Put<std::uint64_t>(s.size());
    out_ += s;
  }
  template <class T>
  void PutOptional(const std::optional<T>& v) {
    Put<std::uint8_t>(v ? 1 : 0);
    if (v) Put<T>(*v);
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : in_(in) {}
  template <class T>
  T Get() {
    static_assert(std::is_arithmetic_v<T>);
    SHC_CHECK(pos_ + sizeof(T) <= in_.size()) << "truncated FlightResult message";
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string GetString() {
    const auto n = static_cast<std::size_t>(Get<std::uint64_t>());
    SHC_CHECK(pos_ + n <= in_.size()) << "truncated FlightResult message";
    std::string s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
  std::optional<T> GetOptional() {
    if (Get<std::uint8_t>() == 0) return std::nullopt;
    return Get<T>();
  }
  bool AtEnd() const { return pos_ == in_.size(); }

 private:
  const std::string& in_;
  std::size_t pos_ = 0;
};

// The record's fields are FlightRecord::Visit's, the trace row's are TraceFields; each list is
// used both ways, so that writer and reader cannot drift apart. A record field is written as its
// value (an optional as a presence byte and the value, a string as its length and bytes, the
// outcome as its int), in Visit order.
struct Out {
  Writer w;
  template <class T>
  void Field(const char*, const T* v, const FieldInfo&) { Put(*v); }
  template <class T>
  void Put(const T& v) { w.Put<T>(v); }
  void Put(const std::string& s) { w.PutString(s); }
  void Put(const FlightOutcome& o) { w.Put<int>(static_cast<int>(o)); }
  template <class T>
  void Put(const std::optional<T>& v) { w.PutOptional<T>(v); }
  template <class T>
  void Num(const T& v) { w.Put<T>(v); }
  void Count(std::size_t n) { w.Put<std::uint64_t>(n); }
};
struct In {
  Reader r;
  template <class T>
  void Field(const char*, T* v, const FieldInfo&) { Get(v); }
  template <class T>
  void Get(T* v) { *v = r.Get<T>(); }
  void Get(std::string* s) { *s = r.GetString(); }
  void Get(FlightOutcome* o) { *o = static_cast<FlightOutcome>(r.Get<int>()); }
  template <class T>
  void Get(std::optional<T>* v) { *v = r.GetOptional<T>(); }
  template <class T>
  void Num(T& v) { v = r.Get<T>(); }
  std::size_t Count(std::size_t) { return static_cast<std::size_t>(r.Get<std::uint64_t>()); }
};

template <class Io>
void TraceFields(Io& io, auto& row) {
  io.Num(row.t);
  for (int i = 0; i < 3; ++i) io.Num(row.position(i));
  for (int i = 0; i < 3; ++i) io.Num(row.reference(i));
  for (int i = 0; i < 3; ++i) io.Num(row.attitude(i));
  for (int i = 0; i < 5; ++i) io.Num(row.command(i));
  for (int i = 0; i < 5; ++i) io.Num(row.actuator(i));
  io.Num(row.wssr);
  for (auto& v : row.isolation_residual) io.Num(v);
  io.Num(row.isolated);
  io.Num(row.lambda_hat);
}

// What a worker rank keeps between tasks.
struct Worker {
  WorkerSetup setup;
  std::unique_ptr<Design> design;
};

}  // namespace

std::string SerializeFlightResult(const FlightResult& result) {
  Out out;
  result.record.Visit(&out);
  out.Count(result.trace.size());
  for (const TraceRow& row : result.trace) TraceFields(out, row);
  return out.w.Take();
}

FlightResult DeserializeFlightResult(const std::string& bytes) {
  In in{Reader(bytes)};
  FlightResult result;
  result.record.Visit(&in);
  result.trace.resize(in.Count(0));
  for (TraceRow& row : result.trace) TraceFields(in, row);
  SHC_CHECK(in.r.AtEnd()) << "trailing bytes in a FlightResult message";
  return result;
}

MpiSession::MpiSession() {
  int provided = 0;
  Check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("MPI does not provide MPI_THREAD_SERIALIZED, which --mpi needs");
  }
  MPI_Comm_rank(World(), &rank_);
  MPI_Comm_size(World(), &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

std::function<FlightResult(std::int64_t, const ArmDefinition&, int)> RemoteFlyTask(const Campaign& campaign,
                                                                                 const FlightContext& context,
                                                                                 int ranks) {
  auto design = std::make_shared<Design>(MakeDesign(campaign.spec));
  return [&campaign, &context, design, ranks](std::int64_t index, const ArmDefinition& arm, int trace_every) {
    const int slot = tbb::this_task_arena::current_thread_index();
    SHC_CHECK(slot >= 0 && slot < ranks) << "arena slot " << slot << " outside the " << ranks << " ranks";
    if (slot == 0) return FlyTask(campaign, *design, context, index, arm, trace_every);
    // The arm travels as its position in the spec's list (the worker has the same spec).
    const auto& arms = campaign.spec.arms;
    const auto position = std::find_if(arms.begin(), arms.end(), [&](const auto& a) { return a.name == arm.name; });
    SHC_CHECK(position != arms.end()) << "arm '" << arm.name << "' not in the campaign";
    const std::int64_t task[3] = {index, static_cast<std::int64_t>(position - arms.begin()), trace_every};
    Send(task, 3, Int64(), slot, kTagTask);
    return DeserializeFlightResult(Receive(slot, kTagResult, nullptr));
  };
}

void StopWorkers(int ranks) {
  for (int r = 1; r < ranks; ++r) Send(nullptr, 0, Bytes(), r, kTagStop);
}

std::int64_t ServeFlights(const std::function<WorkerSetup()>& prepare) {
  Worker worker;
  std::int64_t flown = 0;
  for (;;) {
    int tag = 0;
    const std::string message = Receive(0, MPI_ANY_TAG, &tag);
    if (tag == kTagStop) return flown;
    SHC_CHECK(tag == kTagTask && message.size() == 3 * sizeof(std::int64_t)) << "unexpected MPI message, tag " << tag;
    std::int64_t task[3];
    std::memcpy(task, message.data(), sizeof task);
    if (!worker.design) {
      worker.setup = prepare();
      SHC_CHECK(worker.setup.campaign != nullptr && worker.setup.context != nullptr) << "worker setup incomplete";
      worker.design = std::make_unique<Design>(MakeDesign(worker.setup.campaign->spec));
    }
    const FlightResult result = FlyTask(*worker.setup.campaign, *worker.design, *worker.setup.context, task[0],
                                        worker.setup.campaign->spec.arms.at(static_cast<std::size_t>(task[1])),
                                        static_cast<int>(task[2]));
    const std::string bytes = SerializeFlightResult(result);
    Send(bytes.data(), static_cast<int>(bytes.size()), Bytes(), 0, kTagResult);
    ++flown;
  }
}

}  // namespace shc::campaign
