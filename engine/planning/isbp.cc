#include "engine/planning/isbp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/common/check.h"

namespace shc::planning {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Bisection steps between a clear and a blocked sample: (s1 - s_c)/backtrack_samples / 2^40
// is far below any meaningful distance.
constexpr int kBacktrackBisections = 40;
// Arc-length tolerance for "at the goal" [m] (round-off of the segment parametrisation).
constexpr double kGoalTolerance = 1e-9;

IsbpReference MakeReference(const Polyline& path, double s,
                            std::shared_ptr<const control::LibraryEntry> design,
                            const std::vector<SphereObstacle>& obstacles) {
  IsbpReference r;
  r.path_parameter = s;
  r.centre = s >= path.Length() - kGoalTolerance ? path.goal() : path.PointAt(s);
  r.invariant_projection = Ellipsoid{r.centre, ProjectedShape(design->result.P)};
  r.reachable_slice = Ellipsoid{r.centre, SlicedShape(design->result.Qr)};
  r.obstacle_gap_m = MinObstacleGap(r.invariant_projection, obstacles);
  r.design = std::move(design);
  return r;
}

}  // namespace

const char* ToString(IsbpOutcome outcome) { return NameIn(kIsbpOutcomeNames, outcome); }

double MinSurfaceDistance(const Vector3d& point, const std::vector<SphereObstacle>& obstacles) {
  double d = kInfinity;
  for (const SphereObstacle& o : obstacles) d = std::min(d, SurfaceDistance(point, o));
  return d;
}

double MinObstacleGap(const Ellipsoid& e, const std::vector<SphereObstacle>& obstacles) {
  double gap = kInfinity;
  for (const SphereObstacle& o : obstacles) gap = std::min(gap, ObstacleGap(e, o));
  return gap;
}

double FirstExit(const Polyline& path, const Ellipsoid& e, double s_from) {
  double s = std::clamp(s_from, 0.0, path.Length());
  for (int k = path.SegmentAt(s); k < path.num_segments(); ++k) {
    const double s_end = path.NodeParameter(k + 1);
    if (s_end <= s) continue;
    const Vector3d a = path.PointAt(s);
    const Vector3d b = path.nodes()[k + 1];
    const std::optional<SegmentInterval> in = IntersectSegment(e, a, b);
    if (!in || in->t_in > 0.0) return s;  // already outside at a (round-off)
    if (in->t_out < 1.0) return s + in->t_out * (s_end - s);
    s = s_end;
  }
  return path.Length();
}

IsbpPlan PlanIsbp(const Polyline& path, const std::vector<SphereObstacle>& obstacles,
                  control::ControllerLibrary& library, const control::DesignRequest& fault,
                  const IsbpOptions& options) {
  SHC_CHECK(options.safety_margin_m >= 0.0 &&
            options.design_margin_m > options.safety_margin_m)
      << "ISBP needs 0 <= safety_margin_m < design_margin_m";
  SHC_CHECK(options.max_centres >= 1 && options.min_progress_m > 0.0 &&
            options.backtrack_samples >= 1)
      << "ISBP: max_centres, min_progress_m and backtrack_samples must be positive";
  for (const SphereObstacle& o : obstacles) {
    SHC_CHECK(o.radius >= 0.0 && o.centre.allFinite()) << "obstacle radius must be >= 0";
  }
  IsbpPlan plan;
  auto design_at = [&](const Vector3d& c) {
    control::DesignRequest request = fault;
    request.clearance_m = MinSurfaceDistance(c, obstacles) - options.design_margin_m;
    ++plan.num_design_requests;
    return library.Get(request);
  };
  auto finish = [&](IsbpOutcome outcome, std::string message) {
    plan.outcome = outcome;
    plan.message = std::move(message);
    plan.min_obstacle_gap_m = kInfinity;
    for (const IsbpReference& r : plan.references) {
      plan.min_obstacle_gap_m = std::min(plan.min_obstacle_gap_m, r.obstacle_gap_m);
    }
    return plan;
  };

  double s_c = std::clamp(options.start_path_parameter, 0.0, path.Length());
  const Vector3d start = path.PointAt(s_c);
  control::DesignRequest probe = fault;
  probe.clearance_m = MinSurfaceDistance(start, obstacles) - options.design_margin_m;
  if (!(library.Bucket(probe).clearance_m > 0.0)) {
    return finish(IsbpOutcome::kNoProgress, "start closer than design_margin_m to an obstacle");
  }
  std::shared_ptr<const control::LibraryEntry> design = design_at(start);
  if (!design->ok()) {
    return finish(IsbpOutcome::kInfeasibleSynthesis, "at the start: " + design->result.message);
  }
  plan.references.push_back(MakeReference(path, s_c, design, obstacles));

  while (plan.references.back().path_parameter < path.Length() - kGoalTolerance) {
    if (static_cast<int>(plan.references.size()) >= options.max_centres) {
      return finish(IsbpOutcome::kTooManyCentres,
                    std::to_string(options.max_centres) + " references without reaching the goal");
    }
    const Vector3d c = plan.references.back().centre;
    s_c = plan.references.back().path_parameter;
    probe.clearance_m = MinSurfaceDistance(c, obstacles) - options.design_margin_m;
    if (!(library.Bucket(probe).clearance_m > 0.0)) {
      return finish(IsbpOutcome::kNoProgress,
                    "at s = " + std::to_string(s_c) +
                        " m the clearance rounds down to 0: no invariant set fits");
    }
    design = design_at(c);
    if (!design->ok()) {
      return finish(IsbpOutcome::kInfeasibleSynthesis,
                    "at s = " + std::to_string(s_c) + " m: " + design->result.message);
    }
    const Ellipsoid reachable{c, SlicedShape(design->result.Qr)};
    const Matrix3d invariant_shape = ProjectedShape(design->result.P);
    auto clear_at = [&](double s) {
      return MinObstacleGap(Ellipsoid{path.PointAt(s), invariant_shape}, obstacles) >=
             options.safety_margin_m;
    };
    double s_next = FirstExit(path, reachable, s_c);
    if (!clear_at(s_next)) {
      // Back off to the furthest clear sample, then bisect towards the blocked one after it.
      const double step = (s_next - s_c) / options.backtrack_samples;
      double blocked = s_next;
      double clear = s_c;
      for (int j = options.backtrack_samples - 1; j >= 1; --j) {
        const double s = s_c + j * step;
        if (clear_at(s)) {
          clear = s;
          break;
        }
        blocked = s;
      }
      for (int k = 0; k < kBacktrackBisections; ++k) {
        const double mid = 0.5 * (clear + blocked);
        (clear_at(mid) ? clear : blocked) = mid;
      }
      s_next = clear;
    }
    if (s_next - s_c < options.min_progress_m) {
      return finish(IsbpOutcome::kNoProgress,
                    "step " + std::to_string(s_next - s_c) + " m below min_progress_m at s = " +
                        std::to_string(s_c) + " m");
    }
    plan.references.push_back(MakeReference(path, s_next, design, obstacles));
  }
  return finish(IsbpOutcome::kReachedGoal, "");
}

}  // namespace shc::planning
