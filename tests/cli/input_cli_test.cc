// End-to-end: hostile input (issue 16, items 3, 5, 6 and 9) — each case with the exit code and the
// message it gives now. Parsing cannot crash (size and depth limits before toml++), `check` refuses
// what `run` could not fly, the work is bounded by what is flown (--limit of a 2³¹-flight campaign,
// a signal at any moment), and command-line integers are read whole.

#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/background.h"
#include "tests/support/cli_db.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

// A short campaign (0.5 s flights, about a millisecond each), LHS with a Choice over actuators.
std::string Spec(const std::string& flights = "8", const std::string& actuator_weights = "",
                 const std::string& extra = "") {
  return "[campaign]\nname = \"input\"\nseed = 99\nflights = " + flights +
         "\ndesign = \"lhs\"\narms = [\"no_ftc\"]\nduration_s = 0.5\nmodel = \"" + kModel +
         "\"\n[controller]\nmode = \"lqr\"\n[fault]\nfault_free_share = 0.0\n"
         "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"]" + actuator_weights +
         " }\ntime_s = { dist = \"uniform\", min = 0.1, max = 0.4 }\nlambda = 0.5\n" + extra;
}

class InputCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::FreshDirectory("input_cli"); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  // `campaign check` and `campaign run` of `text`: both exit 2 with `message`, and no database.
  void ExpectRejected(const std::string& text, const std::string& message) {
    test::WriteFile(Path("s.toml"), text);
    const test::CommandResult check = test::Run(kShc + " campaign check " + Path("s.toml"));
    EXPECT_EQ(check.exit_code, 2) << check.err;
    EXPECT_NE(check.err.find(message), std::string::npos) << check.err;
    const test::CommandResult run = test::Run(kShc + " campaign run " + Path("s.toml") + " --db " + Path("r.sqlite"));
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_NE(run.err.find(message), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(Path("r.sqlite")));
  }
  std::string dir_;
};

// ---- item 3: parsing that cannot crash ---------------------------------------------------------

std::string DottedKey(int segments) {
  std::string key = "a";
  for (int i = 1; i < segments; ++i) key += ".a";
  return key;
}

TEST_F(InputCli, FiftyThousandDottedSegmentsAreRefusedNotACrash) {
  // toml++ 3.3.0 overflowed the stack here (exit 139); now the limit is met first, with a position.
  ExpectRejected(Spec() + DottedKey(50000) + " = 1\n",
                 "s.toml:16:128: document too deep: more than 64 dotted segments in one key (a limit checked "
                 "before parsing)");
  // A table header counts the same way.
  ExpectRejected(Spec() + "[" + DottedKey(50000) + "]\n", "more than 64 dotted segments in one key");
  // Dots in strings and decimal points are not key segments.
  test::WriteFile(Path("ok.toml"), Spec() + "# " + std::string(200, '.') + "\n");
  EXPECT_EQ(test::Run(kShc + " campaign check " + Path("ok.toml")).exit_code, 0);
}

TEST_F(InputCli, DeepNestingAndHugeFilesAreRefused) {
  ExpectRejected(Spec() + "x = " + std::string(100000, '[') + "\n", "more than 64 nested arrays or inline tables");
  ExpectRejected(Spec() + "x = " + std::string(1000, '{') + "\n", "more than 64 nested arrays or inline tables");
  ExpectRejected(Spec() + "# " + std::string(std::size_t{2} << 20, 'x') + "\n", "file too large");
}

