// Seed §7.2 on the nonlinear plant through the CLI: path (0,0,0) → (8,8,13) → (20,20,20), sphere
// at (10,10,10) with radius 1, left servo λ = 0.6 at 6.4 s. Writes the figures (SVG) into the
// build tree: tests/scenario/paper-7-2-{fault-free,shc,no_ftc}.svg.

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/common/eigen_types.h"
#include "engine/planning/ellipsoid.h"
#include "tests/support/compare.h"
#include "tests/support/run_command.h"

namespace shc {
namespace {

constexpr double kFaultTime = 6.4;  // [fault] time_s of campaigns/paper-7-2.toml
// Measured 0.70 s with the calibrated threshold (docs/fdd.md §9); hover detection takes 0.14 s.
constexpr double kMaxDetectionDelay = 1.5;
// The scene of campaigns/paper-7-2.toml and IsbpOptions' default safety margin.
const Vector3d kGoal(20.0, 20.0, 20.0);
const Vector3d kObstacleCentre(10.0, 10.0, 10.0);
constexpr double kObstacleRadius = 1.0;
constexpr double kSafetyMargin = 0.2;  // IsbpOptions::safety_margin_m [m]
// The sets file prints %.17g: read back to the last bit; ISBP's own tests of the same
// inclusions use round-off tolerances of this order.
constexpr double kCentreTolerance = 1e-9;  // [m]
constexpr double kSetTolerance = 1e-9;     // on the quadratic form (dimensionless)

// One row of `shc fly --trace`'s FILE.sets.csv (campaign::PlannedSetsCsv).
struct PlannedRow {
  int plan = 0;
  double t_s = 0.0;
  int index = 0;
  Vector3d centre;
  Matrix3d reachable;
  Matrix3d invariant;
};

Matrix3d Symmetric(const std::vector<double>& v, std::size_t at) {
  Matrix3d m;
  m << v[at], v[at + 1], v[at + 2], v[at + 1], v[at + 3], v[at + 4], v[at + 2], v[at + 4], v[at + 5];
  return m;
}

std::vector<PlannedRow> ReadSets(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "plan,t_s,index,cx,cy,cz,r_xx,r_xy,r_xz,r_yy,r_yz,r_zz,ix,iy,iz,s_xx,s_xy,s_xz,s_yy,s_yz,s_zz");
  std::vector<PlannedRow> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ss(line);
    for (std::string field; std::getline(ss, field, ',');) v.push_back(std::stod(field));
    EXPECT_EQ(v.size(), 21u) << line;
    if (v.size() != 21u) continue;
    PlannedRow r;
    r.plan = static_cast<int>(v[0]);
    r.t_s = v[1];
    r.index = static_cast<int>(v[2]);
    r.centre = Vector3d(v[3], v[4], v[5]);
    r.reachable = Symmetric(v, 6);
    r.invariant = Symmetric(v, 15);
    rows.push_back(r);
  }
  return rows;
}

// ISBP's guarantees, read back from the file (engine/planning/isbp.h): consecutive indices,
// the start where asked, the goal last, every step c_k − c_{k−1} inside the ψ = 0 slice of the
// reachable set Sr(D_k), and every invariant-set projection clear of the obstacle by the safety
// margin.
void CheckPlan(const std::vector<PlannedRow>& rows, int plan, const std::optional<Vector3d>& start) {
  std::vector<PlannedRow> p;
  for (const PlannedRow& r : rows) {
    if (r.plan == plan) p.push_back(r);
  }
  ASSERT_GE(p.size(), 2u) << "plan " << plan;
  if (start) {
    EXPECT_LT((p.front().centre - *start).norm(), kCentreTolerance);
  }
  EXPECT_LT((p.back().centre - kGoal).norm(), kCentreTolerance) << "plan " << plan;
  const planning::SphereObstacle obstacle{kObstacleCentre, kObstacleRadius};
  for (std::size_t k = 0; k < p.size(); ++k) {
    EXPECT_EQ(p[k].index, static_cast<int>(k));
    EXPECT_EQ(p[k].t_s, p.front().t_s);
    EXPECT_GE(planning::ObstacleGap(planning::Ellipsoid{p[k].centre, p[k].invariant}, obstacle),
              kSafetyMargin - kCentreTolerance)
        << "plan " << plan << " reference " << k;
    if (k == 0) continue;
    const Vector3d step = p[k].centre - p[k - 1].centre;
    EXPECT_LE(step.dot(p[k].reachable * step), 1.0 + kSetTolerance) << "plan " << plan << " step " << k;
  }
}

