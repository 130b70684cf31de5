#include "engine/planning/ellipsoid.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/support/compare.h"

namespace shc::planning {
namespace {

// Closed forms are evaluated with a few dense solves: round-off of order 1e-15 · condition.
constexpr double kClosedForm = 1e-10;
// The secular-equation bisection converges to round-off of the distance.
constexpr double kDistance = 1e-9;

Matrix3d Rotation() {
  return Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
}

TEST(EllipsoidTest, ProjectionOfABlockDiagonalSetIsItsPositionBlock) {
  // P = diag(Pp, Po): the projection and the slice are both Pp.
  MatrixXd P = MatrixXd::Zero(5, 5);
  const Matrix3d R = Rotation();
  const Matrix3d Pp = R * Vector3d(1, 4, 9).asDiagonal() * R.transpose();
  P.topLeftCorner(3, 3) = Pp;
  P.bottomRightCorner(2, 2) << 2, 0.5, 0.5, 3;
  EXPECT_TRUE(test::CompareMatrices(ProjectedShape(P), Pp, kClosedForm));
  EXPECT_TRUE(test::CompareMatrices(SlicedShape(P), Pp, kClosedForm));
}

TEST(EllipsoidTest, ProjectionIsSchurComplementAndContainsTheSlice) {
  // 4-D ellipsoid with coupling: projection shape = Schur complement P_pp - P_po P_oo^-1 P_op.
  Eigen::Matrix4d A;
  A << 2, 0.3, -0.2, 0.5, 0.3, 1.5, 0.1, -0.4, -0.2, 0.1, 1.0, 0.2, 0.5, -0.4, 0.2, 0.8;
  const MatrixXd P = A * A.transpose();
  const Matrix3d schur = P.topLeftCorner(3, 3) -
                         P.topRightCorner(3, 1) * P.topRightCorner(3, 1).transpose() / P(3, 3);
  EXPECT_TRUE(test::CompareMatrices(ProjectedShape(P), schur, kClosedForm));
  // The slice lies inside the projection: slice shape >= projection shape.
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(SlicedShape(P) - ProjectedShape(P));
  EXPECT_GE(eig.eigenvalues().minCoeff(), -kClosedForm);
  // Support function: the extent along u equals max of u'x over the 4-D set = sqrt(u'Pinv u).
  const Vector3d u = Vector3d(1, -2, 0.5).normalized();
  const Ellipsoid e{Vector3d::Zero(), ProjectedShape(P)};
  const VectorXd u4 = (VectorXd(4) << u, 0).finished();
  EXPECT_NEAR(e.Extent(u), std::sqrt(u4.dot(P.ldlt().solve(u4))), kClosedForm);
}

TEST(EllipsoidTest, SegmentThroughASphereHitsAtTheClosedFormParameters) {
  // Unit sphere about (1, 0, 0), segment from (-1, 0, 0) to (3, 0, 0): inside for x in [0, 2],
  // i.e. t in [0.25, 0.75].
  const Ellipsoid e{Vector3d(1, 0, 0), Matrix3d::Identity()};
  const auto in = IntersectSegment(e, Vector3d(-1, 0, 0), Vector3d(3, 0, 0));
  ASSERT_TRUE(in.has_value());
  EXPECT_NEAR(in->t_in, 0.25, kClosedForm);
  EXPECT_NEAR(in->t_out, 0.75, kClosedForm);
  // Axis-aligned ellipsoid, semi-axes (2, 1, 0.5), segment from the centre along z: exits at
  // z = 0.5, t = 0.5 / 4.
  const Ellipsoid f{Vector3d::Zero(), Vector3d(0.25, 1, 4).asDiagonal()};
  const auto out = IntersectSegment(f, Vector3d::Zero(), Vector3d(0, 0, 4));
  ASSERT_TRUE(out.has_value());
  EXPECT_NEAR(out->t_in, 0.0, kClosedForm);
  EXPECT_NEAR(out->t_out, 0.125, kClosedForm);
  // A miss and a segment ending before the set.
  EXPECT_FALSE(IntersectSegment(e, Vector3d(-1, 2, 0), Vector3d(3, 2, 0)).has_value());
  EXPECT_FALSE(IntersectSegment(e, Vector3d(-3, 0, 0), Vector3d(-1, 0, 0)).has_value());
  EXPECT_EQ(e.SemiAxes(), Vector3d(1, 1, 1));
  EXPECT_TRUE(test::CompareMatrices(f.SemiAxes(), Vector3d(0.5, 1, 2), kClosedForm));
}

TEST(EllipsoidTest, DistanceAndObstacleGapAgainstClosedForms) {
  // Sphere of radius 2: distance from a point at 5 is 3; on a principal axis of an
  // ellipsoid the distance is the coordinate minus the semi-axis.
  const Ellipsoid ball{Vector3d(1, 1, 1), 0.25 * Matrix3d::Identity()};
  EXPECT_NEAR(DistanceToPoint(ball, Vector3d(1, 6, 1)), 3.0, kDistance);
  EXPECT_EQ(DistanceToPoint(ball, Vector3d(1, 2, 1)), 0.0);
  const Matrix3d R = Rotation();
  const Ellipsoid e{Vector3d(0, 0, 1), R * Vector3d(0.25, 1, 4).asDiagonal() * R.transpose()};
  const Vector3d on_long_axis = e.centre + 5.0 * R.col(0);   // semi-axis 2
  const Vector3d on_short_axis = e.centre + 3.0 * R.col(2);  // semi-axis 0.5
  EXPECT_NEAR(DistanceToPoint(e, on_long_axis), 3.0, kDistance);
  EXPECT_NEAR(DistanceToPoint(e, on_short_axis), 2.5, kDistance);
  // Exact gap >= the support-function bound, equal on a principal axis.
  const SphereObstacle o{on_short_axis, 1.0};
  EXPECT_NEAR(ObstacleGap(e, o), 1.5, kDistance);
  EXPECT_NEAR(ObstacleGapBound(e, o), 1.5, kDistance);
  const SphereObstacle off{e.centre + Vector3d(2.5, -1.5, 2.0), 0.3};
  EXPECT_GE(ObstacleGap(e, off) + kDistance, ObstacleGapBound(e, off));
  EXPECT_NEAR(SurfaceDistance(Vector3d(3, 0, 0), SphereObstacle{Vector3d::Zero(), 1.0}), 2.0,
              kClosedForm);
}


TEST(EllipsoidTest, ProjectionOutlineIsTheShadowOnEachPlane) {
  // The outline's support along an in-plane direction u is max_k u'(q_k - c) = Extent(u) up to
  // the polygon's factor cos(π/n); every q_k is on the projected ellipse, and the outline of a
  // sphere is its circle.
  constexpr int kPoints = 720;
  const double polygon_factor = std::cos(M_PI / kPoints);
  const Matrix3d R = Rotation();
  const Ellipsoid e{Vector3d(1, -2, 3), R * Vector3d(0.25, 1, 4).asDiagonal() * R.transpose()};
  const Matrix3d inverse = e.shape.inverse();
  for (const auto& [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    const std::vector<Eigen::Vector2d> outline = ProjectionOutline(e, i, j, kPoints);
    ASSERT_EQ(outline.size(), static_cast<std::size_t>(kPoints));
    Eigen::Matrix2d projected;
    projected << inverse(i, i), inverse(i, j), inverse(j, i), inverse(j, j);
    const Eigen::Matrix2d shape = projected.inverse();
    const Eigen::Vector2d c(e.centre(i), e.centre(j));
    for (const Eigen::Vector2d& q : outline) EXPECT_NEAR((q - c).dot(shape * (q - c)), 1.0, kClosedForm);
    for (int a = 0; a < 12; ++a) {
      const double phi = 2.0 * M_PI * (a + 0.3) / 12.0;
      Vector3d u = Vector3d::Zero();
      u(i) = std::cos(phi);
      u(j) = std::sin(phi);
      double support = -1.0;
      for (const Eigen::Vector2d& q : outline) support = std::max(support, u(i) * (q - c)(0) + u(j) * (q - c)(1));
      const double extent = e.Extent(u);
      EXPECT_LE(support, extent * (1.0 + kClosedForm)) << "plane " << i << j << " direction " << a;
      EXPECT_GE(support, extent * polygon_factor * (1.0 - kClosedForm)) << "plane " << i << j << " direction " << a;
    }
  }
  const Ellipsoid ball{Vector3d(1, 1, 1), 0.25 * Matrix3d::Identity()};
  for (const Eigen::Vector2d& q : ProjectionOutline(ball, 0, 2, 16)) {
    EXPECT_NEAR((q - Eigen::Vector2d(1, 1)).norm(), 2.0, kClosedForm);
  }
}

}  // namespace
}  // namespace shc::planning
