#pragma once
// Fixtures that several test binaries build the same way, each built once per binary on first
// use (read-only; a test that needs other parameters builds its own).

#include "engine/control/helicopter_synthesis.h"
#include "engine/fdd/lnn.h"
#include "engine/model/parameters.h"
#include "engine/shc/flight.h"

namespace shc::test {

/// MakeFlightContext(default parameters, untrained LNN weights).
inline const FlightContext& DefaultFlightContext() {
  static const FlightContext context = MakeFlightContext(model::HeliParameters{}, fdd::LnnWeights{});
  return context;
}

/// MakeHoverDesignBasis(default parameters).
inline const control::HelicopterDesignBasis& DefaultHoverDesignBasis() {
  static const control::HelicopterDesignBasis basis = control::MakeHoverDesignBasis(model::HeliParameters{});
  return basis;
}

}  // namespace shc::test
