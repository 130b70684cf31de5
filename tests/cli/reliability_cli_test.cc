// End-to-end: nothing lost, nothing overwritten (issue 16, docs/RELIABILITY.md).
// - One writer per results database: simultaneous fresh runs, overlapping --resume, a stale lock
//   of a killed run, an unfinished creation, kill -9 at 20 seeded moments followed by --resume.
// - Outputs never destroy inputs: -o, --trace, --plot and --db refused (exit 2) when empty, not a
//   regular file, or the same file as an input.
// - Read-only inputs: hash, report, replay and merge as a user without write permission, and no
//   -wal/-shm left beside an input, accepted or rejected.
// - Tampered databases: NULL in a NOT NULL column (hash, report), a corrupt stored design
//   (replay refuses, campaign run says it solved it again).
// Every wait is for an observable event (a file, a row count, a process stopped by SIGSTOP).

#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "engine/campaign/store.h"
#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

extern char** environ;

namespace shc {
namespace {

namespace fs = std::filesystem;

const std::string kShc = SHC_CLI;
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

// A tiny campaign: lqr controller (no LMI solve), no traces, short flights.
std::string TinySpec(const std::string& dir, int flights, double duration_s = 2.0, const std::string& extra = "") {
  const std::string path = dir + "/spec.toml";
  test::WriteFile(path, "[campaign]\nname = \"tiny\"\nseed = 1616\nflights = " + std::to_string(flights) +
                      "\ndesign = \"lhs\"\narms = [\"shc\", \"no_ftc\"]\nduration_s = " + std::to_string(duration_s) +
                      "\nmodel = \"" + kModel + "\"\n" + extra +
                      "[fault]\nfault_free_share = 0.2\n"
                      "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"] }\n"
                      "time_s = { dist = \"uniform\", min = 0.3, max = 0.9 }\n"
                      "lambda = { dist = \"uniform\", min = 0.2, max = 1.0 }\n"
                      "[traces]\npolicy = \"none\"\n");
  return path;
}

std::string Hash(const std::string& db) { return test::CliContentHash(kShc, db); }
// The same hash in this process (campaign::ContentHash, what `shc campaign hash` prints): the
// pair and kill loops check hundreds of databases without a process each.
std::string HashHere(const std::string& db) {
  Result<std::string> hash = campaign::ContentHash(db);
  EXPECT_TRUE(hash.ok()) << db << ": " << (hash.ok() ? "" : FormatDiagnostics(hash.errors()));
  return hash.ok() ? hash.value() + "\n" : "";
}
std::int64_t Rows(const std::string& db) { return test::QueryInt(db, "SELECT COUNT(*) FROM flight"); }

// Files in `dir` whose name starts with `prefix`.
std::vector<std::string> FilesStartingWith(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) == 0) out.push_back(name);
  }
  return out;
}

// ---- processes ---------------------------------------------------------------------------------

// `command` run by /bin/sh with `exec`, so that the pid is shc's own; stdout and stderr to files.
struct Child {
  pid_t pid = -1;
  std::string out_path, err_path;
  std::string err() const { return test::ReadAll(err_path); }
};

