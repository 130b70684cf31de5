#pragma once
/// @file
/// Numerical linearisation about trim and the chapter's design model (seed Eq. E2, E130).
///
/// Full model (16 states, Euler coordinates, inputs = the 5 normalised servo positions):
///   δẋ = A_full δx + B_full δs, by central differences of EulerDerivative.
/// Design model (14 states [px py pz u v w φ θ ψ p q r a1s b1s], outputs y = [px py pz ψ]):
/// the rotor-speed and governor states x_f = [Ω ωi] are residualised (singular perturbation,
/// ẋ_f = 0), not truncated:
///   A = A_ss − A_sf A_ff⁻¹ A_fs,   B = B_s − A_sf A_ff⁻¹ B_f
/// which keeps the engine-torque/yaw coupling (docs/model.md §Reduction). Discretised at Ts by
/// zero-order hold: [Ad Bd; 0 I] = exp([A B; 0 0] Ts).

#include <Eigen/Eigenvalues>

#include "engine/common/eigen_types.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"
#include "engine/model/trim.h"

namespace shc::model {

struct FullLinearModel {
  Matrix<kEulerStates, kEulerStates> A;
  Matrix<kEulerStates, kNumActuators> B;
};

struct DesignModel {
  double Ts = 0.02;
  Matrix<kDesignStates, kDesignStates> A;     ///< continuous
  Matrix<kDesignStates, kNumActuators> B;
  Matrix<kDesignStates, kDesignStates> Ad;    ///< discrete (ZOH)
  Matrix<kDesignStates, kNumActuators> Bd;
  Matrix<kDesignOutputs, kDesignStates> C;    ///< selects px, py, pz, ψ
};

/// Central-difference Jacobians of the Euler-coordinate dynamics about (trim.state, trim.servos).
FullLinearModel LinearizeFull(const HeliParameters& params, const TrimResult& trim);

/// Residualises Ω and ωi out of `full` and discretises at `Ts`.
DesignModel ReduceToDesign(const FullLinearModel& full, double Ts);

/// Truncation (drop Ω, ωi rows and columns) — only for the test that shows why residualisation
/// is needed.
DesignModel TruncateToDesign(const FullLinearModel& full, double Ts);

/// Zero-order-hold discretisation by the matrix exponential of the augmented matrix.
void DiscretizeZoh(const MatrixXd& A, const MatrixXd& B, double Ts, MatrixXd* Ad, MatrixXd* Bd);

}  // namespace shc::model
