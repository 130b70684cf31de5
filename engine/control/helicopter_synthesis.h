#pragma once
/// @file
/// Anti-windup synthesis (Theorems 2 and 3, anti_windup.h) on the X-Cell 60 hover design model
/// (model::ReduceToDesign: 14 states [px py pz u v w φ θ ψ p q r a1s b1s], 5 normalised servo
/// inputs, outputs y = [px py pz ψ]) with the chapter's weights (seed §7.2, E131).
///
/// Post-fault model (seed E111): B0 = Bd Λ̂, built by BuildExtendedSystem with the
/// effectiveness Λ̂. Saturation headroom (docs/lmi.md §2): the command is limited to |v_i| <= 1
/// (chapter E110, σ acts on v); the AHC output c_i = λ_i v_i + (1 - λ_i) ū_i then never exceeds
/// 1 either (a convex combination of v_i and ū_i, |ū_i| <= 1). At hover the faulty actuator must
/// still deliver its trim position s_i, so the equilibrium command is
///     v_eq,i = (s_i - (1 - λ_i) ū_i) / λ_i       (healthy: v_eq,i = s_i)
/// and the symmetric headroom of the deviation v - v_eq is u0_i = 1 - |v_eq,i|. Healthy hover:
/// u0 = 1 - |s_trim| ≈ [0.636 0.648 0.642 0.792 1].
///
/// Theorem 3 here is "Theorem 2 plus an obstacle": reference shape Rs = I (so λ plays η's role),
/// no extra η requirement, and the obstacle block W0 - L W L' >= 0 with L = the three position
/// rows and W0 = c² I, c = the obstacle clearance [m] from the equilibrium: the projection of
/// the invariant set S on the positions lies in the ball of radius c about the equilibrium.
///
/// The problem needs no scaling on this model: CSDP converges (code 0) in ≈ 0.7–1.0 s per
/// 18-state solve (docs/lmi.md §6 has the figures).
///
/// Thread-safety: pure functions (the SDP solve takes the process-wide CSDP lock).

#include <limits>
#include <string>

#include "engine/common/eigen_types.h"
#include "engine/control/anti_windup.h"
#include "engine/model/linearize.h"
#include "engine/model/parameters.h"

namespace shc::control {

/// Everything about the plant the synthesis needs: design model, trim servos, model identity.
struct HelicopterDesignBasis {
  bool trim_converged = false;
  model::DesignModel design;  ///< discrete Ad (14x14), Bd (14x5), C (4x14), Ts [s].
  VectorXd trim_servos;       ///< 5 normalised hover trim servo positions s_trim.
  std::string model_hash;     ///< model::ModelHash of the parameters.
};

/// Hover trim, linearisation and reduction to the design model at the control period.
/// Never throws for a non-converged trim: check trim_converged.
HelicopterDesignBasis MakeHoverDesignBasis(const model::HeliParameters& params);

/// The chapter's LQR weights (seed §7.2, E131) for the 18-state extended system:
/// Qx = diag(0 0 0 0.01 0.01 0.01 3 1 0.02 0 0 0 0.1 0.1 0.001 0.001 0.003 0.01),
/// Qu = diag(1 1 1 0.5 0.1).
LqrWeights ChapterWeights();

/// Equilibrium command and symmetric headroom (see the file comment).
struct Headroom {
  bool holdable = false;      ///< every |v_eq,i| < 1 and every faulty λ_i >= kMinEffectiveness.
  VectorXd equilibrium_command;  ///< v_eq (5).
  VectorXd levels;            ///< u0 = 1 - |v_eq| (5), the AntiWindupOptions saturation levels.
  std::string message;        ///< why not holdable.
};

/// Smallest effectiveness for which a design is attempted: below it the faulty actuator can no
/// longer hold its trim position through the command (v_eq grows as 1/λ) and a stuck-actuator
/// trim (other actuators re-trimmed) is not modelled.
inline constexpr double kMinEffectiveness = 0.05;

/// Headroom for effectiveness λ (5, entries in [0, 1]) and bias ū (5, absolute normalised
/// servo units, |ū_i| <= 1; used only where λ_i < 1). Conservative over a cell of the library
/// grid: if lambda_width/bias_width > 0, v_eq,i is evaluated at the four corners of
/// [λ_i, min(1, λ_i + lambda_width)] x [ū_i, ū_i + bias_width] for every faulty i and the
/// largest |v_eq,i| is used (v_eq is monotone in each argument, so the corners are extreme).
Headroom SaturationHeadroom(const VectorXd& trim_servos, const VectorXd& effectiveness,
                            const VectorXd& bias, double lambda_width = 0.0,
                            double bias_width = 0.0);

/// One synthesis request on the helicopter.
struct HelicopterSynthesisRequest {
  VectorXd effectiveness;     ///< Λ̂ diagonal (5); empty = healthy.
  VectorXd saturation_levels; ///< u0 (5); empty = SaturationHeadroom(trim, Λ̂, 0).
  /// Obstacle clearance c [m] from the equilibrium; +inf = no obstacle (Theorem 2).
  double obstacle_clearance_m = std::numeric_limits<double>::infinity();
  LqrWeights weights = ChapterWeights();
  AntiWindupOptions options;  ///< saturation_levels are overwritten by the field above.
};

/// The extended system the design is for, and the design itself.
struct HelicopterSynthesis {
  ExtendedSystem system;
  AntiWindupResult result;
  bool theorem3 = false;      ///< an obstacle clearance was imposed.
  VectorXd saturation_levels; ///< u0 used.
};

/// Builds the extended system (post-fault B0 = Bd Λ̂) and runs Theorem 2, or Theorem 3 when
/// the clearance is finite. A non-holdable trim, a clearance <= 0 or any LMI/verification
/// failure gives outcome kInfeasibleSynthesis (data, never a throw).
/// @throws std::logic_error on wrong sizes (programmer errors).
HelicopterSynthesis SynthesizeHelicopter(const HelicopterDesignBasis& basis,
                                         const HelicopterSynthesisRequest& request);

/// 3 x N selection of the position states px, py, pz (the first three of x = [xh; e]).
MatrixXd PositionSelection(int num_states);

}  // namespace shc::control
