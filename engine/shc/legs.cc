#include "engine/shc/legs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/planning/ellipsoid.h"
#include "engine/planning/isbp.h"
#include "engine/planning/path.h"

namespace shc {

std::vector<Vector3d> ReferencesAlong(const std::vector<Vector3d>& path, double spacing) {
  std::vector<Vector3d> refs{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vector3d a = path[i - 1], b = path[i];
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / spacing)));
    for (int k = 1; k <= n; ++k) refs.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return refs;
}

ControllerDesign DesignFromEntry(const control::LibraryEntry& entry) {
  ControllerDesign d;
  d.ok = entry.ok();
  d.message = entry.result.message;
  d.key = entry.key;
  d.synthesis_ms = entry.loaded_from_store ? 0.0 : entry.synthesis_ms;
  if (!d.ok) return d;
  d.K = entry.result.K;
  d.Ec = entry.result.Ec;
  d.P = entry.result.P;
  d.Qr = entry.result.Qr;
  d.has_sets = true;
  return d;
}

ExtendedState Equilibrium(const control::LibraryEntry& entry, int actuator, double bias,
                          const Vector<5>& trim_servos) {
  ExtendedState x = ExtendedState::Zero();
  if (actuator < 0 || !entry.ok()) return x;
  VectorXd w = VectorXd::Zero(5);
  w(actuator) = bias - trim_servos(actuator);
  const MatrixXd a_cl = entry.system.A + entry.system.B * entry.result.K;
  const MatrixXd lhs = MatrixXd::Identity(kExtendedStates, kExtendedStates) - a_cl;
  x = lhs.partialPivLu().solve(entry.system.D1 * w);
  return x;
}

LegPlan PlanLegs(const FlightContext& context, const Scene& scene, const control::DesignRequest& request,
                 double start_parameter) {
  LegPlan plan;
  std::vector<planning::SphereObstacle> obstacles;
  for (const SphereObstacle& o : scene.obstacles) obstacles.push_back({o.center, o.radius_m});
  const Vector<5> trim_servos = context.trim.servos;
  if (scene.path.size() < 2) {
    control::DesignRequest r = request;
    r.clearance_m = planning::MinSurfaceDistance(scene.path.front(), obstacles) - context.isbp.design_margin_m;
    if (!std::isfinite(r.clearance_m)) r.clearance_m = std::numeric_limits<double>::infinity();
    const auto entry = context.library->Get(r);
    Leg leg;
    leg.centre = scene.path.front();
    leg.design = DesignFromEntry(*entry);
    leg.equilibrium = Equilibrium(*entry, request.actuator, request.bias, trim_servos);
    plan.ok = leg.design.ok;
    plan.message = leg.design.message;
    plan.legs.push_back(leg);
    return plan;
  }
  planning::IsbpOptions options = context.isbp;
  options.start_path_parameter = start_parameter;
  const planning::IsbpPlan isbp = planning::PlanIsbp(planning::Polyline(scene.path), obstacles, *context.library,
                                                     request, options);
  plan.ok = isbp.outcome == planning::IsbpOutcome::kReachedGoal;
  plan.message = std::string("ISBP: ") + planning::ToString(isbp.outcome) + (isbp.message.empty() ? "" : ": ") +
                 isbp.message;
  for (const planning::IsbpReference& ref : isbp.references) {
    Leg leg;
    leg.centre = ref.centre;
    leg.path_parameter = ref.path_parameter;
    if (ref.design) {
      leg.design = DesignFromEntry(*ref.design);
      leg.equilibrium = Equilibrium(*ref.design, request.actuator, request.bias, trim_servos);
    }
    if (leg.design.ok) plan.legs.push_back(leg);
  }
  if (plan.legs.empty()) plan.ok = false;
  return plan;
}

LegPlan FixedLegs(const Scene& scene, const ControllerDesign& design) {
  LegPlan plan;
  plan.ok = design.ok;
  plan.message = design.message;
  double s = 0.0;
  Vector3d previous = scene.path.front();
  for (const Vector3d& c : ReferencesAlong(scene.path, scene.reference_spacing_m)) {
    s += (c - previous).norm();
    previous = c;
    Leg leg;
    leg.centre = c;
    leg.path_parameter = s;
    leg.design = design;
    plan.legs.push_back(leg);
  }
  return plan;
}

Scene SceneAt(const Scene& scene, const Vector3d& centre) {
  return Scene{{centre}, scene.obstacles, scene.goal_tolerance_m, scene.reference_spacing_m};
}

Integrator BumplessIntegrator(const Matrix<5, 18>& k_old, const Matrix<5, 18>& k_new, const DesignState& xh,
                              const Integrator& e_old) {
  Vector<18> x_old;
  x_old << xh, e_old;
  const Vector<5> target = k_old * x_old - k_new.leftCols<14>() * xh;
  const Matrix<5, 4> ke = k_new.rightCols<4>();
  return ke.colPivHouseholderQr().solve(target);
}

Integrator TrimmedIntegrator(const Matrix<5, 18>& k, const DesignState& xh, const Vector<5>& trim_offset) {
  const Vector<5> target = trim_offset - k.leftCols<14>() * xh;
  const Matrix<5, 4> ke = k.rightCols<4>();
  return ke.colPivHouseholderQr().solve(target);
}

ExtendedState LegDeviation(const DesignState& estimate, const DesignState& x_trim, const Leg& l, const Integrator& e) {
  ExtendedState x;
  x << estimate - x_trim, e;
  x.segment<kExtPosition.size>(kExtPosition.start) -= l.centre;
  return ExtendedState(x - l.equilibrium);
}

}  // namespace shc
