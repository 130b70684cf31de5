#include "tests/fdd/fdd_test_support.h"

#include "engine/common/check.h"
#include "engine/control/dare.h"
#include "engine/model/linearize.h"
#include "engine/model/trim.h"

namespace shc::fdd::test {

Matrix<kInputs, kStates> HoverLqrGain(const model::HeliParameters& params) {
  const model::TrimResult trim = model::Trim(params, 0.0);
  SHC_CHECK(trim.converged);
  const model::DesignModel design =
      model::ReduceToDesign(model::LinearizeFull(params, trim), params.integration.control_period_s);
  // Bryson weights: 1 m, 1 m/s, 0.3 rad, 1 rad/s, 0.3 rad of flapping; 0.3 of servo travel.
  Vector<kStates> q;
  q << 1, 1, 1, 1, 1, 1, 11, 11, 11, 1, 1, 1, 1, 1;
  constexpr int kControlled = 4;  // left, right, back, tail; the rotor speed stays at Ωnom
  const MatrixXd Q = q.asDiagonal();
  const MatrixXd R = MatrixXd::Identity(kControlled, kControlled) * 11.0;
  const control::DareResult dare =
      control::SolveDare(design.Ad, design.Bd.leftCols(kControlled), Q, R);
  SHC_CHECK(dare.outcome == control::DareOutcome::kSuccess) << dare.message;
  Matrix<kInputs, kStates> K = Matrix<kInputs, kStates>::Zero();
  K.topRows<kControlled>() = dare.K;
  return K;
}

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
