#pragma once
/// @file
/// The reconfiguration component of an arm (docs/components.md): a diagnosed fault condition in;
/// the controller designs for the rest of the flight out, through the flight's controller
/// source (the LMI controller library, or the context's provider in lqr mode).
///
/// Contract:
///  * Request(c) maps a diagnosis to the design request, or std::nullopt when this component
///    never reconfigures (the arm then keeps its fault-free designs and its references; the
///    planner is not consulted after the fault).
///  * Redesign(...) replaces legs[from..] designs with post-fault ones for the same references;
///    a reference whose design fails keeps its design. Returns a message ("" = none) for the
///    record. Called at most once per flight, after the planner's AfterFault.
///  * Counts every design it uses in the DesignLog. Deterministic; no I/O; thread-compatible
///    (the library is a thread-safe cache).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/control/controller_library.h"
#include "engine/shc/arm.h"
#include "engine/shc/diagnosis.h"
#include "engine/shc/legs.h"

namespace shc {

class Reconfiguration {
 public:
  virtual ~Reconfiguration() = default;
  virtual std::optional<control::DesignRequest> Request(const FaultCondition& condition) const = 0;
  virtual std::string Redesign(const FlightContext& context, const Scene& scene,
                               const control::DesignRequest& request, std::vector<Leg>* legs, std::size_t from,
                               DesignLog* log) const = 0;
};

struct ReconfigurationSetup {
  const FlightContext& context;
  const FlightSpec& spec;
};

/// The shipped reconfigurations (registered in components.cc):
///  lmi_library  the actuator and λ of the diagnosis, an estimated λ rounded down to lambda_grid
///               (a known λ used as is), the bias if identified; per reference one design of the
///               library (Theorems 2/3 with the clearance of that reference), or in lqr mode the
///               provider's design for Λ. Parameters: lambda_grid (default: the spec's [fdd]).
///  none         never reconfigures.
std::unique_ptr<Reconfiguration> MakeLmiLibraryReconfiguration(const ComponentParams& params,
                                                               const ReconfigurationSetup& setup);
std::unique_ptr<Reconfiguration> MakeNoReconfiguration(const ComponentParams& params,
                                                       const ReconfigurationSetup& setup);

}  // namespace shc
