#pragma once
/// @file
/// The evaluator (seed §6): at fault detection (and again after identification), with the
/// post-fault design (P, Qr):
///   in_safety_region     = x(kf)' P x(kf) <= 1, x(kf) the extended-state deviation (N) from
///                          the equilibrium of the reference being tracked;
///   reference_reachable  = (ref - c)' Qr (ref - c) <= 1 in output space y = [px py pz ψ],
///                          c the current centre (where the helicopter rests or the last
///                          ISBP centre it left).
/// If the reference is not reachable, the new reference is the reachable point that makes the
/// most progress along the path, by NLopt (SLSQP, analytic gradients):
///   kOnPath (default):  max s over [s_c, s_ref] subject to g(s) = ([p(s); 0] - c)' Qr
///                       ([p(s); 0] - c) <= 1, s_c / s_ref the arc lengths of c and ref. The
///                       reference stays on the obstacle-free path ISBP planned along;
///   kOffPath:           max τ'(r - c) over positions r subject to ([r; 0] - c)' Qr ([r; 0] - c)
///                       <= 1, τ the unit tangent of the path at s_c. It may leave the path
///                       (closed form c + M^{-1}τ / sqrt(τ'M^{-1}τ), M the ψ = 0 slice), so
///                       the caller must re-check obstacles; offered for comparison.
/// The optimum is then made feasible (if the solver ends a hair outside, s is bisected back
/// towards c), so the result lies in Sr on its boundary unless the bound s_ref is inside.
/// ISBP is then re-run from the new reference with the post-fault model (the caller's job).
///
/// Thread-safety: pure functions (each call creates its own NLopt object).

#include <string>

#include "engine/common/eigen_types.h"
#include "engine/planning/path.h"

namespace shc::planning {

enum class ProjectionMode { kOnPath, kOffPath };

struct EvaluatorOptions {
  ProjectionMode mode = ProjectionMode::kOnPath;
  double set_tolerance = 1e-9;     ///< x'Px <= 1 + tol counts as inside (round-off).
  double relative_xtol = 1e-12;    ///< NLopt stopping tolerance on the variables.
  int max_evaluations = 1000;      ///< NLopt budget.
};

/// The reachable point chosen as the new reference.
struct ReferenceProjection {
  Vector4d reference = Vector4d::Zero();  ///< [px py pz ψ = 0].
  double path_parameter = 0.0;   ///< arc length of the point (its projection for kOffPath).
  double value = 0.0;            ///< (ref - c)' Qr (ref - c) at the result; <= 1.
  int nlopt_result = 0;          ///< nlopt_result code (> 0 success).
  bool on_boundary = false;      ///< value within 1e-6 of 1.
};

struct Evaluation {
  double safety_value = 0.0;     ///< x' P x.
  bool in_safety_region = false;
  double reference_value = 0.0;  ///< (ref - c)' Qr (ref - c).
  bool reference_reachable = false;
  bool replanned = false;        ///< a new reference was computed.
  ReferenceProjection new_reference;  ///< meaningful when replanned.
};

/// Most-progress reachable reference (see the file comment). Qr 4 x 4 SPD; centre in output
/// space; s_ref the arc length up to which progress is sought.
ReferenceProjection ProjectOntoReachableSet(const MatrixXd& Qr, const Vector4d& centre,
                                            const Polyline& path, double s_ref,
                                            const EvaluatorOptions& options = {});

/// The two tests and, if needed, the new reference. x_deviation N; P N x N; Qr 4 x 4.
Evaluation Evaluate(const VectorXd& x_deviation, const MatrixXd& P, const MatrixXd& Qr,
                    const Vector4d& centre, const Vector4d& reference, const Polyline& path,
                    const EvaluatorOptions& options = {});

}  // namespace shc::planning
