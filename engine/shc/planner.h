#pragma once
/// @file
/// The planning component of an arm (docs/components.md): a scene and a fault condition in; the
/// references with their sets out.
///
/// Contract:
///  * TakeOff(...) gives the fault-free plan: ISBP through the library (sets S and Sr per
///    reference) or, without a library, references every reference_spacing_m with the
///    provider's design. Not ok: the flight is infeasible_synthesis.
///  * AfterFault(...) is called once, when the arm reconfigures, before the redesign: it may
///    evaluate the post-fault loop at the current reference (record fields) and return a
///    replacement for legs[leg..]; without one the reconfiguration redesigns the same references.
///  * Counts every design it uses in the DesignLog. Deterministic; no I/O.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/control/controller_library.h"
#include "engine/shc/arm.h"
#include "engine/shc/legs.h"

namespace shc {

/// The loop at the moment of reconfiguration.
struct FaultMoment {
  const std::vector<Leg>& legs;
  std::size_t leg = 0;           ///< the reference being tracked
  const DesignState& estimate;   ///< x̂ (design layout)
  const DesignState& x_trim;
  const Integrator& integrator;
};

struct PlanningOutcome {
  std::optional<bool> in_safety_region;     ///< x̄ᵀPx̄ ≤ 1 for the post-fault design
  std::optional<bool> reference_reachable;  ///< the step to the current reference within Sr
  std::optional<std::vector<Leg>> replacement;  ///< new legs from `leg` on
  std::string message;                      ///< "" = none
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual LegPlan TakeOff(const FlightContext& context, const Scene& scene, DesignLog* log) const;
  virtual PlanningOutcome AfterFault(const FlightContext& context, const Scene& scene,
                                     const control::DesignRequest& request, const FaultMoment& moment,
                                     DesignLog* log) const = 0;
};

struct PlanningSetup {
  const FlightContext& context;
  const FlightSpec& spec;
};

/// The shipped planners (registered in components.cc), both with the take-off plan above:
///  isbp_replan  with a library: evaluates the post-fault design at the current reference (safety
///               region, reachability of the step from the previous reference) and re-plans the
///               rest of the path with ISBP when the reference is unreachable. No parameters.
///  fixed        keeps the take-off references. No parameters.
std::unique_ptr<Planner> MakeIsbpReplanPlanner(const ComponentParams& params, const PlanningSetup& setup);
std::unique_ptr<Planner> MakeFixedPlanner(const ComponentParams& params, const PlanningSetup& setup);

}  // namespace shc
