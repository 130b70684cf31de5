#pragma once
// Shared fixtures of the FDD tests: the hover LQR used as the fault-free controller, the flight
// setup built once per test binary, and trained LNN weights.

#include "engine/fdd/fdd_flight.h"
#include "engine/fdd/lnn.h"
#include "engine/fdd/lnn_training.h"

namespace shc::fdd::test {

/// LQR gain K (5×14) of v = u* + K (x − x*) on the design model (ReduceToDesign at Ts), from
/// control::SolveDare with Bryson-style weights; the rotor-speed channel is not used (row 4 = 0).
Matrix<kInputs, kStates> HoverLqrGain(const model::HeliParameters& params);

/// Default parameters, hover trim, simplified model and HoverLqrGain; built on first use.
const FddFlightSetup& DefaultSetup();

/// Training options used by the tests (a reduced version of the shipped job).
LnnTrainingOptions TestTrainingOptions();

/// LNN weights trained with TestTrainingOptions on DefaultSetup(); trained on first use.
const LnnTrainingResult& TrainedLnn();

}  // namespace shc::fdd::test
