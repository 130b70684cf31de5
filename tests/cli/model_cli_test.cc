// End-to-end: `shc model ...`, --version/--help, and bad input (exit 2, message, nothing written).

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/compare.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;

TEST(CliTest, VersionNamesTheGitRevision) {
  const test::CommandResult r = test::Run(kShc + " --version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("shc 0."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(git "), std::string::npos) << r.out;
}

TEST(CliTest, LmiSolverRunsOnOneThreadOfOpenBlas) {
  // CSDP's and SLICOT's BLAS calls bind to OpenBLAS (pthreads flavour, thread-safe) running one
  // thread (CMakeLists.txt): ATLAS gave LMI designs that differ between identical processes, the
  // serial flavour corrupted concurrent calls, more BLAS threads would compete with TBB's.
  const test::CommandResult r = test::Run(kShc + " --version");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("blas: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("openblas"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("openblas-pthread"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pthreads, 1 thread)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("atlas"), std::string::npos) << r.out;
}

TEST(CliTest, HelpEverywhereExitsZero) {
  for (const char* args : {"--help", "model --help", "model trim --help", "model linearize --help",
                           "model step --help"}) {
    const test::CommandResult r = test::Run(kShc + " " + args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args << ": " << r.out;
  }
}

TEST(CliTest, LinearizeJsonHasTheDesignModel) {
  const test::CommandResult r = test::Run(kShc + " model linearize --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"].size(), 14u);
  EXPECT_EQ(j["states"][0], "px_m");
  EXPECT_EQ(j["inputs"], nlohmann::json({"left", "right", "back", "tail", "rotor_speed"}));
  EXPECT_EQ(j["outputs"].size(), 4u);
  EXPECT_DOUBLE_EQ(j["Ts"].get<double>(), 0.02);
  for (const char* key : {"delta_col_rad", "delta_lon_rad", "delta_lat_rad", "delta_tail_rad", "phi_rad",
                          "theta_rad", "thrust_n", "rotor_speed_rad_s"}) {
    EXPECT_TRUE(j["trim"].contains(key)) << key;
  }
  EXPECT_EQ(j["A"].size(), 14u);
  EXPECT_EQ(j["A"][0].size(), 14u);
  EXPECT_EQ(j["B"][0].size(), 5u);
  EXPECT_EQ(j["Ad"].size(), 14u);
  EXPECT_EQ(j["Bd"][0].size(), 5u);
  EXPECT_EQ(j["C"].size(), 4u);
  EXPECT_EQ(j["eigenvalues_full"].size(), 16u);
  EXPECT_EQ(j["eigenvalues_design"].size(), 14u);
  EXPECT_EQ(j["eigenvalues_full"][0].size(), 2u);  // [re, im]
}

TEST(CliTest, TrimJsonInForwardFlight) {
  const test::CommandResult r = test::Run(kShc + " model trim --speed 10 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(j["residual_max"].get<double>(), 1e-9);
  EXPECT_LT(j["trim"]["theta_rad"].get<double>(), 0.0);
}

TEST(CliTest, StepWritesATrace) {
  const std::string dir = test::FreshDirectory("step");
  const std::string trace = dir + "/out.csv";
  const test::CommandResult r =
      test::Run(kShc + " model step --input left:0.05@1 --duration 2 --trace " + trace);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(trace);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("t_s,px_m,py_m,pz_m", 0), 0u) << header;
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 101);  // t = 0 and 100 periods of 0.02 s
}

struct BadInput {
  const char* args;
  const char* expected;  // fragment of the message on stderr
};

class CliBadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(CliBadInputTest, ExitsTwoWithAMessageAndWritesNothing) {
  const std::string dir = test::FreshDirectory("bad");
  const std::string trace = dir + "/out.csv";
  std::string args = GetParam().args;
  const auto at = args.find("TRACE");
  if (at != std::string::npos) args.replace(at, 5, trace);
  const test::CommandResult r = test::Run(kShc + " " + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(GetParam().expected), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(trace));
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "nothing half-written";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInputTest,
    ::testing::Values(BadInput{"model trim --speed -1", "--speed"}, BadInput{"model trim --speed 50", "--speed"},
                      BadInput{"model trim --speed abc", "speed"}, BadInput{"model wobble", "wobble"},
                      BadInput{"nonsense", "nonsense"},
                      BadInput{"model step --input left0.05@1 --trace TRACE", "--input"},
                      BadInput{"model step --input elevator:0.05@1 --trace TRACE", "ACTUATOR"},
                      BadInput{"model step --input left:0.05@-1 --trace TRACE", "TIME"},
                      BadInput{"model step --duration 0 --trace TRACE", "--duration"},
                      BadInput{"model trim --model /nonexistent.toml", "/nonexistent.toml"}));

TEST(CliTest, MalformedModelFileNamesFileLineAndKeyAndWritesNothing) {
  const std::string dir = test::FreshDirectory("malformed_model");
  std::ifstream in(test::SourcePath("campaigns/models/xcell60.toml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("chord_m = 0.058"), 15, "chord_m = -0.058");
  const std::string model = dir + "/bad.toml";
  std::ofstream(model) << text;
  const std::string trace = dir + "/out.csv";
  const test::CommandResult r =
      test::Run(kShc + " model step --model " + model + " --input left:0.05@1 --trace " + trace);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(model + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("main_rotor.chord_m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("must be > 0"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(trace));
}

}  // namespace
}  // namespace shc
