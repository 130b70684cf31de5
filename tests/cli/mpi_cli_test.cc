// End-to-end under OpenMPI: `mpirun -np 3 shc campaign run SPEC --db DB --mpi` gives the content
// hash (and the traces) of the single-process run; --limit then --resume under MPI, and a worker
// rank killed with SIGKILL followed by --resume on another rank count, give it too; bad input
// exits 2 on every rank without a database. Built only with SHC_WITH_MPI (docs/SCALING.md).

#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/background.h"
#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kMpirun = std::string(SHC_MPIEXEC) + " --allow-run-as-root --oversubscribe";
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

// 5 s flights with the LQR controller (no LMI solve): about 10 ms each; traces of failures kept.
std::string WriteSpec(const std::string& dir, int flights) {
  const std::string path = dir + "/spec.toml";
  std::ofstream(path) << "[campaign]\nname = \"mpi\"\nseed = 777\nflights = " << flights
                      << "\ndesign = \"lhs\"\narms = [\"shc\", \"no_ftc\"]\nduration_s = 5.0\nmodel = \"" << kModel
                      << "\"\n[controller]\nmode = \"lqr\"\n"
                         "[fault]\nfault_free_share = 0.2\n"
                         "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"] }\n"
                         "time_s = { dist = \"uniform\", min = 0.5, max = 4.0 }\n"
                         "lambda = { dist = \"uniform\", min = 0.0, max = 1.0 }\n"
                         "bias = { dist = \"uniform\", min = -0.1, max = 0.1 }\n"
                         "[traces]\npolicy = \"failures\"\n";
  return path;
}

std::string Hash(const std::string& db) { return test::CliContentHash(kShc, db); }

std::int64_t Count(const std::string& db, const std::string& sql) { return test::QueryInt(db, sql); }

test::CommandResult RunMpi(int ranks, const std::string& args) {
  return test::Run(kMpirun + " -np " + std::to_string(ranks) + " " + kShc + " campaign run " + args + " --mpi");
}

TEST(MpiCliTest, ThreeRanksGiveTheSingleProcessHashAndTraces) {
  const std::string dir = test::FreshDirectory("mpi_hash");
  const std::string spec = WriteSpec(dir, 24);
  const test::CommandResult one = test::Run(kShc + " campaign run " + spec + " --db " + dir + "/one.sqlite");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const test::CommandResult mpi = RunMpi(3, spec + " --db " + dir + "/a.sqlite");
  ASSERT_EQ(mpi.exit_code, 0) << mpi.err;
  EXPECT_EQ(Count(dir + "/a.sqlite", "SELECT COUNT(*) FROM flight"), 48);
  EXPECT_EQ(Hash(dir + "/a.sqlite"), Hash(dir + "/one.sqlite"));
  EXPECT_GT(Count(dir + "/a.sqlite", "SELECT COUNT(*) FROM trace"), 0);
  EXPECT_EQ(Count(dir + "/a.sqlite", "SELECT COUNT(*) FROM trace"), Count(dir + "/one.sqlite", "SELECT COUNT(*) FROM trace"));
  EXPECT_EQ(Count(dir + "/a.sqlite", "SELECT CAST(TOTAL(value) * 1e6 AS INTEGER) FROM trace"),
            Count(dir + "/one.sqlite", "SELECT CAST(TOTAL(value) * 1e6 AS INTEGER) FROM trace"));
}

TEST(MpiCliTest, LimitThenResumeUnderMpiGiveTheSingleProcessHash) {
  const std::string dir = test::FreshDirectory("mpi_resume");
  const std::string spec = WriteSpec(dir, 24);
  ASSERT_EQ(test::Run(kShc + " campaign run " + spec + " --db " + dir + "/one.sqlite").exit_code, 0);
  const std::string db = dir + "/r.sqlite";
  const test::CommandResult first = RunMpi(3, spec + " --db " + db + " --limit 7");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 14);
  const test::CommandResult rest = RunMpi(2, spec + " --db " + db + " --resume");
  ASSERT_EQ(rest.exit_code, 0) << rest.err;
  EXPECT_NE(rest.err.find("(14 already committed)"), std::string::npos) << rest.err;
  EXPECT_EQ(Hash(db), Hash(dir + "/one.sqlite"));
}

TEST(MpiCliTest, AKilledWorkerRankIsRecoveredByResume) {
  const std::string dir = test::FreshDirectory("mpi_kill");
  const std::string spec = WriteSpec(dir, 200);
  ASSERT_EQ(test::Run(kShc + " campaign run " + spec + " --db " + dir + "/one.sqlite --threads 2").exit_code, 0);
  const std::string db = dir + "/k.sqlite";
  // SIGKILL to rank 2 (found by the OMPI_COMM_WORLD_RANK of mpirun's children) once 40 of the 400
  // rows are committed — an observed event, not a fixed sleep: mpirun ends the job; what rank 0
  // committed stays.
  test::Background run(kMpirun + " -np 3 " + kShc + " campaign run " + spec + " --db " + db + " --mpi --batch-rows 4",
                       dir, "mpirun");
  ASSERT_TRUE(test::WaitFor([&] { return test::CommittedFlightRows(db) >= 40 || run.Finished(); }))
      << "40 rows never committed: " << run.Stderr();
  ASSERT_FALSE(run.Finished()) << "the MPI run ended before 40 rows: " << run.Stderr();
  const std::string kill_rank =
      "for c in $(pgrep -P " + std::to_string(run.pid()) +
      "); do if tr \"\\0\" \"\\n\" < /proc/$c/environ | grep -qx OMPI_COMM_WORLD_RANK=2; then kill -9 $c; echo killed; fi; done";
  const test::CommandResult killer = test::Run("sh -c '" + kill_rank + "'");
  EXPECT_NE(killer.out.find("killed"), std::string::npos) << "no rank 2 among mpirun's children: " << killer.err;
  EXPECT_NE(run.Wait(), 0) << "the job was not aborted";
  const std::int64_t rows = Count(db, "SELECT COUNT(*) FROM flight");
  EXPECT_GE(rows, 40);
  EXPECT_LT(rows, 400) << "the kill landed after the last row";
  const test::CommandResult resumed = RunMpi(2, spec + " --db " + db + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(Count(db, "SELECT COUNT(*) FROM flight"), 400);
  EXPECT_EQ(Hash(db), Hash(dir + "/one.sqlite"));
}

TEST(MpiCliTest, BadInputExitsTwoOnEveryRankWithoutDatabase) {
  const std::string dir = test::FreshDirectory("mpi_bad");
  const std::string spec = WriteSpec(dir, 4);
  const test::CommandResult missing = RunMpi(3, dir + "/missing.toml --db " + dir + "/x.sqlite");
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  const test::CommandResult threads = RunMpi(2, spec + " --db " + dir + "/x.sqlite --threads 2");
  EXPECT_EQ(threads.exit_code, 2);
  EXPECT_NE(threads.err.find("--threads"), std::string::npos) << threads.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.sqlite"));
}

}  // namespace
}  // namespace shc
