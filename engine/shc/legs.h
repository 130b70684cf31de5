#pragma once
/// @file
/// The references of a flight and the controller that tracks each ("legs"), with the layout of
/// the tracking loop's extended state.
///
/// Extended state (18) of seed Eq. E131: x = [xh; e], xh = x̂ − x* the 14 design states about
/// trim (model/state.h design layout), e the 4 integrators of y = [px py pz ψ] − ref. About a
/// leg with centre c the loop runs on xh − [c; 0] and its equilibrium x̄ (the offset a known
/// biased fault leaves, anti_windup.h): the leg's deviation is [xh − [c; 0]; e] − x̄.
///
/// PlanLegs: ISBP (planning/isbp.h) through the controller library for one fault condition, or
/// one design for a one-node path. FixedLegs: references every spacing metres with one design
/// (no library). Pure functions of their arguments (the library is a thread-safe cache).

#include <set>
#include <string>
#include <vector>

#include "engine/common/eigen_types.h"
#include "engine/control/controller_library.h"
#include "engine/model/state.h"
#include "engine/shc/flight.h"

namespace shc {

inline constexpr int kExtendedStates = 18;
inline constexpr Slice kExtDesign{0, model::kDesignStates};  ///< xh (design layout, model/state.h)
inline constexpr Slice kExtPosition{0, 3};                   ///< px py pz of xh [m]
inline constexpr int kExtYaw = 8;                            ///< ψ of xh [rad]
inline constexpr Slice kExtIntegrator{model::kDesignStates, model::kDesignOutputs};  ///< e
using ExtendedState = Vector<kExtendedStates>;
using Integrator = Vector<model::kDesignOutputs>;
using DesignState = Vector<model::kDesignStates>;

/// One reference of the flight with the controller used while tracking it.
struct Leg {
  Vector3d centre = Vector3d::Zero();
  double path_parameter = 0.0;
  ControllerDesign design;
  ExtendedState equilibrium = ExtendedState::Zero();  ///< x̄: offset of the loop's equilibrium
};

struct LegPlan {
  bool ok = false;
  std::string message;
  std::vector<Leg> legs;
};

/// The flight's synthesis time: each distinct library design counted once (key "" = always).
class DesignLog {
 public:
  explicit DesignLog(double* synthesis_ms) : synthesis_ms_(synthesis_ms) {}
  void Count(const ControllerDesign& d) {
    if (d.key.empty() || used_.insert(d.key).second) *synthesis_ms_ += d.synthesis_ms;
  }

 private:
  double* synthesis_ms_;
  std::set<std::string> used_;
};

/// References every `spacing` metres along the polyline, ending exactly at the goal.
std::vector<Vector3d> ReferencesAlong(const std::vector<Vector3d>& path, double spacing);

/// The flight's view of a library entry (synthesis time 0 when loaded from the store).
ControllerDesign DesignFromEntry(const control::LibraryEntry& entry);

/// Equilibrium of the closed loop about a centre when a fault with effectiveness λ and bias ū
/// (absolute) acts on `actuator`: x_eq = (I − A − B K)⁻¹ D1 (ū − s*) (anti_windup.h). Zero for
/// the healthy loop (actuator < 0).
ExtendedState Equilibrium(const control::LibraryEntry& entry, int actuator, double bias, const Vector<5>& trim_servos);

/// ISBP (or a single design for a one-node path) through the library for one fault condition,
/// from path parameter `start_parameter` on.
LegPlan PlanLegs(const FlightContext& context, const Scene& scene, const control::DesignRequest& request,
                 double start_parameter);

/// A one-node scene at `centre` with the obstacles of `scene`: the post-fault design of one reference.
Scene SceneAt(const Scene& scene, const Vector3d& centre);

/// Legs every `spacing` metres with one provider design (no library).
LegPlan FixedLegs(const Scene& scene, const ControllerDesign& design);

/// Integrator value that keeps the command v − u* = K [xh; e] continuous when the gain changes
/// from K_old (with e_old) to K_new: least squares in e (5 equations, 4 unknowns).
Integrator BumplessIntegrator(const Matrix<5, 18>& k_old, const Matrix<5, 18>& k_new, const DesignState& xh,
                              const Integrator& e_old);

/// Integrator value for which the first command u* + K [xh; e] is the plant's own trim s_w
/// (least squares in e: 5 equations, 4 unknowns), so a flight in a world starts as if its loop
/// had settled.
Integrator TrimmedIntegrator(const Matrix<5, 18>& k, const DesignState& xh, const Vector<5>& trim_offset);

/// [xh − [c; 0]; e] − x̄ for the estimate x̂ (design layout), trim x*, leg l and integrator e.
ExtendedState LegDeviation(const DesignState& estimate, const DesignState& x_trim, const Leg& l, const Integrator& e);

}  // namespace shc
