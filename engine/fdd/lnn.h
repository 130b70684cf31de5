#pragma once
/// @file
/// Linear neurons of seed Eq. (E104), one per failable actuator: a = W p + b.
///
/// p ∈ ℝ⁶ holds the per-equation estimates of the faulty actuator's manipulated variable from the
/// six force/moment rows (u, v, w, p, q, r) of Eq. (3) (identification.h); a is the combined
/// estimate û [normalised servo units]. W (1×6) and b come from training (lnn_training.h).

#include <array>

#include "engine/common/eigen_types.h"
#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

inline constexpr int kLnnInputs = 6;
/// State rows whose per-equation estimates form p, in order: u v w p q r.
inline constexpr std::array<int, kLnnInputs> kLnnRows = {3, 4, 5, 9, 10, 11};
using LnnInput = Vector<kLnnInputs>;

struct LinearNeuron {
  LnnInput W = LnnInput::Constant(1.0 / kLnnInputs);
  double b = 0.0;
  double Evaluate(const LnnInput& p) const { return W.dot(p) + b; }
};

/// One neuron per failable actuator (left, right, back, tail).
struct LnnWeights {
  std::array<LinearNeuron, kFailable> neuron;
};

}  // namespace shc::fdd