nlohmann::json Fly(const std::string& args, const std::string& figure) {
  const std::string out = std::string(SHC_BINARY_DIR) + "/tests/scenario/" + figure;
  const test::CommandResult r = test::Run(std::string(SHC_CLI) + " fly " + test::SourcePath("campaigns/paper-7-2.toml") +
                                          " --json --plot " + out + " " + args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::file_size(out) > 10000) << out;
  return nlohmann::json::parse(r.out);
}

TEST(Paper72Test, FaultFreeFlightReachesTheGoalClearOfTheObstacle) {
  const nlohmann::json j = Fly("--fault none", "paper-7-2-fault-free.svg");
  EXPECT_EQ(j["outcome"], "reached_goal") << j.dump(2);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  // [fdd] threshold is calibrated on this scene's fault-free flights (shc fdd calibrate).
  EXPECT_EQ(j["detected"], false) << j.dump(2);
  EXPECT_EQ(j["false_alarm"], false) << j.dump(2);
}

TEST(Paper72Test, ShcReachesTheGoalAndRePlansBecauseTheReferenceIsUnreachable) {
  const std::string trace = std::string(SHC_BINARY_DIR) + "/tests/scenario/paper-7-2-shc.csv";
  const std::string sets = std::string(SHC_BINARY_DIR) + "/tests/scenario/paper-7-2-shc.sets.csv";
  std::filesystem::remove(sets);
  const nlohmann::json j = Fly("--arm shc --trace " + trace, "paper-7-2-shc.svg");
  EXPECT_EQ(j["outcome"], "reached_goal") << j.dump(2);
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  EXPECT_EQ(j["isolated_actuator"], "left");
  // With the threshold calibrated on the scene (not the hover value, which false-alarms at the
  // first reference steps), the first alarm, the detection and the isolation all follow the fault.
  EXPECT_EQ(j["false_alarm"], false) << j.dump(2);
  EXPECT_EQ(j["detected"], true) << j.dump(2);
  ASSERT_TRUE(j["t_alarm_s"].is_number()) << j.dump(2);
  EXPECT_GE(j["t_alarm_s"].get<double>(), kFaultTime);
  ASSERT_TRUE(j["t_isolate_s"].is_number()) << j.dump(2);
  EXPECT_GT(j["t_isolate_s"].get<double>(), j["t_detect_s"].get<double>());
  ASSERT_TRUE(j["detection_delay_s"].is_number()) << j.dump(2);
  EXPECT_LT(j["detection_delay_s"].get<double>(), kMaxDetectionDelay);
  // The evaluator (seed §6): with the post-fault design the reference being tracked is outside
  // the post-fault reachable set, so ISBP re-plans the rest of the path.
  EXPECT_EQ(j["reference_reachable"], false);
  EXPECT_EQ(j["replanned"], true);

  // --trace wrote the planned references with their sets: the take-off plan and the re-plan.
  const std::vector<PlannedRow> rows = ReadSets(sets);
  CheckPlan(rows, 0, Vector3d::Zero());
  CheckPlan(rows, 1, std::nullopt);
  for (const PlannedRow& r : rows) {
    if (r.plan == 1) {
      EXPECT_GE(r.t_s, kFaultTime) << "re-planned before the fault";
    }
  }
}

TEST(Paper72Test, NoFtcKeepsTheFaultFreeControllerAndItsReferences) {
  // Recorded, not idealised: with the chapter's weights the reachable sets barely shrink at
  // λ = 0.6 (docs/planning.md), so the fault-free controller still reaches the goal here without
  // saturating — unlike the chapter's Fig. 12–13. The test pins what this model does.
  const nlohmann::json j = Fly("--arm no_ftc", "paper-7-2-no_ftc.svg");
  EXPECT_EQ(j["replanned"], false);
  EXPECT_TRUE(j["reference_reachable"].is_null());
  EXPECT_GT(j["min_clearance_m"].get<double>(), 0.0);
  RecordProperty("no_ftc_outcome", j["outcome"].get<std::string>());
  RecordProperty("no_ftc_time_saturated_s", std::to_string(j["time_saturated_s"].get<double>()));
}

}  // namespace
}  // namespace shc
