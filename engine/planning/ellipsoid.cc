#include "engine/planning/ellipsoid.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "engine/common/check.h"

namespace shc::planning {
namespace {

// Bisection steps for the secular equation: 200 halvings take any bracket to round-off.
constexpr int kMaxBisections = 200;

MatrixXd Selection(int n, const std::array<int, 3>& coordinates) {
  MatrixXd S = MatrixXd::Zero(3, n);
  for (int r = 0; r < 3; ++r) {
    SHC_CHECK(coordinates[r] >= 0 && coordinates[r] < n) << "coordinate out of range";
    S(r, coordinates[r]) = 1.0;
  }
  return S;
}

}  // namespace

double Ellipsoid::Value(const Vector3d& p) const {
  const Vector3d d = p - centre;
  return d.dot(shape * d);
}

Vector3d Ellipsoid::SemiAxes() const {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(shape);
  Vector3d axes = eig.eigenvalues().cwiseInverse().cwiseSqrt();
  std::sort(axes.data(), axes.data() + 3);
  return axes;
}

double Ellipsoid::Extent(const Vector3d& u) const {
  return std::sqrt(u.dot(shape.ldlt().solve(u)));
}

Matrix3d ProjectedShape(const MatrixXd& P, const std::array<int, 3>& coordinates) {
  SHC_CHECK(P.rows() == P.cols() && P.rows() >= 3) << "P must be square, N >= 3";
  const Eigen::LLT<MatrixXd> llt(P);
  SHC_CHECK(llt.info() == Eigen::Success) << "P must be positive definite";
  const MatrixXd S = Selection(static_cast<int>(P.rows()), coordinates);
  const Matrix3d projected_inverse = S * llt.solve(S.transpose());  // Π P^{-1} Π'
  Matrix3d shape = projected_inverse.ldlt().solve(Matrix3d::Identity());
  return 0.5 * (shape + shape.transpose());
}

Matrix3d SlicedShape(const MatrixXd& P, const std::array<int, 3>& coordinates) {
  SHC_CHECK(P.rows() == P.cols() && P.rows() >= 3) << "P must be square, N >= 3";
  const MatrixXd S = Selection(static_cast<int>(P.rows()), coordinates);
  const Matrix3d shape = S * P * S.transpose();
  return 0.5 * (shape + shape.transpose());
}

std::optional<SegmentInterval> IntersectSegment(const Ellipsoid& e, const Vector3d& a,
                                                const Vector3d& b) {
  const Vector3d d0 = a - e.centre;
  const Vector3d d = b - a;
  const double qa = d.dot(e.shape * d);
  const double qb = 2.0 * d0.dot(e.shape * d);
  const double qc = d0.dot(e.shape * d0) - 1.0;
  if (qa <= 0.0) {  // degenerate segment (a == b)
    if (qc <= 0.0) return SegmentInterval{0.0, 1.0};
    return std::nullopt;
  }
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return std::nullopt;
  const double root = std::sqrt(disc);
  // Numerically stable pair of roots.
  const double q = -0.5 * (qb + std::copysign(root, qb));
  double t1 = q / qa;
  double t2 = q != 0.0 ? qc / q : t1;
  if (t1 > t2) std::swap(t1, t2);
  if (t2 < 0.0 || t1 > 1.0) return std::nullopt;
  return SegmentInterval{std::max(0.0, t1), std::min(1.0, t2)};
}

double DistanceToPoint(const Ellipsoid& e, const Vector3d& point) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(e.shape);
  SHC_CHECK(eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() > 0.0)
      << "ellipsoid shape must be positive definite";
  const Vector3d a2 = eig.eigenvalues().cwiseInverse();  // squared semi-axes
  const Vector3d y = eig.eigenvectors().transpose() * (point - e.centre);
  if (y.cwiseProduct(y).cwiseQuotient(a2).sum() <= 1.0) return 0.0;
  auto f = [&](double t) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double r = std::sqrt(a2(i)) * y(i) / (a2(i) + t);
      s += r * r;
    }
    return s - 1.0;
  };
  double lo = 0.0;
  double hi = std::sqrt(a2.cwiseProduct(y.cwiseProduct(y)).sum());  // f(hi) <= 0
  for (int k = 0; k < kMaxBisections; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  const Vector3d x = a2.cwiseProduct(y).cwiseQuotient(a2.array().matrix() + Vector3d::Constant(t));
  return (x - y).norm();
}

double ObstacleGap(const Ellipsoid& e, const SphereObstacle& obstacle) {
  return DistanceToPoint(e, obstacle.centre) - obstacle.radius;
}

double ObstacleGapBound(const Ellipsoid& e, const SphereObstacle& obstacle) {
  const Vector3d d = obstacle.centre - e.centre;
  const double distance = d.norm();
  if (distance == 0.0) return -obstacle.radius - e.SemiAxes()(2);
  return distance - obstacle.radius - e.Extent(d / distance);
}

std::vector<Eigen::Vector2d> ProjectionOutline(const Ellipsoid& e, int i, int j, int n) {
  SHC_CHECK(i >= 0 && i < 3 && j >= 0 && j < 3 && i != j) << "plane coordinates must be two of 0, 1, 2";
  SHC_CHECK(n >= 3) << "an outline needs at least 3 points";
  const Matrix3d inverse = e.shape.ldlt().solve(Matrix3d::Identity());  // M^{-1}
  Eigen::Matrix2d projected;                                              // Π M^{-1} Π'
  projected << inverse(i, i), inverse(i, j), inverse(j, i), inverse(j, j);
  const Eigen::LLT<Eigen::Matrix2d> llt(0.5 * (projected + projected.transpose()));
  SHC_CHECK(llt.info() == Eigen::Success) << "the ellipsoid's shape must be positive definite";
  const Eigen::Matrix2d L = llt.matrixL();
  const Eigen::Vector2d centre(e.centre(i), e.centre(j));
  std::vector<Eigen::Vector2d> points(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double theta = 2.0 * M_PI * k / n;
    points[static_cast<std::size_t>(k)] = centre + L * Eigen::Vector2d(std::cos(theta), std::sin(theta));
  }
  return points;
}

double SurfaceDistance(const Vector3d& point, const SphereObstacle& obstacle) {
  return (point - obstacle.centre).norm() - obstacle.radius;
}

}  // namespace shc::planning
