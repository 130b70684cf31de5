#pragma once
/// @file
/// Invariant-set based planning (ISBP, seed §5.2 Fig. 4 and §5.3): the reference sequence
/// c0, c1, ..., goal along a polyline path, with the verified design used while tracking each.
///
/// Designs are certified in deviation coordinates x̄ = x - x_c about the reference being
/// tracked (x_c: positions c, everything else 0; anti_windup.h). Leg k switches the reference
/// from c_{k-1} (where the helicopter rests) to c_k with design D_k. Then
///   (1) c_k - c_{k-1} ∈ Sr(D_k) (the ψ = 0 slice of {ref'Qr ref <= 1}, centred at c_{k-1}):
///       the state at rest at c_{k-1} is -N (c_k - c_{k-1}) in the new coordinates, which lies
///       in S(D_k) because Sr ⊆ S (block reference_in_S) and S is symmetric; so the whole leg
///       stays in S(D_k) centred at c_k, and converges to c_k;
///   (2) the projection of S(D_k) on the positions, centred at c_k, keeps an exact gap >=
///       safety_margin_m from every sphere obstacle (ellipsoid.h ObstacleGap).
/// Iteration (from c = c_{k-1} at arc length s_c):
///   a. clearance = min over obstacles of (|c - o| - r) - design_margin_m;
///      D = library.Get(fault, clearance)  (Theorem 3; Theorem 2 when the ball is inactive);
///   b. s1 = where the path, followed from s_c, first leaves Sr(D) centred at c (closed-form
///      segment intersections), or the path end if the goal lies in Sr(D);
///   c. if (2) fails at p(s1), back off along [s_c, s1] (samples plus bisection) to the
///      furthest point where it holds; design_margin_m > safety_margin_m guarantees that a
///      step of up to their difference keeps (2);
///   d. c_k = p(s); stop at the goal. A clearance that the library rounds down to 0 (no
///      invariant set fits) ends the plan as kNoProgress; Progress below min_progress_m, a failed synthesis or
///      more than max_centres references end the plan with that outcome (data, no throw).
///
/// Thread-safety: as the library (ControllerLibrary::Get is thread-safe).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "engine/common/names.h"
#include "engine/control/controller_library.h"
#include "engine/planning/ellipsoid.h"
#include "engine/planning/path.h"

namespace shc::planning {

struct IsbpOptions {
  /// Required gap [m] between each invariant-set projection and every obstacle surface
  /// (covers the mismatch between the linear design model and the nonlinear plant).
  double safety_margin_m = 0.2;
  /// Subtracted from the surface distance of the current centre to get the clearance passed to
  /// Theorem 3 [m]; must exceed safety_margin_m (the excess is the guaranteed step length).
  double design_margin_m = 0.5;
  int max_centres = 500;          ///< cap on the number of references.
  double min_progress_m = 1e-3;   ///< smaller steps end the plan as kNoProgress [m].
  double start_path_parameter = 0.0;  ///< arc length of c0 (re-planning starts mid-path) [m].
  int backtrack_samples = 32;     ///< samples of [s_c, s1] when (2) fails at s1.
};

enum class IsbpOutcome {
  kReachedGoal,          ///< the last reference is the goal node.
  kInfeasibleSynthesis,  ///< the library returned no verified design.
  kNoProgress,           ///< obstacle clearance or reachable set too small to advance.
  kTooManyCentres,       ///< max_centres references without reaching the goal.
};
/// The outcomes' printable names (common/names.h).
inline constexpr std::array<NamedValue<IsbpOutcome>, 4> kIsbpOutcomeNames{{
    {IsbpOutcome::kReachedGoal, "reached_goal"},
    {IsbpOutcome::kInfeasibleSynthesis, "infeasible_synthesis"},
    {IsbpOutcome::kNoProgress, "no_progress"},
    {IsbpOutcome::kTooManyCentres, "too_many_centres"},
}};
const char* ToString(IsbpOutcome outcome);

/// One reference of the sequence.
struct IsbpReference {
  Vector3d centre = Vector3d::Zero();  ///< reference position c_k (ψ_ref = 0) [m].
  double path_parameter = 0.0;         ///< arc length of c_k [m].
  /// Design used while tracking c_k (for c0: the design for holding the start).
  std::shared_ptr<const control::LibraryEntry> design;
  Ellipsoid invariant_projection;  ///< S(D_k) projected on positions, centred at c_k.
  Ellipsoid reachable_slice;       ///< Sr(D_k) slice at ψ = 0, centred at c_k.
  double obstacle_gap_m = 0.0;     ///< exact gap of invariant_projection (+inf: no obstacle).
};

struct IsbpPlan {
  IsbpOutcome outcome = IsbpOutcome::kNoProgress;
  std::string message;
  std::vector<IsbpReference> references;  ///< c0 (start) ... last (goal if reached).
  int num_design_requests = 0;            ///< library lookups (solves: library.num_solves()).
  double min_obstacle_gap_m = 0.0;        ///< over the references (+inf: no obstacle).
};

/// Plans the reference sequence along `path` for the fault condition `fault` (its
/// clearance_m is ignored; ISBP sets it per centre).
/// @throws std::logic_error on invalid options (programmer error).
IsbpPlan PlanIsbp(const Polyline& path, const std::vector<SphereObstacle>& obstacles,
                  control::ControllerLibrary& library, const control::DesignRequest& fault,
                  const IsbpOptions& options = {});

/// Smallest distance from `point` to any obstacle surface (+inf with no obstacles) [m].
double MinSurfaceDistance(const Vector3d& point, const std::vector<SphereObstacle>& obstacles);

/// Exact min gap of an ellipsoid to the obstacles (+inf with no obstacles) [m].
double MinObstacleGap(const Ellipsoid& e, const std::vector<SphereObstacle>& obstacles);

/// Arc length where the path, followed from s_from (inside e), first leaves e; Length() if it
/// never does.
double FirstExit(const Polyline& path, const Ellipsoid& e, double s_from);

}  // namespace shc::planning
