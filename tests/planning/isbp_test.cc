#include "engine/planning/isbp.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/control/controller_library.h"

namespace shc::planning {
namespace {

// Containment of consecutive references in the reachable set: the leg certificate (isbp.h (1))
// is exact up to the round-off of the closed-form segment intersection.
constexpr double kContainmentTolerance = 1e-9;

// One library for the whole file: a design is solved once per bucket (≈ 1 s each).
class IsbpTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    library_ = new control::ControllerLibrary(
        control::MakeHoverDesignBasis(model::HeliParameters{}));
  }
  static void TearDownTestSuite() {
    delete library_;
    library_ = nullptr;
  }
  static control::ControllerLibrary* library_;
};
control::ControllerLibrary* IsbpTest::library_ = nullptr;

// Every leg satisfies the certificate of isbp.h: the jump lies in the leg design's
// reachable slice, and the invariant-set projection clears every obstacle by the margin.
void ExpectCertifiedLegs(const IsbpPlan& plan, const std::vector<SphereObstacle>& obstacles,
                         const IsbpOptions& options) {
  ASSERT_FALSE(plan.references.empty());
  for (std::size_t k = 0; k < plan.references.size(); ++k) {
    const IsbpReference& r = plan.references[k];
    ASSERT_TRUE(r.design && r.design->ok());
    EXPECT_GE(MinObstacleGap(r.invariant_projection, obstacles), options.safety_margin_m)
        << "reference " << k;
    for (const SphereObstacle& o : obstacles) {
      EXPECT_GE(ObstacleGapBound(r.invariant_projection, o), -o.radius);
    }
    if (k == 0) continue;
    const Ellipsoid leg{plan.references[k - 1].centre, r.reachable_slice.shape};
    EXPECT_LE(leg.Value(r.centre), 1.0 + kContainmentTolerance) << "reference " << k;
    EXPECT_GT(r.path_parameter, plan.references[k - 1].path_parameter);
  }
}

TEST_F(IsbpTest, ChapterSceneReachesGoalClearOfTheObstacle) {
  // GIVEN the seed §7.2 scene
  const Polyline path({Vector3d(0, 0, 0), Vector3d(8, 8, 13), Vector3d(20, 20, 20)});
  const std::vector<SphereObstacle> obstacles{{Vector3d(10, 10, 10), 1.0}};
  const IsbpOptions options;
  // WHEN ISBP plans the fault-free reference sequence
  const int solves_before = library_->num_solves();
  const IsbpPlan plan = PlanIsbp(path, obstacles, *library_, control::DesignRequest{}, options);
  // THEN it reaches the goal and every leg is certified
  ASSERT_EQ(plan.outcome, IsbpOutcome::kReachedGoal) << plan.message;
  EXPECT_TRUE(plan.references.back().centre.isApprox(path.goal()));
  ExpectCertifiedLegs(plan, obstacles, options);
  EXPECT_GT(plan.min_obstacle_gap_m, options.safety_margin_m);
  std::printf("chapter scene: %zu references, %d design requests, %d solves, min gap %.3f m\n",
              plan.references.size(), plan.num_design_requests,
              library_->num_solves() - solves_before, plan.min_obstacle_gap_m);
}

TEST_F(IsbpTest, PostFaultPlanNeedsAtLeastAsManyReferences) {
  const Polyline path({Vector3d(0, 0, 0), Vector3d(8, 8, 13), Vector3d(20, 20, 20)});
  const std::vector<SphereObstacle> obstacles{{Vector3d(10, 10, 10), 1.0}};
  const IsbpPlan healthy = PlanIsbp(path, obstacles, *library_, control::DesignRequest{});
  control::DesignRequest fault;
  fault.actuator = 0;
  fault.effectiveness = 0.6;
  const IsbpPlan faulty = PlanIsbp(path, obstacles, *library_, fault);
  ASSERT_EQ(faulty.outcome, IsbpOutcome::kReachedGoal) << faulty.message;
  ExpectCertifiedLegs(faulty, obstacles, IsbpOptions{});
  EXPECT_GE(faulty.references.size(), healthy.references.size());
  std::printf("post-fault (left 0.6): %zu references (healthy %zu)\n", faulty.references.size(),
              healthy.references.size());
}

TEST_F(IsbpTest, ObstacleNearThePathActivatesTheorem3) {
  // GIVEN a straight path passing 0.9 m from the surface of a sphere: the clearance
  // (0.9 - 0.5 design margin) is below the ≈ 2 m position extent of the free design
  const Polyline path({Vector3d(8, 0, 0), Vector3d(12, 0, 0)});
  const std::vector<SphereObstacle> obstacles{{Vector3d(10, 1.9, 0), 1.0}};
  const IsbpOptions options;
  const IsbpPlan plan = PlanIsbp(path, obstacles, *library_, control::DesignRequest{}, options);
  ASSERT_EQ(plan.outcome, IsbpOutcome::kReachedGoal) << plan.message;
  ExpectCertifiedLegs(plan, obstacles, options);
  int active = 0;
  for (const IsbpReference& r : plan.references) active += r.design->obstacle_active ? 1 : 0;
  EXPECT_GT(active, 0);
  std::printf("near obstacle: %zu references, %d with a binding obstacle block, min gap %.3f m\n",
              plan.references.size(), active, plan.min_obstacle_gap_m);
}

TEST_F(IsbpTest, PathThroughAnObstacleEndsWithoutProgressNotALoop) {
  const Polyline path({Vector3d(0, 0, 0), Vector3d(10, 0, 0)});
  const std::vector<SphereObstacle> obstacles{{Vector3d(5, 0, 0), 1.0}};
  const IsbpPlan plan = PlanIsbp(path, obstacles, *library_, control::DesignRequest{});
  EXPECT_EQ(plan.outcome, IsbpOutcome::kNoProgress) << plan.message;
  EXPECT_LT(plan.references.back().path_parameter, 4.0);
}

TEST_F(IsbpTest, CapOnReferencesIsAnOutcome) {
  const Polyline path({Vector3d(0, 0, 0), Vector3d(30, 0, 0)});
  IsbpOptions options;
  options.max_centres = 3;
  const IsbpPlan plan = PlanIsbp(path, {}, *library_, control::DesignRequest{}, options);
  EXPECT_EQ(plan.outcome, IsbpOutcome::kTooManyCentres);
  EXPECT_EQ(plan.references.size(), 3u);
}

}  // namespace
}  // namespace shc::planning
