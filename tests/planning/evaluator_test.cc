#include "engine/planning/evaluator.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/planning/isbp.h"
#include "tests/support/compare.h"

namespace shc::planning {
namespace {

// SLSQP with the feasibility repair lands within this of the boundary value 1.
constexpr double kBoundary = 1e-6;
// Position agreement with the closed forms [m]: the constraint is met to 1e-6 in value,
// i.e. ~1e-6 of a semi-axis of ≈ 1 m.
constexpr double kPosition = 1e-5;

MatrixXd ReachableShape() {
  // A reachable set like the helicopter's: semi-axes ≈ 0.9 m, slightly coupled with ψ.
  MatrixXd Qr(4, 4);
  Qr << 1.09, 0.0, 0.0, 0.002, 0.0, 1.21, 0.01, 0.04, 0.0, 0.01, 1.04, -0.04, 0.002, 0.04,
      -0.04, 0.95;
  return Qr;
}

TEST(EvaluatorTest, FlagsStateOutsideTheSafetyRegionAndUnreachableReference) {
  const Polyline path({Vector3d(0, 0, 0), Vector3d(10, 0, 0)});
  const MatrixXd P = 0.25 * MatrixXd::Identity(6, 6);  // S = ball of radius 2
  VectorXd inside = VectorXd::Zero(6);
  inside(1) = 1.9;
  VectorXd outside = VectorXd::Zero(6);
  outside(1) = 2.1;
  const Vector4d centre(1, 0, 0, 0);
  const Vector4d near(1.5, 0, 0, 0), far(4, 0, 0, 0);
  const Evaluation ok = Evaluate(inside, P, ReachableShape(), centre, near, path);
  EXPECT_TRUE(ok.in_safety_region);
  EXPECT_TRUE(ok.reference_reachable);
  EXPECT_FALSE(ok.replanned);
  const Evaluation bad = Evaluate(outside, P, ReachableShape(), centre, far, path);
  EXPECT_FALSE(bad.in_safety_region);
  EXPECT_NEAR(bad.safety_value, 2.1 * 2.1 / 4, 1e-12);
  EXPECT_FALSE(bad.reference_reachable);
  ASSERT_TRUE(bad.replanned);
  // The new reference is on the path, inside Sr, on its boundary, and makes progress.
  const ReferenceProjection& r = bad.new_reference;
  EXPECT_GT(r.nlopt_result, 0);
  EXPECT_TRUE(r.on_boundary);
  EXPECT_LE(r.value, 1.0);
  EXPECT_NEAR(r.value, 1.0, kBoundary);
  EXPECT_GT(r.path_parameter, 1.0);
  EXPECT_LT(r.path_parameter, 4.0);
  // It equals the closed-form first exit of the path from the ψ = 0 slice.
  const Ellipsoid slice{centre.head<3>(), SlicedShape(ReachableShape())};
  EXPECT_NEAR(r.path_parameter, FirstExit(path, slice, 1.0), kPosition);
}

TEST(EvaluatorTest, OnPathProjectionFollowsAPolylineAcrossANode) {
  // The node (1.3, 0, 0) lies inside Sr: the optimum is on the second segment.
  const Polyline path({Vector3d(0, 0, 0), Vector3d(1.3, 0, 0), Vector3d(1.3, 5, 0)});
  const Vector4d centre(1.0, 0, 0, 0);
  const ReferenceProjection r =
      ProjectOntoReachableSet(ReachableShape(), centre, path, path.Length());
  EXPECT_NEAR(r.value, 1.0, kBoundary);
  EXPECT_GT(r.path_parameter, 1.3);
  const Ellipsoid slice{centre.head<3>(), SlicedShape(ReachableShape())};
  EXPECT_NEAR(r.path_parameter, FirstExit(path, slice, 1.0), kPosition);
}

TEST(EvaluatorTest, OffPathProjectionMatchesTheSupportPoint) {
  const Polyline path({Vector3d(0, 0, 0), Vector3d(10, 10, 0)});
  const Vector4d centre(2, 2, 0, 0);
  EvaluatorOptions options;
  options.mode = ProjectionMode::kOffPath;
  const ReferenceProjection r =
      ProjectOntoReachableSet(ReachableShape(), centre, path, path.Length(), options);
  // Closed form: maximiser of τ'(r - c) on {(r - c)' M (r - c) <= 1}, M the ψ = 0 slice.
  const Matrix3d M = SlicedShape(ReachableShape());
  const Vector3d tau = path.Tangent(0);
  const Vector3d minv_tau = M.ldlt().solve(tau);
  const Vector3d expected = centre.head<3>() + minv_tau / std::sqrt(tau.dot(minv_tau));
  EXPECT_GT(r.nlopt_result, 0);
  EXPECT_NEAR(r.value, 1.0, kBoundary);
  EXPECT_TRUE(test::CompareMatrices(r.reference.head<3>(), expected, kPosition));
}

TEST(EvaluatorTest, ReachableReferenceBeyondTheBoundIsNotMoved) {
  // If the whole remaining path is in Sr, the result is the bound itself (the goal).
  const Polyline path({Vector3d(0, 0, 0), Vector3d(0.5, 0, 0)});
  const ReferenceProjection r =
      ProjectOntoReachableSet(ReachableShape(), Vector4d(0.2, 0, 0, 0), path, path.Length());
  EXPECT_NEAR(r.path_parameter, 0.5, kPosition);
  EXPECT_LT(r.value, 1.0);
  EXPECT_FALSE(r.on_boundary);
}

}  // namespace
}  // namespace shc::planning
