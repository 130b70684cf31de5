#pragma once
/// @file
/// Continuous Dryden turbulence, MIL-F-8785C §3.7 low-altitude model (docs/world.md), sampled
/// exactly at a fixed step.
///
/// Axes: u along the mean wind (the direction it blows towards), v across it (90° to the right,
/// seen from above), w vertical, positive down (NED). Units: m, s, m/s.
///
/// Low altitude, h in ft (h = altitude_m / 0.3048, 10 ft ≤ h ≤ 1000 ft):
///   σ_w = 0.1 W20,  σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4,
///   L_w = h,        L_u = L_v = h / (0.177 + 0.000823 h)^1.2      (lengths converted back to m).
/// Forming filters of MIL-F-8785C (not the MIL-HDBK-1797 form with 2L_v, 2L_w, which gives the same
/// spectra), T = L/V:
///   H_u(s) = σ_u √(2 L_u/(π V)) / (1 + T_u s),
///   H_v(s) = σ_v √(L_v/(π V)) (1 + √3 T_v s) / (1 + T_v s)²,   H_w likewise,
/// driven by white noise of two-sided intensity π, so that the one-sided output PSD in rad/s is
///   Φ_u(ω) = σ_u² (2 L_u/(π V)) / (1 + (T_u ω)²),
///   Φ_v(ω) = σ_v² (L_v/(π V)) (1 + 3 (T_v ω)²) / (1 + (T_v ω)²)²,   ∫₀^∞ Φ dω = σ²,
/// and the autocorrelations R_u(τ) = σ_u² e^{−τ/T_u}, R_v(τ) = σ_v² (1 − τ/(2T_v)) e^{−τ/T_v}.
///
/// Exact discretisation at the step Δt (the sampled sequence has exactly the continuous process's
/// covariance at the sample times; no Euler, no held white noise):
///   u: u_{k+1} = a u_k + σ_u √(1 − a²) n_k,  a = e^{−Δt/T_u};
///   v, w: controllable canonical state x = [x₁ x₂], ẋ₁ = x₂, ẋ₂ = −x₁/T² − 2x₂/T + √π n,
///     y = σ√(T/π)/T² (x₁ + √3 T x₂); A_d = e^{AΔt} = e^{−Δt/T} [[1 + Δt/T, Δt], [−Δt/T², 1 − Δt/T]],
///     Q_d = π ∫₀^Δt e^{−2τ/T} g gᵀ dτ with g = [τ, 1 − τ/T] (= e^{Aτ}B/√π), evaluated from the
///     moments ∫τⁿe^{−2τ/T}dτ by the incomplete-gamma series (no cancellation when Δt ≪ T), and
///     x_{k+1} = A_d x_k + chol(Q_d) n_k; stationary covariance P = diag(πT³/4, πT/4) (the
///     closed-form solution of A P + P Aᵀ + π b bᵀ = 0).
/// The initial state is drawn from P: turbulence is stationary from the first sample.
///
/// V is the mean speed of the air relative to the aircraft (in hover: the mean wind speed), with
/// the floor kMinTurbulenceAirspeed: below it the frozen-field assumption has no meaning and the
/// floor sets the longest correlation time, L/V_floor (docs/world.md). Rotational gust components
/// (p_g, q_g, r_g) are not modelled.
///
/// Fixed-size, no allocation after construction, no random generator inside: the caller supplies
/// the five standard normals of each step (a flight draws them from its own Philox stream
/// StreamId("turbulence")). Not thread-safe (one instance per flight).

#include "engine/common/eigen_types.h"

namespace shc::model {

/// Floor of the airspeed V in L/V [m/s].
inline constexpr double kMinTurbulenceAirspeed = 2.0;
/// The low-altitude model's altitude range, 10–1000 ft [m].
inline constexpr double kMinLowAltitudeM = 3.048;
inline constexpr double kMaxLowAltitudeM = 304.8;
/// Standard normals consumed per step and at Start(): u 1, v 2, w 2.
inline constexpr int kTurbulenceNormals = 5;
using TurbulenceNormals = Vector<kTurbulenceNormals>;

/// Intensities and scale lengths of the three components (u, v, w).
struct DrydenScales {
  Vector3d sigma_m_s = Vector3d::Zero();
  Vector3d length_m = Vector3d::Ones();
};

/// MIL-F-8785C low-altitude σ and L. @throws std::logic_error for W20 < 0 or an altitude outside
/// [kMinLowAltitudeM, kMaxLowAltitudeM].
DrydenScales LowAltitudeScales(double w20_m_s, double altitude_m);

/// max(speed, kMinTurbulenceAirspeed).
double TurbulenceAirspeed(double mean_air_speed_m_s);

/// One-sided PSD [(m/s)²/(rad/s)] of component `c` (0 u, 1 v, 2 w) at ω [rad/s], airspeed V [m/s].
double DrydenPsd(const DrydenScales& scales, double airspeed_m_s, int c, double omega_rad_s);
/// Autocorrelation R_c(τ) [(m/s)²] at lag τ ≥ 0 [s].
double DrydenCorrelation(const DrydenScales& scales, double airspeed_m_s, int c, double lag_s);

class DrydenTurbulence {
 public:
  /// @param airspeed_m_s V (the floor is applied here); @param step_s Δt > 0.
  DrydenTurbulence(const DrydenScales& scales, double airspeed_m_s, double step_s);

  /// Draws the state from the stationary distribution.
  void Start(const TurbulenceNormals& normals);
  /// Advances one step Δt.
  void Step(const TurbulenceNormals& normals);
  /// Gust velocity [u v w] in the mean-wind axes [m/s].
  Vector3d velocity() const;

  double airspeed() const { return airspeed_; }
  double step() const { return step_; }
  const DrydenScales& scales() const { return scales_; }
  /// Discrete model of component c ∈ {1, 2} (v, w) for tests: y_k = cᵀ x_k.
  const Matrix<2, 2>& transition(int c) const { return second_[c - 1].transition; }
  const Matrix<2, 2>& stationary_covariance(int c) const { return second_[c - 1].covariance; }
  const Vector<2>& output(int c) const { return second_[c - 1].output; }
  /// Q_d of component c ∈ {1, 2}, as chol(Q_d) chol(Q_d)ᵀ.
  Matrix<2, 2> noise_covariance(int c) const;

 private:
  struct SecondOrder {
    Matrix<2, 2> transition = Matrix<2, 2>::Identity();       // A_d
    Matrix<2, 2> noise_factor = Matrix<2, 2>::Zero();         // chol(Q_d)
    Matrix<2, 2> covariance = Matrix<2, 2>::Zero();           // P
    Vector<2> output = Vector<2>::Zero();                     // c
    Vector<2> state = Vector<2>::Zero();
  };
  static SecondOrder MakeSecondOrder(double sigma, double length, double airspeed, double step);

  DrydenScales scales_;
  double airspeed_;
  double step_;
  double u_decay_ = 0.0;   // a
  double u_gain_ = 0.0;    // σ_u √(1 − a²)
  double u_ = 0.0;
  SecondOrder second_[2];  // v, w
};

}  // namespace shc::model
