#include "engine/shc/planner.h"

#include "engine/shc/flight.h"

namespace shc {

LegPlan Planner::TakeOff(const FlightContext& context, const Scene& scene, DesignLog* log) const {
  LegPlan plan = context.library != nullptr ? PlanLegs(context, scene, control::DesignRequest{}, 0.0)
                                            : FixedLegs(scene, context.controllers(Vector<5>::Ones()));
  for (const Leg& leg : plan.legs) log->Count(leg.design);
  return plan;
}

namespace {

class IsbpReplan final : public Planner {
 public:
  PlanningOutcome AfterFault(const FlightContext& context, const Scene& scene, const control::DesignRequest& request,
                             const FaultMoment& m, DesignLog* log) const override {
    PlanningOutcome out;
    if (context.library == nullptr) return out;
    const std::size_t previous = m.leg > 0 ? m.leg - 1 : 0;
    const LegPlan here = PlanLegs(context, SceneAt(scene, m.legs[m.leg].centre), request, 0.0);
    if (!here.legs.empty()) log->Count(here.legs.front().design);
    if (!here.ok) {
      out.message = "post-fault design infeasible: " + here.message;
      return out;
    }
    const Leg& pf = here.legs.front();
    const ExtendedState xbar = LegDeviation(m.estimate, m.x_trim, pf, m.integrator);
    out.in_safety_region = xbar.dot(pf.design.P * xbar) <= 1.0;
    const Vector3d step3 = m.legs[m.leg].centre - m.legs[previous].centre;
    const Vector4d step(step3(0), step3(1), step3(2), 0.0);  // ψ_ref = 0
    out.reference_reachable = step.dot(pf.design.Qr * step) <= 1.0;
    if (*out.reference_reachable) return out;
    const LegPlan fresh = PlanLegs(context, scene, request, m.legs[previous].path_parameter);
    for (const Leg& l : fresh.legs) log->Count(l.design);
    if (fresh.ok) {
      out.replacement = fresh.legs;
    } else {
      out.message = "re-planning failed: " + fresh.message;
    }
    return out;
  }
};

class Fixed final : public Planner {
 public:
  PlanningOutcome AfterFault(const FlightContext&, const Scene&, const control::DesignRequest&, const FaultMoment&,
                             DesignLog*) const override {
    return {};
  }
};

}  // namespace

std::unique_ptr<Planner> MakeIsbpReplanPlanner(const ComponentParams&, const PlanningSetup&) {
  return std::make_unique<IsbpReplan>();
}

std::unique_ptr<Planner> MakeFixedPlanner(const ComponentParams&, const PlanningSetup&) {
  return std::make_unique<Fixed>();
}

}  // namespace shc
