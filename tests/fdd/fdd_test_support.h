#pragma once
// Shared fixtures of the FDD tests: the flight setup (with the hover LQR of engine/fdd/hover_lqr.h)
// built once per test binary, and trained LNN weights.

#include "engine/fdd/fdd_flight.h"
#include "engine/fdd/hover_lqr.h"
#include "engine/fdd/lnn.h"
#include "engine/fdd/lnn_training.h"

namespace shc::fdd::test {

/// Default parameters, hover trim, simplified model and HoverLqrGain; built on first use.
const FddFlightSetup& DefaultSetup();

/// Training options used by the tests (a reduced version of the shipped job).
LnnTrainingOptions TestTrainingOptions();

/// LNN weights trained with TestTrainingOptions on DefaultSetup(); trained on first use.
const LnnTrainingResult& TrainedLnn();

}  // namespace shc::fdd::test