Child Spawn(const std::string& command, const std::string& log_prefix) {
  Child c;
  c.out_path = log_prefix + ".out";
  c.err_path = log_prefix + ".err";
  const std::string shell = "exec " + command + " >" + c.out_path + " 2>" + c.err_path + " </dev/null";
  const char* argv[] = {"/bin/sh", "-c", shell.c_str(), nullptr};
  if (posix_spawn(&c.pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) c.pid = -1;
  return c;
}

// Exit code, or 128 + signal.
int Wait(const Child& c) {
  int status = 0;
  if (waitpid(c.pid, &status, 0) != c.pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Polls `event` every 100 µs while `c` runs; false if `c` ended first or 60 s passed.
bool WaitFor(const Child& c, const std::function<bool()>& event) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (event()) return true;
    siginfo_t info{};
    if (waitid(P_PID, static_cast<id_t>(c.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == c.pid) {
      return event();
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
  return false;
}

// Stops `c` (SIGSTOP) and waits until it is stopped: it then holds whatever it held, for sure.
void Stop(const Child& c) {
  kill(c.pid, SIGSTOP);
  int status = 0;
  waitpid(c.pid, &status, WUNTRACED);
}

std::string RunCommand(const std::string& spec, const std::string& db, const std::string& extra = "") {
  return kShc + " campaign run " + spec + " --db " + db + " --threads 1 " + extra;
}

bool Exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(path, ec));
}

// ---- one writer per database -------------------------------------------------------------------

// 100 pairs of fresh runs started together on one new database: one flies, the other is refused
// with exit 2 (by the lock, or, if it came after the winner had finished, because the database
// exists), and the winner's database is complete with the uninterrupted hash. Before the lock,
// the loser of the Create race removed the winner's files (13 of 150 pairs lost the database).
TEST(ReliabilityCliTest, OfTwoSimultaneousFreshRunsExactlyOneFliesAndTheDatabaseIsComplete) {
  const std::string dir = test::FreshDirectory("reliability_pairs");
  const std::string spec = TinySpec(dir, 3, 1.0);
  ASSERT_EQ(test::Run(RunCommand(spec, dir + "/ref.sqlite")).exit_code, 0);
  const std::string reference = Hash(dir + "/ref.sqlite");
  int named_the_lock = 0, found_it_done = 0;
  for (int pair = 0; pair < 100; ++pair) {
    const std::string db = dir + "/pair" + std::to_string(pair) + ".sqlite";
    const Child a = Spawn(RunCommand(spec, db), dir + "/a");
    const Child b = Spawn(RunCommand(spec, db), dir + "/b");
    const int code_a = Wait(a), code_b = Wait(b);
    const std::string err_a = a.err(), err_b = b.err();
    ASSERT_TRUE((code_a == 0 && code_b == 2) || (code_a == 2 && code_b == 0))
        << "pair " << pair << ": exit " << code_a << " and " << code_b << "\n" << err_a << "\n" << err_b;
    const std::string& loser = code_a == 2 ? err_a : err_b;
    const pid_t winner = code_a == 0 ? a.pid : b.pid;
    if (loser.find("is locked by another shc writing it (pid " + std::to_string(winner) + " on host ") != std::string::npos) {
      ++named_the_lock;
    } else {
      ASSERT_NE(loser.find(db + ": --db: already exists"), std::string::npos) << "pair " << pair << ": " << loser;
      ++found_it_done;
    }
    ASSERT_EQ(Rows(db), 6) << "pair " << pair;
    ASSERT_EQ(HashHere(db), reference) << "pair " << pair;
    ASSERT_FALSE(Exists(db + ".lock")) << "pair " << pair;  // removed by its creator, the winner
    ASSERT_TRUE(FilesStartingWith(dir, "pair" + std::to_string(pair) + ".sqlite.").empty()) << "pair " << pair;
  }
  std::printf("100 pairs: the loser named the lock holder %d times, found the database done %d times\n",
              named_the_lock, found_it_done);
  EXPECT_GT(named_the_lock, 0);
}

// A run holding the lock (stopped by SIGSTOP after its first committed rows, so it cannot finish
// meanwhile): a second --resume exits 2 at once naming its pid and host; the first then finishes
// with the uninterrupted hash.
TEST(ReliabilityCliTest, AnOverlappingResumeIsRefusedAtOnceNamingTheHolder) {
  const std::string dir = test::FreshDirectory("reliability_resume");
  const std::string spec = TinySpec(dir, 30);
  ASSERT_EQ(test::Run(RunCommand(spec, dir + "/ref.sqlite")).exit_code, 0);
  const std::string db = dir + "/out.sqlite";
  const Child first = Spawn(RunCommand(spec, db, "--batch-rows 2 --resume"), dir + "/first");
  ASSERT_TRUE(WaitFor(first, [&] { return Exists(db) && Rows(db) >= 2; })) << first.err();
  Stop(first);
  const auto t0 = std::chrono::steady_clock::now();
  const test::CommandResult second = test::Run(RunCommand(spec, db, "--resume"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  kill(first.pid, SIGCONT);
  EXPECT_EQ(second.exit_code, 2) << second.err;
  EXPECT_NE(second.err.find(db + ": lock: is locked by another shc writing it (pid " + std::to_string(first.pid) +
                            " on host "),
            std::string::npos)
      << second.err;
  EXPECT_LT(seconds, 5.0) << "refused at once, not after waiting for the holder";
  ASSERT_EQ(Wait(first), 0) << first.err();
  EXPECT_EQ(Rows(db), 60);
  EXPECT_EQ(Hash(db), Hash(dir + "/ref.sqlite"));
}

#ifdef SHC_MPIEXEC
// Rank 0 of an MPI run takes the same lock: refused (exit 2, naming the holder) while another
// run holds it, and it holds it itself against a plain run.
TEST(ReliabilityCliTest, AnMpiRunTakesTheWriterLockOnRankZero) {
  const std::string dir = test::FreshDirectory("reliability_mpi");
  const std::string spec = TinySpec(dir, 30);
  const std::string db = dir + "/out.sqlite";
  const std::string mpirun = std::string(SHC_MPIEXEC) + " --allow-run-as-root --oversubscribe -np 2 ";
  const Child holder = Spawn(RunCommand(spec, db, "--batch-rows 2"), dir + "/holder");
  ASSERT_TRUE(WaitFor(holder, [&] { return Exists(db) && Rows(db) >= 2; })) << holder.err();
  Stop(holder);
  const test::CommandResult mpi =
      test::Run(mpirun + kShc + " campaign run " + spec + " --db " + db + " --resume --mpi");
  kill(holder.pid, SIGCONT);
  EXPECT_EQ(mpi.exit_code, 2) << mpi.err;
  EXPECT_NE(mpi.err.find(db + ": lock: is locked by another shc writing it (pid " + std::to_string(holder.pid)),
            std::string::npos)
      << mpi.err;
  ASSERT_EQ(Wait(holder), 0) << holder.err();

  const std::string db2 = dir + "/mpi.sqlite";
  const Child rank0 = Spawn(mpirun + kShc + " campaign run " + spec + " --db " + db2 + " --batch-rows 2 --mpi",
                            dir + "/mpi");
  ASSERT_TRUE(WaitFor(rank0, [&] { return Exists(db2) && Rows(db2) >= 2; })) << rank0.err();
  // Rank 0 (a child of mpirun) named by the lock file, stopped so that it cannot finish meanwhile.
  const std::string record = test::ReadAll(db2 + ".lock");
  ASSERT_EQ(record.rfind("pid=", 0), 0u) << record;
  const pid_t writer = static_cast<pid_t>(std::stol(record.substr(4)));
  kill(writer, SIGSTOP);
  ASSERT_TRUE(WaitFor(rank0, [&] {
    const std::string stat = test::ReadAll("/proc/" + std::to_string(writer) + "/stat");
    const auto paren = stat.rfind(')');
    return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] == 'T';
  }));
  const test::CommandResult plain = test::Run(RunCommand(spec, db2, "--resume"));
  kill(writer, SIGCONT);
  EXPECT_EQ(plain.exit_code, 2) << plain.err;
  EXPECT_NE(plain.err.find(db2 + ": lock: is locked by another shc writing it (pid " + std::to_string(writer) + " on host "),
            std::string::npos)
      << plain.err;
  ASSERT_EQ(Wait(rank0), 0) << rank0.err();
  EXPECT_EQ(Rows(db2), 60);
}
#endif

// A run killed (-9) while it holds the lock leaves its lock file with its record; the next run
// takes the lock over, says so, and finishes the campaign.
TEST(ReliabilityCliTest, AStaleLockOfAKilledRunIsTakenOverWithANote) {
  const std::string dir = test::FreshDirectory("reliability_stale");
  const std::string spec = TinySpec(dir, 30);
  const std::string db = dir + "/out.sqlite";
  const Child killed = Spawn(RunCommand(spec, db, "--batch-rows 2"), dir + "/killed");
  ASSERT_TRUE(WaitFor(killed, [&] { return Exists(db) && Rows(db) >= 2; })) << killed.err();
  kill(killed.pid, SIGKILL);
  Wait(killed);
  ASSERT_TRUE(Exists(db + ".lock"));
  const test::CommandResult resumed = test::Run(RunCommand(spec, db, "--resume"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("note: " + db + ": took over the stale writer lock of pid " + std::to_string(killed.pid) +
                             " on host "),
            std::string::npos)
      << resumed.err;
  EXPECT_EQ(Rows(db), 60);
  // The lock file was created by the killed run: the resumed run empties it but never removes it.
  EXPECT_EQ(test::ReadAll(db + ".lock"), "");
}

// What a kill during creation leaves (the lock record names the temporary, which holds a
// half-written file): the next run removes exactly that temporary, says so, and creates the
// database. A file at the database path that shc did not create under its lock is never removed.
TEST(ReliabilityCliTest, AnUnfinishedCreationIsRemovedByTheNextRunWithAMessage) {
  const std::string dir = test::FreshDirectory("reliability_creation");
  const std::string spec = TinySpec(dir, 2, 1.0);
  const std::string db = dir + "/out.sqlite";
  const std::string temp = db + ".creating-999999-0";
  test::WriteFile(db + ".lock", "pid=999999\nhost=elsewhere\nstarted=2026-01-01T00:00:00Z\ncreating=" + temp + "\n");
  test::WriteFile(temp, "SQLite format 3");  // a header and nothing more
  test::WriteFile(temp + "-journal", "x");
  test::WriteFile(db + ".creating-123-0", "not named by the record");
  const test::CommandResult r = test::Run(RunCommand(spec, db));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("note: " + db + ": took over the stale writer lock of pid 999999 on host elsewhere"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("note: " + db + ": removed " + temp + ": the unfinished creation of " + db +
                       " by pid 999999 on host elsewhere"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("removed " + temp + "-journal"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists(temp));
  EXPECT_FALSE(Exists(temp + "-journal"));
  EXPECT_EQ(test::ReadAll(db + ".creating-123-0"), "not named by the record");
  EXPECT_EQ(Rows(db), 4);

  // A file at the path that is not an shc database (e.g. an old shc killed while creating it)
  // is refused and left as it is.
  const std::string foreign = dir + "/foreign.sqlite";
  test::WriteFile(foreign, "");
  const test::CommandResult refused = test::Run(RunCommand(spec, foreign, "--resume"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find(foreign + ": not an shc results database (application_id 0"), std::string::npos)
      << refused.err;
  EXPECT_TRUE(Exists(foreign));
  EXPECT_FALSE(Exists(foreign + ".lock"));
}

// kill -9 at 20 seeded moments of a fresh run, each followed by a plain rerun with --resume: the
// uninterrupted hash every time, and nothing left beside the database but the lock file the
// killed run created. Moments: 7 at a seeded time in the first 100 ms after the start, and 13 at
// observable events (the lock file appears, a temporary of the creation appears, the database
// appears, N rows are committed for a seeded N).
TEST(ReliabilityCliTest, KillNineAtTwentySeededMomentsThenResumeGivesTheUninterruptedHash) {
  const std::string dir = test::FreshDirectory("reliability_kill");
  constexpr int kFlights = 24;
  const std::string spec = TinySpec(dir, kFlights);
  ASSERT_EQ(test::Run(RunCommand(spec, dir + "/ref.sqlite")).exit_code, 0);
  const std::string reference = Hash(dir + "/ref.sqlite");
  std::mt19937 rng(16);  // the same moments on every run of the test
  std::uniform_int_distribution<int> early_ms(0, 99), rows(1, 2 * kFlights - 1);
  int landed_before_database = 0, landed_mid_run = 0;
  for (int k = 0; k < 20; ++k) {
    const std::string db = dir + "/k" + std::to_string(k) + ".sqlite";
    const Child run = Spawn(RunCommand(spec, db, "--batch-rows 2"), dir + "/run");
    std::string moment;
    bool reached = true;
    if (k < 7) {
      const int ms = early_ms(rng);
      moment = std::to_string(ms) + " ms after the start";
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    } else if (k < 9) {
      moment = "the lock file appears";
      reached = WaitFor(run, [&] { return Exists(db + ".lock") || Exists(db); });
    } else if (k < 11) {
      moment = "a temporary of the creation appears";
      reached = WaitFor(run, [&] { return !FilesStartingWith(dir, "k" + std::to_string(k) + ".sqlite.creating-").empty() || Exists(db); });
    } else if (k < 13) {
      moment = "the database appears";
      reached = WaitFor(run, [&] { return Exists(db); });
    } else {
      const int n = rows(rng);
      moment = std::to_string(n) + " rows are committed";
      reached = WaitFor(run, [&] { return Exists(db) && Rows(db) >= n; });
    }
    kill(run.pid, SIGKILL);
    const int code = Wait(run);
    ASSERT_TRUE(reached) << "kill " << k << ": the run ended before " << moment << " (exit " << code << ")";
    if (!Exists(db)) ++landed_before_database;
    else if (Rows(db) < 2 * kFlights) ++landed_mid_run;
    const test::CommandResult resumed = test::Run(RunCommand(spec, db, "--resume"));
    ASSERT_EQ(resumed.exit_code, 0) << "kill " << k << " when " << moment << ": " << resumed.err;
    for (const std::string& f : FilesStartingWith(dir, "k" + std::to_string(k) + ".sqlite")) {
      EXPECT_TRUE(f == "k" + std::to_string(k) + ".sqlite" || f == "k" + std::to_string(k) + ".sqlite.lock")
          << "kill " << k << " when " << moment << " left " << f;
    }
    EXPECT_EQ(Rows(db), 2 * kFlights) << "kill " << k << " when " << moment;
    EXPECT_EQ(HashHere(db), reference) << "kill " << k << " when " << moment;
  }
  std::printf("20 kills: %d before the database existed, %d mid-run, %d after the last row\n", landed_before_database,
              landed_mid_run, 20 - landed_before_database - landed_mid_run);
  EXPECT_GT(landed_before_database, 0);
  EXPECT_GT(landed_mid_run, 0);
}

// ---- outputs never destroy inputs --------------------------------------------------------------

struct RefusedOutput {
  std::string command;
  std::string message;  // must appear on stderr
};

TEST(ReliabilityCliTest, AnOutputThatIsAnInputEmptyOrNotARegularFileIsRefused) {
  const std::string dir = test::FreshDirectory("reliability_outputs");
  const std::string spec = TinySpec(dir, 2, 1.0);
  const std::string db = dir + "/v.sqlite";
  ASSERT_EQ(test::Run(RunCommand(spec, db)).exit_code, 0);
  const std::string hash = Hash(db);
  const std::string spec_text = test::ReadAll(spec);
  ASSERT_EQ(link(db.c_str(), (dir + "/hardlink.sqlite").c_str()), 0);
  fs::create_symlink(spec, dir + "/symlink.toml");
  ASSERT_EQ(mkfifo((dir + "/fifo").c_str(), 0644), 0);
  fs::create_directory(dir + "/adir");
  const std::string model_copy = dir + "/model.toml";
  fs::copy_file(kModel, model_copy);
  const std::string lnn_spec = dir + "/lnn.toml";
  test::WriteFile(lnn_spec, test::ReadAll(std::string(SHC_SOURCE_DIR) + "/campaigns/lnn/xcell60.toml"));
  const std::string same = "is the same file as the input ";
  const std::vector<RefusedOutput> cases = {
      {kShc + " report " + db + " -o " + db, db + ": -o: " + same + db},
      {kShc + " report " + db + " -o " + dir + "/hardlink.sqlite", dir + "/hardlink.sqlite: -o: " + same + db},
      {kShc + " report " + db + " -o /dev/null", "/dev/null: -o: is a character device, not a regular file"},
      {kShc + " report " + db + " -o " + dir + "/adir", dir + "/adir: -o: is a directory, not a regular file"},
      {kShc + " report " + db + " -o ''", "-o: must not be empty"},
      {kShc + " fly " + spec + " --trace " + spec, spec + ": --trace: " + same + spec},
      {kShc + " fly " + spec + " --trace " + dir + "/symlink.toml", dir + "/symlink.toml: --trace: " + same + spec},
      {kShc + " fly " + spec + " --trace " + dir + "/fifo", dir + "/fifo: --trace: is a fifo, not a regular file"},
      {kShc + " fly " + spec + " --plot " + kModel, kModel + ": --plot: " + same + kModel},
      {kShc + " fly " + spec + " --trace ''", "--trace: must not be empty"},
      {kShc + " fly " + spec + " --trace " + dir + "/t.csv --plot " + dir + "/t.csv",
       dir + "/t.csv: --plot: is the same file as --trace " + dir + "/t.csv"},
      {kShc + " replay " + db + " --flight 0 --trace " + db, db + ": --trace: " + same + db},
      {RunCommand(spec, "''"), "--db: must not be empty"},
      {RunCommand(spec, spec, "--resume"), spec + ": --db: " + same + spec},
      {RunCommand(spec, "/dev/null", "--resume"), "/dev/null: --db: is a character device, not a regular file"},
      {RunCommand(spec, dir + "/adir", "--resume"), dir + "/adir: --db: is a directory, not a regular file"},
      {kShc + " campaign merge " + db + " -o " + db, db + ": -o: " + same + db},
      {kShc + " campaign merge " + db + " -o /dev/null", "/dev/null: -o: is a character device"},
      {kShc + " synth " + spec + " --db " + spec, spec + ": --db: " + same + spec},
      {kShc + " synth " + spec + " --db ''", "--db: must not be empty"},
      {kShc + " lnn train " + lnn_spec + " -o " + lnn_spec, lnn_spec + ": -o: " + same + lnn_spec},
      {kShc + " model step --model " + model_copy + " --trace " + model_copy, model_copy + ": --trace: " + same + model_copy},
  };
  for (const RefusedOutput& c : cases) {
    const test::CommandResult r = test::Run(c.command);
    EXPECT_EQ(r.exit_code, 2) << c.command << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.command << "\n" << r.err;
  }
  EXPECT_EQ(Hash(db), hash);
  EXPECT_EQ(test::ReadAll(spec), spec_text);
  EXPECT_EQ(test::ReadAll(model_copy), test::ReadAll(kModel));
  struct stat st {};
  ASSERT_EQ(stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null was replaced";
  EXPECT_TRUE(fs::is_directory(dir + "/adir"));
  EXPECT_TRUE(fs::is_fifo(dir + "/fifo"));
  EXPECT_FALSE(Exists(dir + "/t.csv"));
  EXPECT_FALSE(Exists(dir + "/spec.toml.lock"));
  // A run refused for a bad option leaves no file at all (no database, no lock file).
  const test::CommandResult bad = test::Run(RunCommand(spec, dir + "/new.sqlite", "--threads -5"));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_TRUE(FilesStartingWith(dir, "new.sqlite").empty());
}

// ---- read-only inputs --------------------------------------------------------------------------

// A world-readable copy in a directory only root may write: hash, report, replay and merge work
// for `nobody`, and nothing appears beside the input (no -wal, no -shm), also for an input that
// is rejected and for one with the -wal and -shm of a killed writer.
TEST(ReliabilityCliTest, ReadOnlyInputsWorkWithoutWritePermissionAndLeaveNoWalOrShm) {
  const std::string dir = test::FreshDirectory("reliability_readonly");
  const std::string spec = TinySpec(dir, 2, 1.0);
  ASSERT_EQ(test::Run(RunCommand(spec, dir + "/v.sqlite")).exit_code, 0);
  const std::string hash = Hash(dir + "/v.sqlite");
  const std::string in = dir + "/in";
  const std::string out = dir + "/out";
  fs::create_directory(in);
  fs::create_directory(out);
  fs::copy_file(dir + "/v.sqlite", in + "/v.sqlite");
  test::WriteFile(in + "/foreign.sqlite", "");  // rejected: not an shc database
  {
    sqlite3* wal = nullptr;  // rejected: a WAL-mode SQLite file without the shc application id
    ASSERT_EQ(sqlite3_open((in + "/walmode.sqlite").c_str(), &wal), SQLITE_OK);
    sqlite3_exec(wal, "PRAGMA journal_mode = WAL; CREATE TABLE t (x);", nullptr, nullptr, nullptr);
    sqlite3_close(wal);
  }
  chmod(dir.c_str(), 0755);
  chmod(in.c_str(), 0755);
  chmod(out.c_str(), 0777);
  for (const auto& e : fs::directory_iterator(in)) chmod(e.path().c_str(), 0644);
  const std::string nobody = "setpriv --reuid=nobody --regid=nogroup --clear-groups ";
  const std::string v = in + "/v.sqlite";
  const test::CommandResult h = test::Run(nobody + kShc + " campaign hash " + v);
  EXPECT_EQ(h.exit_code, 0) << h.err;
  EXPECT_EQ(h.out, hash);
  const test::CommandResult report = test::Run(nobody + kShc + " report " + v + " -o " + out + "/r.json --format json");
  EXPECT_EQ(report.exit_code, 0) << report.err;
  const test::CommandResult replay = test::Run(nobody + kShc + " replay " + v + " --flight 1 --arm no_ftc");
  EXPECT_EQ(replay.exit_code, 0) << replay.out << replay.err;
  const test::CommandResult merge = test::Run(nobody + kShc + " campaign merge " + v + " -o " + out + "/m.sqlite");
  EXPECT_EQ(merge.exit_code, 0) << merge.err;
  EXPECT_EQ(merge.out, hash);
  for (const std::string& rejected : {in + "/foreign.sqlite", in + "/walmode.sqlite"}) {
    for (const std::string& command : {kShc + " campaign hash " + rejected,
                                       kShc + " report " + rejected + " -o " + out + "/x.html"}) {
      const test::CommandResult r = test::Run(command);  // as root: the directory is writable
      EXPECT_EQ(r.exit_code, 2) << command;
      EXPECT_NE(r.err.find(rejected + ": "), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("not an shc results database"), std::string::npos) << r.err;
    }
  }
  // As root too (the directory writable): nothing written beside the inputs.
  EXPECT_EQ(test::Run(kShc + " campaign hash " + v).out, hash);
  EXPECT_EQ(test::Run(kShc + " report " + v + " -o " + out + "/r.html").exit_code, 0);
  EXPECT_EQ(test::Run(kShc + " replay " + v + " --flight 0").exit_code, 0);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(in)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"foreign.sqlite", "v.sqlite", "walmode.sqlite"}));

  // The -wal and -shm of a killed writer (committed rows only in the -wal): read by nobody, the
  // rows in the -wal count, and the files are left as they were (not removed, not added to).
  const std::string killed_dir = dir + "/killed";
  fs::create_directory(killed_dir);
  const std::string killed = killed_dir + "/k.sqlite";
  const Child run = Spawn(RunCommand(TinySpec(killed_dir, 30), killed, "--batch-rows 2"), killed_dir + "/run");
  ASSERT_TRUE(WaitFor(run, [&] { return Exists(killed) && Rows(killed) >= 4; })) << run.err();
  kill(run.pid, SIGKILL);
  Wait(run);
  ASSERT_TRUE(Exists(killed + "-wal"));
  const std::int64_t rows = Rows(killed);
  fs::remove(killed_dir + "/run.out");
  fs::remove(killed_dir + "/run.err");
  chmod(killed_dir.c_str(), 0755);
  for (const auto& e : fs::directory_iterator(killed_dir)) chmod(e.path().c_str(), 0644);
  std::vector<std::string> before;
  for (const auto& e : fs::directory_iterator(killed_dir)) before.push_back(e.path().filename().string());
  const test::CommandResult killed_hash = test::Run(nobody + kShc + " campaign hash " + killed);
  EXPECT_EQ(killed_hash.exit_code, 0) << killed_hash.err;
  const test::CommandResult killed_report =
      test::Run(nobody + kShc + " report " + killed + " -o " + out + "/k.json --format json");
  EXPECT_EQ(killed_report.exit_code, 0) << killed_report.err;
  EXPECT_NE(test::ReadAll(out + "/k.json").find("\"flights\": " + std::to_string(rows / 2)), std::string::npos)
      << "rows committed only in the -wal are read (" << rows << " rows)";
  std::vector<std::string> after;
  for (const auto& e : fs::directory_iterator(killed_dir)) after.push_back(e.path().filename().string());
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  EXPECT_EQ(after, before);
}

// ---- tampered databases ------------------------------------------------------------------------

void Exec(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &error);
  EXPECT_EQ(rc, SQLITE_OK) << sql << ": " << (error != nullptr ? error : "");
  sqlite3_free(error);
  sqlite3_close(h);
}

// A file whose schema was edited to drop a NOT NULL holds a NULL there: hash and report refuse it
// (as merge and replay do), naming the row and the column.
TEST(ReliabilityCliTest, NullInANotNullColumnIsRefusedByHashAndReport) {
  const std::string dir = test::FreshDirectory("reliability_null");
  const std::string spec = TinySpec(dir, 2, 1.0);
  const std::string db = dir + "/v.sqlite";
  ASSERT_EQ(test::Run(RunCommand(spec, db)).exit_code, 0);
  Exec(db, "PRAGMA writable_schema = ON; UPDATE sqlite_schema SET sql = replace(sql, "
           "'flight_time_s                 REAL NOT NULL', 'flight_time_s REAL') WHERE name = 'flight';");
  Exec(db, "UPDATE flight SET flight_time_s = NULL WHERE flight_index = 1 AND arm = 'no_ftc'");
  ASSERT_EQ(test::QueryInt(db, "SELECT COUNT(*) FROM flight WHERE flight_time_s IS NULL"), 1);
  const std::string message = "flight (flight_index 1, arm no_ftc): flight_time_s is NULL, but the schema declares it NOT NULL";
  const test::CommandResult hash = test::Run(kShc + " campaign hash " + db);
  EXPECT_EQ(hash.exit_code, 2);
  EXPECT_NE(hash.err.find(db + ": flight: " + message), std::string::npos) << hash.err;
  const test::CommandResult report = test::Run(kShc + " report " + db + " -o " + dir + "/r.html");
  EXPECT_EQ(report.exit_code, 2);
  EXPECT_NE(report.err.find(db + ": flight: " + message), std::string::npos) << report.err;
  EXPECT_FALSE(Exists(dir + "/r.html"));
}

// A corrupt stored design: replay refuses (exit 2, naming the database and the key) instead of
// flying a re-solved design and exiting 0; a campaign run solves it again and says so.
TEST(ReliabilityCliTest, ACorruptStoredDesignIsReportedByReplayAndByARun) {
  const std::string dir = test::FreshDirectory("reliability_design");
  const std::string spec = TinySpec(dir, 3, 2.0, "[controller]\nmode = \"lmi\"\n");
  const std::string db = dir + "/v.sqlite";
  const test::CommandResult run = test::Run(RunCommand(spec, db));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::int64_t healthy = test::QueryInt(db, "SELECT COUNT(*) FROM synthesis WHERE actuator = -1");
  ASSERT_EQ(healthy, 1);
  Exec(db, "UPDATE synthesis SET matrices_json = '{\"key\": 12' WHERE actuator = -1");
  const test::CommandResult replay = test::Run(kShc + " replay " + db + " --flight 0");
  EXPECT_EQ(replay.exit_code, 2) << replay.out << replay.err;
  EXPECT_NE(replay.err.find(db + ": synthesis: " + db + ": synthesis row 'model="), std::string::npos) << replay.err;
  EXPECT_NE(replay.err.find("': matrices_json is corrupt (does not parse): replay cannot fly the design the run stored"),
            std::string::npos)
      << replay.err;
  Exec(db, "DELETE FROM flight WHERE flight_index = 2");
  const test::CommandResult resumed = test::Run(RunCommand(spec, db, "--resume"));
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("warning: " + db + ": synthesis row 'model="), std::string::npos) << resumed.err;
  EXPECT_NE(resumed.err.find("matrices_json is corrupt (does not parse): solved again for this run"), std::string::npos)
      << resumed.err;
}

}  // namespace
}  // namespace shc
