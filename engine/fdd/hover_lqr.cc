#include "engine/fdd/hover_lqr.h"

#include "engine/common/check.h"
#include "engine/control/dare.h"
#include "engine/model/linearize.h"
#include "engine/model/trim.h"

namespace shc::fdd {

HoverLqrResult SolveHoverLqr(const model::HeliParameters& params) {
  HoverLqrResult result;
  const model::TrimResult trim = model::Trim(params, 0.0);
  if (!trim.converged) {
    result.message = "hover trim did not converge (max residual " + std::to_string(trim.residual_max) + ")";
    return result;
  }
  const model::DesignModel design =
      model::ReduceToDesign(model::LinearizeFull(params, trim), params.integration.control_period_s);
  // Bryson weights 1/x_max²: 1 m, 1 m/s, 0.3 rad (1/0.09 ≈ 11), 1 rad/s, 0.3 rad of flapping
  // (kept at 1: the flapping follows the cyclic within τe); 0.3 of servo travel (≈ 11).
  Vector<kStates> q;
  q << 1, 1, 1, 1, 1, 1, 11, 11, 11, 1, 1, 1, 1, 1;
  constexpr int kControlled = 4;  // left, right, back, tail; the rotor speed stays at Ωnom
  const MatrixXd Q = q.asDiagonal();
  const MatrixXd R = MatrixXd::Identity(kControlled, kControlled) * 11.0;
  const control::DareResult dare =
      control::SolveDare(design.Ad, design.Bd.leftCols(kControlled), Q, R);
  if (dare.outcome != control::DareOutcome::kSuccess) {
    result.message = std::string("hover LQR: ") + control::ToString(dare.outcome) + ": " + dare.message;
    return result;
  }
  result.gain.topRows<kControlled>() = dare.K;
  result.ok = true;
  return result;
}

Matrix<kInputs, kStates> HoverLqrGain(const model::HeliParameters& params) {
  HoverLqrResult r = SolveHoverLqr(params);
  SHC_CHECK(r.ok) << r.message;
  return r.gain;
}

}  // namespace shc::fdd