TEST_F(InputCli, TheLimitsGuardModelFilesAndTrainingSpecsToo) {
  // A model file with a deep key, named by a spec.
  std::ifstream in(kModel);
  std::string model((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  test::WriteFile(Path("deep_model.toml"), model + DottedKey(50000) + " = 1\n");
  std::string spec = Spec();
  spec.replace(spec.find(kModel), kModel.size(), Path("deep_model.toml"));
  test::WriteFile(Path("s.toml"), spec);
  const test::CommandResult check = test::Run(kShc + " campaign check " + Path("s.toml"));
  EXPECT_EQ(check.exit_code, 2) << check.err;
  EXPECT_NE(check.err.find("deep_model.toml:"), std::string::npos) << check.err;
  EXPECT_NE(check.err.find("dotted segments"), std::string::npos) << check.err;
  // `shc model trim --model` reads the same file.
  const test::CommandResult trim = test::Run(kShc + " model trim --model " + Path("deep_model.toml"));
  EXPECT_EQ(trim.exit_code, 2) << trim.err;
  EXPECT_NE(trim.err.find("dotted segments"), std::string::npos) << trim.err;
  // An LNN training spec.
  test::WriteFile(Path("train.toml"), DottedKey(50000) + " = 1\n");
  const test::CommandResult train = test::Run(kShc + " lnn train " + Path("train.toml") + " -o " + Path("w.json"));
  EXPECT_EQ(train.exit_code, 2) << train.err;
  EXPECT_NE(train.err.find("dotted segments"), std::string::npos) << train.err;
  EXPECT_FALSE(std::filesystem::exists(Path("w.json")));
}

// ---- item 5: check refuses specs that cannot run -----------------------------------------------

TEST_F(InputCli, CoincidentPathNodesAreRefusedWithTheirPosition) {
  // Before: `check` passed and every row of `run` ended as `error`.
  ExpectRejected(Spec() + "[scene]\npath = [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], [5.0, 0.0, 0.0]]\n",
                 "s.toml:17:43: scene.path[2]: must be at least 0.001 m from path[1] (consecutive nodes coincide)");
}

TEST_F(InputCli, HugeChoiceWeightsAreSummedWithoutOverflow) {
  // Weights of 1e308 used to overflow their sum (every faulty flight on one actuator). They are
  // now scaled by a power of two before summing: the split is that of equal weights, exactly.
  test::WriteFile(Path("big.toml"), Spec("16", ", weights = [1e308, 1e308, 1e308, 1e308]"));
  test::WriteFile(Path("one.toml"), Spec("16", ", weights = [1, 1, 1, 1]"));
  ASSERT_EQ(test::Run(kShc + " campaign run " + Path("big.toml") + " --db " + Path("big.sqlite")).exit_code, 0);
  ASSERT_EQ(test::Run(kShc + " campaign run " + Path("one.toml") + " --db " + Path("one.sqlite")).exit_code, 0);
  for (int actuator = 0; actuator < 4; ++actuator) {
    const std::string q = "SELECT COUNT(*) FROM flight WHERE fault_actuator = " + std::to_string(actuator);
    EXPECT_EQ(test::QueryInt(Path("big.sqlite"), q), 4) << "actuator " << actuator;
    EXPECT_EQ(test::QueryInt(Path("one.sqlite"), q), 4) << "actuator " << actuator;
  }
}

TEST_F(InputCli, SubnormalChoiceWeightsAreRefused) {
  ExpectRejected(Spec("8", ", weights = [5e-324, 1e-323, 1.0, 1.0]"),
                 "fault.actuator.weights: weight 0 must be 0 or >= 2.2250738585072014e-308 (got the subnormal 5e-324");
}

TEST_F(InputCli, AFaultThatNeverStartsIsRefusedByFly) {
  test::WriteFile(Path("s.toml"), Spec());
  for (const char* fault : {"left:0.5@1e9", "left:0.5@inf", "left:0.5@nan", "left:0.5@0.5", "left:nan@0.2"}) {
    const test::CommandResult r = test::Run(kShc + " fly " + Path("s.toml") + " --fault " + fault);
    EXPECT_EQ(r.exit_code, 2) << fault << ": " << r.err;
    EXPECT_NE(r.err.find("--fault: must be ACTUATOR:LAMBDA@TIME[,bias=B]"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("TIME in [0, 0.5) s"), std::string::npos) << r.err;
  }
  EXPECT_EQ(test::Run(kShc + " fly " + Path("s.toml") + " --fault left:0.5@0.499").exit_code, 0);
}

TEST_F(InputCli, CheckSamplesEveryFlightWithoutFlying) {
  test::WriteFile(Path("s.toml"), Spec("1000"));
  const test::CommandResult r = test::Run(kShc + " campaign check " + Path("s.toml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("flights 0..999 sampled without flying"), std::string::npos) << r.err;
}

// ---- item 6: memory and time bounded by what is flown ------------------------------------------

constexpr const char* kMaxFlights = "2147483648";  // 2³¹, the largest campaign a spec may name

TEST_F(InputCli, LimitOneOfTheLargestCampaignFliesOneFlightInBoundedMemory) {
  // Before: the LHS and strata tables of 2³¹ flights were built first (8.4 GB after 43 s). Now the
  // permutations are hashed beyond 2²⁰ flights; under a 1 GB address-space limit it takes seconds.
  test::WriteFile(Path("s.toml"), Spec(kMaxFlights));
  const auto start = std::chrono::steady_clock::now();
  const test::CommandResult r = test::Run("ulimit -v 1000000; " + kShc + " campaign run " + Path("s.toml") +
                                          " --db " + Path("r.sqlite") + " --limit 1 --threads 1");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(s, 30.0);
  EXPECT_EQ(test::QueryInt(Path("r.sqlite"), "SELECT COUNT(*) FROM flight"), 1);
  // The last of 2³¹ − 1 shards (--shard takes 32-bit integers) holds flights 2³¹ − 2 only.
  const test::CommandResult shard = test::Run("ulimit -v 1000000; " + kShc + " campaign run " + Path("s.toml") +
                                              " --db " + Path("shard.sqlite") +
                                              " --shard 2147483647/2147483647 --threads 1");
  ASSERT_EQ(shard.exit_code, 0) << shard.err;
  EXPECT_EQ(test::QueryInt(Path("shard.sqlite"), "SELECT COUNT(*) FROM flight"), 1);
  EXPECT_EQ(test::QueryInt(Path("shard.sqlite"), "SELECT MAX(flight_index) FROM flight"), 2147483646);
}

TEST_F(InputCli, SigtermStopsTheLargestCampaignWithinSeconds) {
  // Before: the 2³¹ - k tasks left were each scheduled just to return (tens of seconds).
  test::WriteFile(Path("s.toml"), Spec(kMaxFlights));
  test::Background run(kShc + " campaign run " + Path("s.toml") + " --db " + Path("r.sqlite") +
                           " --threads 2 --batch-rows 1",
                       dir_, "sigterm");
  ASSERT_TRUE(test::WaitFor([&] { return test::CommittedFlightRows(Path("r.sqlite")) >= 1 || run.Finished(); }));
  ASSERT_FALSE(run.Finished()) << run.Stderr();
  const test::Background::Stopped stopped = run.SignalAndWait(SIGTERM);
  EXPECT_EQ(stopped.code, 130) << run.Stderr();
  EXPECT_LT(stopped.seconds, 3.0) << "SIGTERM honoured after " << stopped.seconds << " s";
  EXPECT_NE(run.Stderr().find("--resume"), std::string::npos) << run.Stderr();
}

// ---- item 9: command-line integers --------------------------------------------------------------

TEST_F(InputCli, LimitZeroIsRefused) {
  // Before: --limit 0 ran every flight. A run of no flight is refused (exit 2, no database): leave
  // --limit out to fly them all.
  test::WriteFile(Path("s.toml"), Spec());
  for (const char* limit : {"0", "-5", "1e3", "9", ""}) {
    const test::CommandResult r = test::Run(kShc + " campaign run " + Path("s.toml") + " --db " + Path("r.sqlite") +
                                            " --limit '" + limit + "'");
    EXPECT_EQ(r.exit_code, 2) << limit << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(Path("r.sqlite"))) << limit;
  }
  const test::CommandResult zero = test::Run(kShc + " campaign run " + Path("s.toml") + " --db " + Path("r.sqlite") +
                                             " --limit 0");
  EXPECT_NE(zero.err.find("--limit: must be an integer in [1, 9223372036854775807] written in decimal digits (got '0')"),
            std::string::npos) << zero.err;
  const test::CommandResult nine = test::Run(kShc + " campaign run " + Path("s.toml") + " --db " + Path("r.sqlite") +
                                             " --limit 9");
  EXPECT_NE(nine.err.find("--limit: must be in [1, 8] (got 9)"), std::string::npos) << nine.err;
}

TEST_F(InputCli, BatchRowsMustBePositive) {
  test::WriteFile(Path("s.toml"), Spec());
  for (const char* rows : {"-1", "0", "1e3", "18446744073709551615"}) {
    const test::CommandResult r = test::Run(kShc + " campaign run " + Path("s.toml") + " --db " + Path("r.sqlite") +
                                            " --batch-rows " + rows);
    EXPECT_EQ(r.exit_code, 2) << rows << ": " << r.err;
    EXPECT_NE(r.err.find("--batch-rows: must be an integer in [1, 1000000]"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(Path("r.sqlite"))) << rows;
  }
}

TEST_F(InputCli, SeedsAreReadWholeNeverWrapped) {
  // Before: -1, 2^64 and 1e23 all became 18446744073709551615.
  test::WriteFile(Path("s.toml"), Spec());
  for (const char* seed : {"-1", "18446744073709551616", "1e23", "0x10", "+5", "12abc"}) {
    const test::CommandResult r = test::Run(kShc + " fly " + Path("s.toml") + " --seed " + seed);
    EXPECT_EQ(r.exit_code, 2) << seed << ": " << r.err;
    EXPECT_NE(r.err.find(std::string("--seed: must be an integer in [0, 18446744073709551615] written in decimal "
                                     "digits (got '") + seed + "')"),
              std::string::npos) << r.err;
  }
  const test::CommandResult max = test::Run(kShc + " fly " + Path("s.toml") + " --seed 18446744073709551615");
  EXPECT_EQ(max.exit_code, 0) << max.err;
  EXPECT_NE(max.out.find("seed 18446744073709551615"), std::string::npos) << max.out;
}

TEST_F(InputCli, CalibrateOptionsHaveNoSentinelValues) {
  // Before: -1 and nan meant "not given", so `--margin nan` silently calibrated with 1.25.
  test::WriteFile(Path("s.toml"), Spec());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--margin nan", "--margin: must be in [1, 1e6]"},
      {"--false-alarm nan", "--false-alarm: must be in (0, 1)"},
      {"--duration nan", "--duration: must be in (0, 3600] s"},
      {"--flights -1", "--flights: must be in [1, 100000]"}};
  for (const auto& [option, message] : cases) {
    const test::CommandResult r = test::Run(kShc + " fdd calibrate " + Path("s.toml") + " " + option);
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace shc
