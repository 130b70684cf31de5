#include "engine/fdd/simplified_model.h"

#include <cmath>
#include <numbers>

#include <ceres/jet.h>

#include "engine/common/check.h"
#include "engine/model/mixing.h"
#include "engine/model/state.h"

namespace shc::fdd {
namespace {

constexpr double kPi = std::numbers::pi;
// Full Newton steps of the inflow iteration from the hover inflow; quadratic convergence makes
// the value and its derivatives converge to machine precision near hover in far fewer steps.
constexpr int kInflowNewtonSteps = 6;
// Smoothing of |·| at 0 in the fin's onset-flow speed [m/s]: keeps the Jacobian finite at hover.
constexpr double kSpeedSmoothing = 1e-3;

using std::cos;
using std::sin;
using std::sqrt;
using std::tan;
using std::abs;

template <typename T>
using StateT = Eigen::Matrix<T, kStates, 1>;
template <typename T>
using InputT = Eigen::Matrix<T, kInputs, 1>;

// ẋ = f_c(x, u) without the trim offset. Equations in the file comment of simplified_model.h and
// docs/fdd.md §1; they follow engine/model/airframe.cc term by term where kept.
// flatten: inline the Jet arithmetic (about 40% of the EKF step was call and copy overhead of
// out-of-line Jet operators); the operations and their order are unchanged.
template <typename T>
[[gnu::flatten]] StateT<T> RawDerivative(const SimplifiedCoefficients& c, const StateT<T>& x, const InputT<T>& s) {
  // Constant coefficients stay double (double × Jet scales the derivative part only; the Eigen
  // expressions, hence the order of the sums, are those of the all-Jet form).
  const Eigen::Matrix<T, 5, 1> controls = c.mix * s + c.mix_offset;
  // References, not copies: a Jet is 17 doubles.
  const T &dcol = controls(0), &dlon = controls(1), &dlat = controls(2), &dr = controls(3);
  const T& omega = controls(4);  // rotor at its commanded speed

  const T &u = x(3), &v = x(4), &w = x(5);
  const T &phi = x(6), &theta = x(7), &psi = x(8);
  const T &p = x(9), &q = x(10), &r = x(11);
  const T &a1 = x(12), &b1 = x(13);
  const T sphi = sin(phi), cphi = cos(phi), sth = sin(theta), cth = cos(theta);
  const T spsi = sin(psi), cpsi = cos(psi);
  Eigen::Matrix<T, 3, 3> r_nb;
  r_nb << cth * cpsi, sphi * sth * cpsi - cphi * spsi, cphi * sth * cpsi + sphi * spsi,
      cth * spsi, sphi * sth * spsi + cphi * cpsi, cphi * sth * spsi - sphi * cpsi, -sth,
      sphi * cth, cphi * cth;
  const Eigen::Matrix<T, 3, 1> v_b(u, v, w);
  const Eigen::Vector3d wind_n(c.wind_n, c.wind_e, c.wind_d);
  const Eigen::Matrix<T, 3, 1> air = v_b - r_nb.transpose() * wind_n;
  const T &ua = air(0), &va = air(1), &wa = air(2);

  // Main rotor: momentum-theory inflow by full Newton steps (docs/model.md §2.4, no CT clip).
  const T tip = omega * c.radius;
  const T mu2 = (ua * ua + va * va) / (tip * tip);
  const T mu_z = wa / tip;
  const T pitch_term = dcol * (1.0 / 3.0 + 0.5 * mu2);  // loop-invariant part of CT
  T lambda = T(c.inflow_start);
  T ct = T(0.0);
  for (int i = 0; i < kInflowNewtonSteps; ++i) {
    ct = 0.5 * c.a_sigma * (pitch_term + 0.5 * (mu_z - lambda));
    const T slip = lambda - mu_z;
    const T big = mu2 + slip * slip;
    const T root = sqrt(big);
    const T g = 2.0 * c.eta * lambda * root - ct;
    const T dg = 2.0 * c.eta * root + 2.0 * c.eta * lambda * slip / root + 0.25 * c.a_sigma;
    lambda = lambda - g / dg;
  }
  ct = 0.5 * c.a_sigma * (pitch_term + 0.5 * (mu_z - lambda));
  const T thrust_scale = c.rho * tip * tip * c.disk;
  const T thrust = ct * thrust_scale;
  const T v_induced = lambda * tip;
  const T cq = ct * (lambda - mu_z) + c.cd0 * c.sigma / 8.0 * (1.0 + 7.0 * mu2 / 3.0);
  const T q_main = cq * thrust_scale * c.radius;

  // Flapping (§2.5, R1), without the ∂a1/∂μz term (∝ μ², zero at hover).
  const T speed_ratio = omega / c.nominal_speed;
  const T tau_e = 16.0 / (c.bar_lock * omega);
  const T a_lon = c.a_lon * speed_ratio * speed_ratio;
  const T b_lat = c.b_lat * speed_ratio * speed_ratio;
  const T da1_dmu = 2.0 * c.k_mu * (4.0 * dcol / 3.0 - lambda);
  const T a1_dot = -q - a1 / tau_e + da1_dmu * ua / tip / tau_e + a_lon / tau_e * dlon;
  const T b1_dot = -p - b1 / tau_e - c.dihedral_sign * da1_dmu * va / tip / tau_e + b_lat / tau_e * dlat;
  const T hub = c.hub_stiffness + thrust * c.hub_height;

  // Fuselage (§2.7, R2).
  const T w_rel = wa + c.downwash_sign * v_induced;
  const T v_inf = sqrt(ua * ua + va * va + w_rel * w_rel);
  const T x_fus = -0.5 * c.rho * c.sx * ua * v_inf;
  const T y_fus = -0.5 * c.rho * c.sy * va * v_inf;
  const T z_fus = -0.5 * c.rho * c.sz * w_rel * v_inf;

  // Tail rotor with hover derivatives (§2.9), its torque, and the fin (§2.10); no wake factor.
  const T tail_tip = c.tail_gear * omega * c.tail_radius;
  const T tip_ratio = omega / c.nominal_speed;
  const T w_tr = wa + c.tail_arm * q;
  const T v_tr = va - c.tail_arm * r + c.tail_height * p;
  const T y_tr = c.mass * (c.ydr * tip_ratio * tip_ratio * dr + c.yv * tip_ratio * v_tr);
  const T tail_scale = c.blockage * c.rho * tail_tip * tail_tip * c.tail_disk;
  const T ct_tr = -y_tr / tail_scale;
  const T mu_tr2 = (ua * ua + w_tr * w_tr) / (tail_tip * tail_tip);
  const T mu_z_tr = v_tr / tail_tip;
  const T lambda_tr =
      mu_z_tr - 2.0 * (2.0 * ct_tr / (c.tail_slope * c.tail_sigma) - dr * (1.0 / 3.0 + 0.5 * mu_tr2));
  const T cq_tr = ct_tr * (lambda_tr - mu_z_tr) + c.tail_cd0 * c.tail_sigma / 8.0 * (1.0 + 7.0 * mu_tr2 / 3.0);
  const T q_tail = cq_tr * c.rho * tail_tip * tail_tip * c.tail_disk * c.tail_radius;
  const T v_vf = va - c.fin_wash * lambda_tr * tail_tip - c.tail_arm * r;
  const T v_inf_tr = sqrt(ua * ua + w_tr * w_tr + kSpeedSmoothing * kSpeedSmoothing);
  const T y_vf = -0.5 * c.rho * c.fin_area * (c.fin_slope * v_inf_tr + abs(v_vf)) * v_vf;

  // Rotor speed held at Ωc (residualised Ω, as the design model): Ω' = −r' + (Qe − Qmr −
  // ntr Qtr)/Irot = 0 gives Qe = Qmr + ntr Qtr + Irot r', i.e. the yaw equation below with the
  // inertia Izz + Irot.
  const T rotor_torque = q_main + c.tail_gear * q_tail;

  const T fx = -thrust * a1 + x_fus;
  const T fy = thrust * b1 + y_fus + y_tr + y_vf;
  const T fz = -thrust + z_fus;
  const T ml = hub * b1 + (y_vf + y_tr) * c.tail_height;
  const T mm = hub * a1;
  const T mn = -rotor_torque - (y_vf + y_tr) * c.tail_arm;

  StateT<T> dx;
  dx.template segment<3>(0) = r_nb * v_b;
  dx(3) = v * r - w * q - c.gravity * sth + fx / c.mass;
  dx(4) = w * p - u * r + c.gravity * sphi * cth + fy / c.mass;
  dx(5) = u * q - v * p + c.gravity * cphi * cth + fz / c.mass;
  dx(6) = p + (q * sphi + r * cphi) * tan(theta);
  dx(7) = q * cphi - r * sphi;
  dx(8) = (q * sphi + r * cphi) / cth;
  dx(9) = q * r * (c.iyy - c.izz) / c.ixx + ml / c.ixx;
  dx(10) = p * r * (c.izz - c.ixx) / c.iyy + mm / c.iyy;
  dx(11) = (p * q * (c.ixx - c.iyy) + mn) / (c.izz + c.rotating_inertia);
  dx(12) = a1_dot;
  dx(13) = b1_dot;
  return dx;
}

template <typename T>
StateT<T> RungeKutta(const SimplifiedCoefficients& c, double h, const StateT<T>& x, const InputT<T>& s) {
  const State& offset = c.offset;
  const StateT<T> k1 = RawDerivative<T>(c, x, s) + offset;
  const StateT<T> k2 = RawDerivative<T>(c, StateT<T>(x + (0.5 * h) * k1), s) + offset;
  const StateT<T> k3 = RawDerivative<T>(c, StateT<T>(x + (0.5 * h) * k2), s) + offset;
  const StateT<T> k4 = RawDerivative<T>(c, StateT<T>(x + h * k3), s) + offset;
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

double Solidity(double chord, double radius) { return 2.0 * chord / (kPi * radius); }

}  // namespace

State DesignStateOf(const model::AirframeState& x) {
  return model::ToEuler(x).head<kStates>();
}

SimplifiedModel::SimplifiedModel(const model::HeliParameters& params, const model::TrimResult& trim)
    : ts_(params.integration.control_period_s) {
  SHC_CHECK(trim.converged) << "the simplified model needs a converged trim";
  const auto& mr = params.main_rotor;
  const auto& tr = params.tail_rotor;
  const auto& af = params.airframe;
  c_.mass = params.body.mass_kg;
  c_.ixx = params.body.inertia_xx_kg_m2;
  c_.iyy = params.body.inertia_yy_kg_m2;
  c_.izz = params.body.inertia_zz_kg_m2;
  c_.rotating_inertia =
      (params.resolutions.r5_rotor_speed_minus_yaw_rate ? 1.0 : -1.0) * params.engine.rotating_inertia_kg_m2;
  c_.gravity = params.environment.gravity_m_s2;
  c_.rho = params.environment.air_density_kg_m3;
  c_.wind_n = params.environment.wind_north_m_s;
  c_.wind_e = params.environment.wind_east_m_s;
  c_.wind_d = params.environment.wind_down_m_s;
  c_.radius = mr.radius_m;
  c_.disk = kPi * mr.radius_m * mr.radius_m;
  c_.sigma = Solidity(mr.chord_m, mr.radius_m);
  c_.a_sigma = mr.lift_slope_per_rad * c_.sigma;
  c_.eta = mr.wake_contraction;
  c_.cd0 = mr.drag_coefficient;
  c_.nominal_speed = mr.nominal_speed_rad_s;
  c_.hub_stiffness = mr.hub_stiffness_n_m_rad;
  c_.hub_height = mr.hub_height_m;
  c_.bar_lock = mr.bar_lock_number;
  c_.a_lon = mr.longitudinal_flap_gain_rad_rad;
  c_.b_lat = mr.lateral_flap_gain_rad_rad;
  c_.k_mu = mr.speed_flap_scaling;
  c_.dihedral_sign = params.resolutions.r1_dihedral_away_from_wind ? 1.0 : -1.0;
  c_.downwash_sign = params.resolutions.r2_fuselage_downwash ? -1.0 : 1.0;
  c_.inflow_start = trim.outputs.inflow_ratio;
  c_.tail_gear = tr.gear_ratio;
  c_.tail_radius = tr.radius_m;
  c_.tail_disk = kPi * tr.radius_m * tr.radius_m;
  c_.tail_sigma = Solidity(tr.chord_m, tr.radius_m);
  c_.tail_slope = tr.lift_slope_per_rad;
  c_.tail_cd0 = tr.drag_coefficient;
  c_.tail_arm = tr.arm_m;
  c_.tail_height = tr.height_m;
  c_.blockage = 1.0 - 0.75 * af.fin_area_m2 / c_.tail_disk;
  c_.yv = tr.side_velocity_derivative_per_s.front();
  c_.ydr = tr.pitch_derivative_m_s2_rad.front();
  c_.fin_area = af.fin_area_m2;
  c_.fin_slope = af.fin_lift_slope_per_rad;
  c_.fin_wash = af.fin_tail_wash_fraction;
  c_.sx = af.fuselage_frontal_area_m2;
  c_.sy = af.fuselage_side_area_m2;
  c_.sz = af.fuselage_vertical_area_m2;
  c_.mix = model::ControlsFromServosJacobian(params.actuators);
  const model::RotorControls zero =
      model::ControlsFromServos(params.actuators, mr, tr, model::ServoVector::Zero());
  c_.mix_offset << zero.collective_rad, zero.longitudinal_rad, zero.lateral_rad, zero.tail_pitch_rad,
      zero.rotor_speed_command_rad_s;

  trim_state_ = DesignStateOf(trim.state);
  trim_input_ = trim.servos;
  c_.offset.setZero();
  c_.offset = -RawDerivative<double>(c_, trim_state_, trim_input_);
}

State SimplifiedModel::Derivative(const State& x, const Input& u) const {
  return RawDerivative<double>(c_, x, u) + c_.offset;
}

State SimplifiedModel::Step(const State& x, const Input& u) const {
  return RungeKutta<double>(c_, ts_, x, u);
}

SimplifiedModel::Linearisation SimplifiedModel::StepWithJacobians(const State& x, const Input& u) const {
  // f_c does not read the position p_N (states 0..2): ∂f/∂p_N is exactly the identity on p_N and
  // zero elsewhere, so the Jets carry only the other 11 states and the 5 inputs. Forward mode
  // computes every direction independently, so the remaining entries are the same numbers as
  // with all 19 directions; 16 directions also fill whole SIMD packets.
  static_assert(kPositionRows.start == 0);
  constexpr int kFirstActive = kPositionRows.size;
  constexpr int kActiveStates = kStates - kFirstActive;
  using Jet = ceres::Jet<double, kActiveStates + kInputs>;
  StateT<Jet> xj;
  InputT<Jet> uj;
  for (int i = 0; i < kFirstActive; ++i) xj(i) = Jet(x(i));
  for (int i = kFirstActive; i < kStates; ++i) xj(i) = Jet(x(i), i - kFirstActive);
  for (int i = 0; i < kInputs; ++i) uj(i) = Jet(u(i), kActiveStates + i);
  const StateT<Jet> next = RungeKutta<Jet>(c_, ts_, xj, uj);
  Linearisation out;
  out.F.leftCols<kFirstActive>().setZero();
  out.F.topLeftCorner<kFirstActive, kFirstActive>().setIdentity();
  for (int i = 0; i < kStates; ++i) {
    out.next(i) = next(i).a;
    out.F.row(i).tail<kActiveStates>() = next(i).v.head<kActiveStates>().transpose();
    out.G.row(i) = next(i).v.tail<kInputs>().transpose();
  }
  return out;
}

MeasurementMatrix SimplifiedModel::MeasurementJacobian() {
  MeasurementMatrix h = MeasurementMatrix::Zero();
  h.leftCols<kMeasurements>().setIdentity();
  return h;
}

}  // namespace shc::fdd
