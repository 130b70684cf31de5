#pragma once
/// @file
/// Ellipsoids in the work space and their relation to segments and sphere obstacles.
///
/// An ellipsoid is E(c, M) = {p in R^3 : (p - c)' M (p - c) <= 1}, M symmetric positive
/// definite (semi-axes 1/sqrt(eig M)). Two ways to get one from an N-dimensional ellipsoid
/// S = {x : x'Px <= 1} and the coordinate selection Π (3 x N, rows of the identity):
///   projection  Π S = E(0, (Π P^{-1} Π')^{-1})  (the shadow: every position some x in S has);
///   slice       S ∩ {other coordinates = 0} = E(0, Π P Π')  (positions with all else 0).
/// ISBP uses the projection of the invariant set S (the set the whole state can visit) and the
/// slice of the reachable set Sr = {ref : ref'Qr ref <= 1} at ψ_ref = 0 (references are
/// positions with zero heading), which is contained in Sr's projection.
///
/// Thread-safety: pure functions.

#include <array>
#include <optional>
#include <vector>

#include "engine/common/eigen_types.h"

namespace shc::planning {

/// E(centre, shape) = {p : (p - centre)' shape (p - centre) <= 1}; shape 3x3 SPD.
struct Ellipsoid {
  Vector3d centre = Vector3d::Zero();
  Matrix3d shape = Matrix3d::Identity();
  /// (p - c)' M (p - c): <= 1 inside.
  double Value(const Vector3d& p) const;
  bool Contains(const Vector3d& p, double tolerance = 0.0) const {
    return Value(p) <= 1.0 + tolerance;
  }
  /// Semi-axis lengths, ascending [m].
  Vector3d SemiAxes() const;
  /// Support half-width along a unit direction u: max over E of u'(p - c) = sqrt(u' M^{-1} u).
  double Extent(const Vector3d& unit_direction) const;
};

/// A sphere obstacle {p : |p - centre| <= radius}.
struct SphereObstacle {
  Vector3d centre = Vector3d::Zero();
  double radius = 0.0;  ///< [m], >= 0.
};

/// Shape of the projection of {x'Px <= 1} on coordinates `coordinates` (default the first
/// three, the positions): (Π P^{-1} Π')^{-1}. P N x N SPD.
Matrix3d ProjectedShape(const MatrixXd& P, const std::array<int, 3>& coordinates = {0, 1, 2});

/// Shape of the slice of {x'Px <= 1} with all other coordinates 0: Π P Π'.
Matrix3d SlicedShape(const MatrixXd& P, const std::array<int, 3>& coordinates = {0, 1, 2});

/// Parameters t in [0, 1] of the points a + t (b - a) inside E: the interval [t_in, t_out],
/// or nullopt if the segment misses E. Closed form: roots of the quadratic
/// (d0 + t d)' M (d0 + t d) = 1 with d0 = a - c, d = b - a.
struct SegmentInterval {
  double t_in = 0.0;
  double t_out = 0.0;
};
std::optional<SegmentInterval> IntersectSegment(const Ellipsoid& e, const Vector3d& a,
                                                const Vector3d& b);

/// Euclidean distance from a point to E (0 if inside), exactly: the closest boundary point in
/// the principal frame is x_i = a_i^2 y_i / (a_i^2 + t) with t >= 0 the root of
/// sum_i a_i^2 y_i^2 / (a_i^2 + t)^2 = 1 (monotone in t; solved by bisection to round-off).
double DistanceToPoint(const Ellipsoid& e, const Vector3d& point);

/// Gap between E and a sphere obstacle [m]: DistanceToPoint(E, centre) - radius
/// (negative when they overlap, down to -radius when the centre is inside E).
double ObstacleGap(const Ellipsoid& e, const SphereObstacle& obstacle);

/// The cheap lower bound of ObstacleGap: |o - c| - radius - Extent(u), u = (o - c)/|o - c|
/// (for any p in E, |o - p| >= u'(o - p) >= |o - c| - Extent(u)).
double ObstacleGapBound(const Ellipsoid& e, const SphereObstacle& obstacle);

/// Outline of the orthogonal projection of E on the plane of coordinates (i, j) (each in 0..2,
/// i != j), for drawing: the ellipse {q : (q - c_ij)' (Π M^{-1} Π')^{-1} (q - c_ij) = 1}
/// (Π the 2 x 3 selection), as n >= 3 points q_k = c_ij + L (cos θ_k, sin θ_k)', θ_k = 2πk/n,
/// L L' = Π M^{-1} Π' (Cholesky). Its support along an in-plane unit direction u tends to
/// Extent(u) (to a factor cos(π/n)): the shadow of E on the plane.
std::vector<Eigen::Vector2d> ProjectionOutline(const Ellipsoid& e, int i, int j, int n);

/// Distance from a point to the obstacle surface (negative inside) [m].
double SurfaceDistance(const Vector3d& point, const SphereObstacle& obstacle);

}  // namespace shc::planning
