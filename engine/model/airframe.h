#pragma once
/// @file
/// Continuous-time dynamics of the X-Cell 60 SE airframe (Gavrilets 2015; docs/model.md §2):
/// 6-DOF rigid body with quaternion attitude, main-rotor thrust by the momentum-theory inflow
/// iteration, lumped rotor/Bell-Hiller flapping (a1, b1), engine + PI governor, fuselage, main-rotor
/// wake factor, linear tail rotor, vertical fin and horizontal stabiliser, with the sign
/// resolutions R1–R9 as switches (Resolutions).
///
///   u' = v r − w q + g_x + (Xmr + Xfus)/m            p' = q r (Iyy − Izz)/Ixx + (Lmr + Lvf + Ltr)/Ixx
///   v' = w p − u r + g_y + (Ymr + Yfus + Ytr + Yvf)/m q' = p r (Izz − Ixx)/Iyy + (Mmr + Mht)/Iyy
///   w' = u q − v p + g_z + (Zmr + Zfus + Zht)/m       r' = p q (Ixx − Iyy)/Izz + (−Qe + Nvf + Ntr)/Izz
///   a1' = −q − a1/τe + (1/τe)[∂a1/∂μ · ua/ΩR + ∂a1/∂μz · wa/ΩR] + (Aδlon/τe) δlon
///   b1' = −p − b1/τe + (1/τe) ∂b1/∂μv · va/ΩR + (Bδlat/τe) δlat                    (R1)
///   Ω'  = −r' + (Qe − Qmr − ntr Qtr)/Irot                                             (R5)
///   ωi' = Ωc − Ω (frozen while the throttle saturates in the direction of the error)
///
/// Pure functions: no state, no allocation, no I/O. Thread-safe.

#include "engine/common/eigen_types.h"
#include "engine/model/mixing.h"
#include "engine/model/parameters.h"
#include "engine/model/state.h"

namespace shc::model {

/// Main-rotor thrust and inflow at one operating point (docs/model.md §2.4).
struct InflowSolution {
  double thrust_coefficient = 0.0;   ///< CT after clipping to ±CTmax
  double inflow_ratio = 0.0;         ///< λ0
  int iterations = 0;
  bool converged = false;
};

/// Solves CT = (aσ/2)[θ0(1/3 + μ²/2) + (μz − λ0)/2], λ0 = CT/(2ηw√Λ), Λ = μ² + (λ0 − μz)², by the
/// source's damped Newton steps (f = newton_damping) followed by full Newton steps near the root,
/// from a fixed start, so the result is a pure function of (μ, μz, θ0).
InflowSolution SolveInflow(const MainRotorParameters& rotor, double advance_ratio, double axial_ratio,
                           double collective_rad);

/// Diagnostic quantities of one evaluation; every force in N, moment in N m, body axes.
struct AirframeOutputs {
  double thrust_n = 0.0;
  double inflow_ratio = 0.0;
  double induced_velocity_m_s = 0.0;
  double main_rotor_torque_n_m = 0.0;
  double tail_thrust_n = 0.0;          ///< Ytr (negative = normal anti-torque thrust to the left)
  double tail_torque_n_m = 0.0;
  double engine_torque_n_m = 0.0;
  double throttle = 0.0;               ///< δt ∈ [0, 1]
  double wake_factor = 0.0;            ///< Kλ
  Vector3d force_B = Vector3d::Zero();     ///< total aerodynamic force
  Vector3d moment_B = Vector3d::Zero();    ///< total moment about the c.g. (incl. −Qe)
};

/// Switches for tests of the rigid body alone.
struct DynamicsOptions {
  bool aerodynamics = true;  ///< false: no rotor, engine or airframe forces; rotor states frozen
  bool gravity = true;
};

/// ẋ = f(x, controls). `outputs` may be null.
AirframeState AirframeDerivative(const HeliParameters& params, const AirframeState& x,
                                 const RotorControls& controls, const DynamicsOptions& options = {},
                                 AirframeOutputs* outputs = nullptr);

/// The same dynamics in Euler coordinates (φ, θ, ψ) for linearisation (kinematics
/// φ' = p + (q sinφ + r cosφ) tanθ, θ' = q cosφ − r sinφ, ψ' = (q sinφ + r cosφ)/cosθ).
EulerState EulerDerivative(const HeliParameters& params, const EulerState& x,
                           const RotorControls& controls);

/// Kinetic energy ½ m |v|² + ½ ωᵀ I ω [J] and body angular momentum I ω [N m s], for tests.
double KineticEnergy(const HeliParameters& params, const AirframeState& x);
Vector3d AngularMomentumNed(const HeliParameters& params, const AirframeState& x);

}  // namespace shc::model
