#pragma once
/// @file
/// The EKF's simplified nonlinear discrete-time helicopter model, seed Eq. (1):
///     x(k) = f(x(k−1), u(k−1)),    y(k) = H x(k)
/// State (14, the design layout of engine/model/state.h):
///     x = [p_N (3) | u v w | φ θ ψ | p q r | a1 b1]       [m, m/s, rad, rad/s, rad]
/// Input (5): the actuator outputs u = [s_L s_R s_B s_T s_ω], normalised servo positions.
/// Measurements (12): y = [p_N | v_B | φ θ ψ | p q r] = H x (H selects the first 12 states).
///
/// Simplifications against the plant (docs/fdd.md §1): the rotor turns at its commanded speed
/// Ω = Ωc (no governor states; Ω' = 0 makes Qe = Qmr + ntr Qtr + Irot r', so the yaw inertia
/// is Izz + Irot, as in the residualised design model);
/// thrust and inflow by a fixed number of full Newton steps from the hover inflow; no wake factor,
/// no stabiliser, no ∂a1/∂μz term, tail-rotor derivatives at their hover values. A constant
/// offset d makes the hover trim of the plant an exact equilibrium: f_c(x*, u*) = 0. The
/// continuous model ẋ = f_c(x, u) is discretised by one RK4 step over Ts with u held.
///
/// Jacobians F = ∂f/∂x (14×14) and G = ∂f/∂u (14×5) by Ceres automatic differentiation.
/// No heap allocation in any member function; thread-safe (const).

#include "engine/common/eigen_types.h"
#include "engine/model/parameters.h"
#include "engine/model/trim.h"

namespace shc::fdd {

inline constexpr int kStates = 14;
inline constexpr int kInputs = 5;
inline constexpr int kMeasurements = 12;
inline constexpr int kFailable = 4;  ///< left, right, back, tail (ωr never fails, seed §3)

/// Rows of the state: the six force/moment equations whose per-row estimates form the LNN input.
inline constexpr Slice kPositionRows{0, 3};
inline constexpr Slice kVelocityRows{3, 3};
inline constexpr Slice kAttitudeRows{6, 3};
inline constexpr Slice kRateRows{9, 3};
inline constexpr int kFlapARow = 12;
inline constexpr int kFlapBRow = 13;
static_assert(kFlapBRow + 1 == kStates);

using State = Vector<kStates>;
using Input = Vector<kInputs>;
using MeasurementVector = Vector<kMeasurements>;
using StateMatrix = Matrix<kStates, kStates>;
using InputMatrix = Matrix<kStates, kInputs>;
using MeasurementMatrix = Matrix<kMeasurements, kStates>;

/// Constants of the simplified model, all derived from HeliParameters (units as there).
struct SimplifiedCoefficients {
  double mass = 0, ixx = 0, iyy = 0, izz = 0, gravity = 0, rho = 0;
  double rotating_inertia = 0;  ///< Irot, added to Izz by the residualised rotor speed
  double wind_n = 0, wind_e = 0, wind_d = 0;
  // main rotor
  double radius = 0, disk = 0, sigma = 0, a_sigma = 0, eta = 0, cd0 = 0, nominal_speed = 0;
  double hub_stiffness = 0, hub_height = 0, bar_lock = 0, a_lon = 0, b_lat = 0, k_mu = 0;
  double dihedral_sign = 1, downwash_sign = -1, inflow_start = 0.03;
  // tail rotor, fin, fuselage
  double tail_gear = 0, tail_radius = 0, tail_disk = 0, tail_sigma = 0, tail_slope = 0,
         tail_cd0 = 0, tail_arm = 0, tail_height = 0, blockage = 0, yv = 0, ydr = 0;
  double fin_area = 0, fin_slope = 0, fin_wash = 0, sx = 0, sy = 0, sz = 0;
  // mixing: controls [δcol δlon δlat δr Ωc] = mix · s + mix_offset
  Matrix<5, 5> mix = Matrix<5, 5>::Zero();
  Vector<5> mix_offset = Vector<5>::Zero();
  /// Constant added to f_c so that the plant's trim is an equilibrium of this model.
  State offset = State::Zero();
};

/// The simplified model with its discretisation.
class SimplifiedModel {
 public:
  /// @param params plant parameters; @param trim the plant's hover (or level-flight) trim, whose
  ///   state and servos become an exact equilibrium of this model. Ts = control_period_s.
  SimplifiedModel(const model::HeliParameters& params, const model::TrimResult& trim);

  /// ẋ = f_c(x, u) (continuous, with the trim offset).
  State Derivative(const State& x, const Input& u) const;
  /// x(k) = f(x(k−1), u(k−1)): one RK4 step over Ts.
  State Step(const State& x, const Input& u) const;

  struct Linearisation {
    State next;        ///< f(x, u)
    StateMatrix F;     ///< ∂f/∂x
    InputMatrix G;     ///< ∂f/∂u
  };
  /// f(x, u) with F and G by forward-mode automatic differentiation (ceres::Jet).
  Linearisation StepWithJacobians(const State& x, const Input& u) const;

  /// The selection H with y = H x.
  static MeasurementMatrix MeasurementJacobian();

  /// Design-layout state and servos of the trim this model was built about.
  const State& trim_state() const { return trim_state_; }
  const Input& trim_input() const { return trim_input_; }
  double Ts() const { return ts_; }
  const SimplifiedCoefficients& coefficients() const { return c_; }

 private:
  SimplifiedCoefficients c_;
  State trim_state_;
  Input trim_input_;
  double ts_;
};

/// Design-layout (14) state of a plant airframe state: Euler angles from the quaternion.
State DesignStateOf(const model::AirframeState& x);

}  // namespace shc::fdd
