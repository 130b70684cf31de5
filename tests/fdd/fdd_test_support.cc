#include "tests/fdd/fdd_test_support.h"

#include "engine/fdd/hover_lqr.h"

namespace shc::fdd::test {

const FddFlightSetup& DefaultSetup() {
  static const FddFlightSetup setup = [] {
    const model::HeliParameters params;
    return MakeFddFlightSetup(params, HoverLqrGain(params));
  }();
  return setup;
}

LnnTrainingOptions TestTrainingOptions() {
  // λ values deliberately different from the ones the tests fly (0.3, 0.5, 0.6, 0.7 are
  // interpolated or, for 0.3, slightly extrapolated).
  LnnTrainingOptions o;
  o.effectiveness = {0.35, 0.45, 0.65, 0.8};
  return o;
}

const LnnTrainingResult& TrainedLnn() {
  static const LnnTrainingResult result = TrainLnn(DefaultSetup(), TestTrainingOptions());
  return result;
}

}  // namespace shc::fdd::test
