#pragma once
/// @file
/// The fault-free hover controller of the FDD flights (LNN training, threshold calibration, tests):
/// an LQR v = u* + K (x − x*) on the residualised design model (model::ReduceToDesign at the
/// control period Ts) from control::SolveDare, with Bryson-style weights
///     Q = diag(1/x_max²): 1 m, 1 m/s, 0.3 rad, 1 rad/s, 0.3 rad of flapping,
///     R = (1/0.3²) I on the four failable servos (0.3 of the normalised travel).
/// The rotor-speed channel is not used (row 4 of K is zero; the governor holds Ωnom).
///
/// Deterministic and reentrant (no shared state).

#include <string>

#include "engine/fdd/simplified_model.h"
#include "engine/model/parameters.h"

namespace shc::fdd {

/// Outcome of SolveHoverLqr: a trim that does not converge or a DARE without a stabilising
/// solution is a result (`ok = false` with a message), not a throw.
struct HoverLqrResult {
  bool ok = false;
  Matrix<kInputs, kStates> gain = Matrix<kInputs, kStates>::Zero();  ///< K (5×14)
  std::string message;                                               ///< why, when !ok
};

/// Trims `params` at hover, reduces to the design model and solves the LQR.
HoverLqrResult SolveHoverLqr(const model::HeliParameters& params);

/// SolveHoverLqr(params).gain. @throws std::logic_error if the trim or the DARE fails (use
/// SolveHoverLqr for user-supplied models).
Matrix<kInputs, kStates> HoverLqrGain(const model::HeliParameters& params);

}  // namespace shc::fdd
