#include "engine/planning/evaluator.h"

#include <algorithm>
#include <cmath>

#include <nlopt.h>

#include "engine/common/check.h"

namespace shc::planning {
namespace {

// NLopt's tolerance on the ellipsoid constraint (value units; the set is {value <= 1}).
constexpr double kConstraintTolerance = 1e-12;
// "On the boundary": |value - 1| below this.
constexpr double kBoundaryTolerance = 1e-6;
// Bisection steps of the feasibility repair (halves an arc-length bracket of a few metres).
constexpr int kRepairBisections = 60;

struct OnPathData {
  const MatrixXd* Qr;
  const Vector4d* centre;
  const Polyline* path;
};

Vector4d OutputPoint(const Vector3d& position) {
  Vector4d y;
  y << position, 0.0;
  return y;
}

double OnPathConstraint(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  const auto* d = static_cast<const OnPathData*>(data);
  const double s = x[0];
  const Vector4d e = OutputPoint(d->path->PointAt(s)) - *d->centre;
  const Vector4d qe = *d->Qr * e;
  if (grad != nullptr) {
    const Vector3d t = d->path->Tangent(d->path->SegmentAt(s));
    grad[0] = 2.0 * qe.head<3>().dot(t);
  }
  return e.dot(qe) - 1.0;
}

double MaximiseFirst(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  (void)data;
  if (grad != nullptr) grad[0] = 1.0;
  return x[0];
}

struct OffPathData {
  const MatrixXd* Qr;
  const Vector4d* centre;
  Vector3d tangent;
};

double OffPathObjective(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  const auto* d = static_cast<const OffPathData*>(data);
  const Vector3d r(x[0], x[1], x[2]);
  if (grad != nullptr) {
    for (int i = 0; i < 3; ++i) grad[i] = d->tangent(i);
  }
  return d->tangent.dot(r - d->centre->head<3>());
}

double OffPathConstraint(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  const auto* d = static_cast<const OffPathData*>(data);
  const Vector4d e = OutputPoint(Vector3d(x[0], x[1], x[2])) - *d->centre;
  const Vector4d qe = *d->Qr * e;
  if (grad != nullptr) {
    for (int i = 0; i < 3; ++i) grad[i] = 2.0 * qe(i);
  }
  return e.dot(qe) - 1.0;
}

double Value(const MatrixXd& Qr, const Vector4d& centre, const Vector4d& y) {
  const Vector4d e = y - centre;
  return e.dot(Qr * e);
}

}  // namespace

ReferenceProjection ProjectOntoReachableSet(const MatrixXd& Qr, const Vector4d& centre,
                                            const Polyline& path, double s_ref,
                                            const EvaluatorOptions& options) {
  SHC_CHECK(Qr.rows() == 4 && Qr.cols() == 4) << "Qr must be 4 x 4";
  ReferenceProjection out;
  const Vector3d c_position = centre.head<3>();
  const double s_c = path.Project(c_position);
  if (options.mode == ProjectionMode::kOnPath) {
    const double s_hi = std::clamp(s_ref, s_c, path.Length());
    OnPathData data{&Qr, &centre, &path};
    double s = s_c;
    if (s_hi > s_c) {
      nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, 1);
      nlopt_set_lower_bounds1(opt, s_c);
      nlopt_set_upper_bounds1(opt, s_hi);
      nlopt_set_max_objective(opt, MaximiseFirst, nullptr);
      nlopt_add_inequality_constraint(opt, OnPathConstraint, &data, kConstraintTolerance);
      nlopt_set_xtol_rel(opt, options.relative_xtol);
      nlopt_set_maxeval(opt, options.max_evaluations);
      double f = 0.0;
      out.nlopt_result = nlopt_optimize(opt, &s, &f);
      nlopt_destroy(opt);
      if (out.nlopt_result < 0) s = s_c;
    }
    // Feasibility repair: back towards the centre until inside (the solver may end outside by
    // its constraint tolerance).
    auto inside = [&](double t) { return OnPathConstraint(1, &t, nullptr, &data) <= 0.0; };
    if (!inside(s) && inside(s_c)) {
      double lo = s_c, hi = s;
      for (int k = 0; k < kRepairBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        (inside(mid) ? lo : hi) = mid;
      }
      s = lo;
    }
    out.path_parameter = s;
    out.reference = OutputPoint(path.PointAt(s));
  } else {
    OffPathData data{&Qr, &centre, path.Tangent(path.SegmentAt(s_c))};
    double r[3] = {c_position(0), c_position(1), c_position(2)};
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, 3);
    nlopt_set_max_objective(opt, OffPathObjective, &data);
    nlopt_add_inequality_constraint(opt, OffPathConstraint, &data, kConstraintTolerance);
    nlopt_set_xtol_rel(opt, options.relative_xtol);
    nlopt_set_maxeval(opt, options.max_evaluations);
    double f = 0.0;
    out.nlopt_result = nlopt_optimize(opt, r, &f);
    nlopt_destroy(opt);
    Vector3d best(r[0], r[1], r[2]);
    if (out.nlopt_result < 0) best = c_position;
    if (OffPathConstraint(3, best.data(), nullptr, &data) > 0.0) {  // repair along the ray
      double lo = 0.0, hi = 1.0;
      for (int k = 0; k < kRepairBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        const Vector3d p = c_position + mid * (best - c_position);
        (OffPathConstraint(3, p.data(), nullptr, &data) <= 0.0 ? lo : hi) = mid;
      }
      best = c_position + lo * (best - c_position);
    }
    out.reference = OutputPoint(best);
    out.path_parameter = path.Project(best);
  }
  out.value = Value(Qr, centre, out.reference);
  out.on_boundary = std::abs(out.value - 1.0) <= kBoundaryTolerance;
  return out;
}

Evaluation Evaluate(const VectorXd& x_deviation, const MatrixXd& P, const MatrixXd& Qr,
                    const Vector4d& centre, const Vector4d& reference, const Polyline& path,
                    const EvaluatorOptions& options) {
  SHC_CHECK(P.rows() == x_deviation.size() && P.cols() == x_deviation.size())
      << "P must be N x N with N = size of x";
  SHC_CHECK(Qr.rows() == 4 && Qr.cols() == 4) << "Qr must be 4 x 4";
  Evaluation e;
  e.safety_value = x_deviation.dot(P * x_deviation);
  e.in_safety_region = e.safety_value <= 1.0 + options.set_tolerance;
  e.reference_value = Value(Qr, centre, reference);
  e.reference_reachable = e.reference_value <= 1.0 + options.set_tolerance;
  if (!e.reference_reachable) {
    e.replanned = true;
    e.new_reference = ProjectOntoReachableSet(Qr, centre, path,
                                              path.Project(reference.head<3>()), options);
  }
  return e;
}

}  // namespace shc::planning
