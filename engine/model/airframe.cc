#include "engine/model/airframe.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shc::model {
namespace {

constexpr double kPi = std::numbers::pi;
// Below this rotor speed [rad/s] the engine torque Pe/Ω is evaluated at this speed instead.
constexpr double kMinRotorSpeedForTorque = 1.0;
// Damped steps switch to full Newton steps once |Δλ0| is below this (quadratic convergence then).
constexpr double kFullNewtonThreshold = 1e-6;
constexpr int kMaxInflowIterations = 100;
constexpr double kInflowStart = 0.05;

double Solidity(double chord, double radius) { return 2.0 * chord / (kPi * radius); }

double Clip(double x, double limit) { return std::clamp(x, -limit, limit); }

// Shape-preserving C¹ interpolation (Fritsch–Carlson PCHIP) of a digitized derivative curve
// against edgewise airspeed, clamped at both ends. The curves are even in the airspeed (flight
// direction does not matter), so the slope at 0 is 0: a piecewise-linear table would put a kink at
// hover that no linearisation can represent (docs/model.md §2.9).
double Interpolate(const TailTable& grid, const TailTable& values, double x) {
  constexpr int n = kTailTableSize;
  if (x <= grid[0]) return values[0];
  if (x >= grid[n - 1]) return values[n - 1];
  int i = 0;
  while (i + 2 < n && x > grid[i + 1]) ++i;
  auto secant = [&](int k) { return (values[k + 1] - values[k]) / (grid[k + 1] - grid[k]); };
  auto slope = [&](int k) {
    if (k == 0) return 0.0;  // even symmetry about zero airspeed
    if (k == n - 1) return secant(n - 2);
    const double s0 = secant(k - 1), s1 = secant(k);
    if (s0 * s1 <= 0.0) return 0.0;
    const double h0 = grid[k] - grid[k - 1], h1 = grid[k + 1] - grid[k];
    const double w0 = 2 * h1 + h0, w1 = h1 + 2 * h0;
    return (w0 + w1) / (w0 / s0 + w1 / s1);
  };
  const double h = grid[i + 1] - grid[i];
  const double t = (x - grid[i]) / h;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * values[i] + (t3 - 2 * t2 + t) * h * slope(i) +
         (-2 * t3 + 3 * t2) * values[i + 1] + (t3 - t2) * h * slope(i + 1);
}

}  // namespace

InflowSolution SolveInflow(const MainRotorParameters& rotor, double mu, double mu_z,
                           double collective_rad) {
  const double a_sigma = rotor.lift_slope_per_rad * Solidity(rotor.chord_m, rotor.radius_m);
  const double eta = rotor.wake_contraction;
  const double ct_max = rotor.max_thrust_coefficient;
  InflowSolution s;
  double lambda = kInflowStart;
  for (int it = 1; it <= kMaxInflowIterations; ++it) {
    const double ct_ideal =
        0.5 * a_sigma * (collective_rad * (1.0 / 3.0 + 0.5 * mu * mu) + 0.5 * (mu_z - lambda));
    const bool clipped = std::abs(ct_ideal) > ct_max;
    const double ct = Clip(ct_ideal, ct_max);
    const double big_lambda = std::max(mu * mu + (lambda - mu_z) * (lambda - mu_z), rotor.inflow_floor);
    const double root = std::sqrt(big_lambda);
    // g(λ0) = 2ηw λ0 √Λ − CT(λ0) = 0; exact derivative for the Newton step.
    const double g = 2.0 * eta * lambda * root - ct;
    const double dg = 2.0 * eta * root + 2.0 * eta * lambda * (lambda - mu_z) / root +
                      (clipped ? 0.0 : 0.25 * a_sigma);
    const double full_step = -g / dg;
    const double step =
        std::abs(full_step) < kFullNewtonThreshold ? full_step : rotor.newton_damping * full_step;
    lambda += step;
    s.iterations = it;
    if (std::abs(step) < rotor.inflow_tolerance) {
      s.converged = true;
      break;
    }
  }
  const double ct_final = Clip(
      0.5 * a_sigma * (collective_rad * (1.0 / 3.0 + 0.5 * mu * mu) + 0.5 * (mu_z - lambda)), ct_max);
  s.thrust_coefficient = ct_final;
  s.inflow_ratio = lambda;
  return s;
}

AirframeState AirframeDerivative(const HeliParameters& params, const AirframeState& x,
                                 const RotorControls& controls, const DynamicsOptions& options,
                                 AirframeOutputs* outputs) {
  const BodyParameters& body = params.body;
  const MainRotorParameters& mr = params.main_rotor;
  const TailRotorParameters& tr = params.tail_rotor;
  const EngineParameters& engine = params.engine;
  const AirframeParameters& af = params.airframe;
  const Resolutions& res = params.resolutions;
  const double rho = params.environment.air_density_kg_m3;
  const double m = body.mass_kg;

  const Vector4d quat = x.segment<4>(kQuaternion.start);
  const Matrix3d r_nb = RotationFromQuaternion(quat);
  const Vector3d v_b = x.segment<3>(kVelocity.start);
  const double p = x(kBodyRate.start), q = x(kBodyRate.start + 1), r = x(kBodyRate.start + 2);
  const double a1 = x(kFlapA), b1 = x(kFlapB);
  const double omega = x(kRotorSpeedState);

  const Vector3d wind_n(params.environment.wind_north_m_s, params.environment.wind_east_m_s,
                        params.environment.wind_down_m_s);
  const Vector3d air_b = v_b - r_nb.transpose() * wind_n;
  const double ua = air_b(0), va = air_b(1), wa = air_b(2);

  Vector3d force = Vector3d::Zero();
  Vector3d moment = Vector3d::Zero();
  double engine_torque = 0.0;
  double a1_dot = 0.0, b1_dot = 0.0, omega_rotor_accel = 0.0, governor_dot = 0.0;
  AirframeOutputs out;

  if (options.aerodynamics) {
    // ---- main rotor: thrust, inflow, torque (§2.4) ----
    const double tip_speed = omega * mr.radius_m;
    const double sigma = Solidity(mr.chord_m, mr.radius_m);
    const double a_sigma = mr.lift_slope_per_rad * sigma;
    const double mu = std::hypot(ua, va) / tip_speed;
    const double mu_z = wa / tip_speed;
    const InflowSolution inflow = SolveInflow(mr, mu, mu_z, controls.collective_rad);
    const double disk = kPi * mr.radius_m * mr.radius_m;
    const double thrust_scale = rho * tip_speed * tip_speed * disk;
    const double thrust = inflow.thrust_coefficient * thrust_scale;
    const double v_induced = inflow.inflow_ratio * tip_speed;
    const double cq = inflow.thrust_coefficient * (inflow.inflow_ratio - mu_z) +
                      mr.drag_coefficient * sigma / 8.0 * (1.0 + 7.0 * mu * mu / 3.0);
    const double q_main = cq * thrust_scale * mr.radius_m;

    // ---- flapping (§2.5) ----
    const double speed_ratio = omega / mr.nominal_speed_rad_s;
    const double tau_e = 16.0 / (mr.bar_lock_number * omega);
    const double a_lon = mr.longitudinal_flap_gain_rad_rad * speed_ratio * speed_ratio;
    const double b_lat = mr.lateral_flap_gain_rad_rad * speed_ratio * speed_ratio;
    const double k_mu = mr.speed_flap_scaling;
    const double da1_dmu = 2.0 * k_mu * (4.0 * controls.collective_rad / 3.0 - inflow.inflow_ratio);
    const double db1_dmuv = -da1_dmu;
    const double sign_u = res.r4_sign_of_forward_speed ? (ua > 0 ? 1.0 : (ua < 0 ? -1.0 : 0.0)) : 1.0;
    const double da1_dmuz =
        k_mu * 16.0 * mu * mu / ((1.0 - 0.5 * mu * mu) * (8.0 * std::abs(mu) + a_sigma)) * sign_u;
    const double dihedral_sign = res.r1_dihedral_away_from_wind ? 1.0 : -1.0;
    a1_dot = -q - a1 / tau_e + (da1_dmu * ua / tip_speed + da1_dmuz * wa / tip_speed) / tau_e +
             a_lon / tau_e * controls.longitudinal_rad;
    b1_dot = -p - b1 / tau_e + dihedral_sign * db1_dmuv * va / tip_speed / tau_e +
             b_lat / tau_e * controls.lateral_rad;

    const double x_mr = -thrust * a1, y_mr = thrust * b1, z_mr = -thrust;
    // The c.g. offset (xc, yc) from the shaft puts the hub at r = (−xc, −yc, −hmr): the moment
    // of the rotor force adds (−xc, −yc, 0) × (Xmr, Ymr, Zmr) (BodyParameters).
    const double xc = body.cg_offset_x_m, yc = body.cg_offset_y_m;
    const double l_mr = (mr.hub_stiffness_n_m_rad + thrust * mr.hub_height_m) * b1 - yc * z_mr;
    const double m_mr = (mr.hub_stiffness_n_m_rad + thrust * mr.hub_height_m) * a1 + xc * z_mr;
    const double n_mr = yc * x_mr - xc * y_mr;

    // ---- fuselage (§2.7, R2) ----
    const double w_rel = res.r2_fuselage_downwash ? (wa - v_induced) : (wa + v_induced);
    const double v_inf = std::sqrt(ua * ua + va * va + w_rel * w_rel);
    const double x_fus = -0.5 * rho * af.fuselage_frontal_area_m2 * ua * v_inf;
    const double y_fus = -0.5 * rho * af.fuselage_side_area_m2 * va * v_inf;
    const double z_fus = -0.5 * rho * af.fuselage_vertical_area_m2 * w_rel * v_inf;

    // ---- wake factor (§2.8, R9) ----
    const double wake_height = res.r9_wake_height_from_disk ? (mr.hub_height_m - tr.height_m) : tr.height_m;
    const double g_i = (tr.arm_m - mr.radius_m - tr.radius_m) / wake_height;
    const double g_f = (tr.arm_m - mr.radius_m + tr.radius_m) / wake_height;
    double k_lambda = 0.0;
    if (v_induced > wa) {
      const double ratio = ua / (v_induced - wa);
      if (ratio <= g_i) {
        k_lambda = 0.0;
      } else if (ratio >= g_f) {
        k_lambda = 1.5;
      } else {
        k_lambda = 1.5 * (ratio - g_i) / (g_f - g_i);
      }
    }

    // ---- tail rotor (§2.9, R7; option (a): digitized derivative curves) ----
    const double tail_omega = tr.gear_ratio * omega;
    const double tail_tip = tail_omega * tr.radius_m;
    const double tail_tip_nominal = tr.gear_ratio * mr.nominal_speed_rad_s * tr.radius_m;
    const double tail_disk = kPi * tr.radius_m * tr.radius_m;
    const double w_tr = wa + tr.arm_m * q - k_lambda * v_induced;
    const double edge = ua * ua + w_tr * w_tr;
    const double mu_tr = (res.r7_tail_advance_sqrt ? std::sqrt(edge) : edge) / tail_tip;
    const double v_tr = va - tr.arm_m * r + tr.height_m * p;
    const double mu_z_tr = v_tr / tail_tip;
    const double blockage = 1.0 - 0.75 * af.fin_area_m2 / tail_disk;
    const double table_speed = mu_tr * tail_tip_nominal;
    const double yv = Interpolate(tr.airspeed_grid_m_s, tr.side_velocity_derivative_per_s, table_speed);
    const double ydr = Interpolate(tr.airspeed_grid_m_s, tr.pitch_derivative_m_s2_rad, table_speed);
    const double tip_ratio = tail_tip / tail_tip_nominal;
    const double tail_scale = blockage * rho * tail_tip * tail_tip * tail_disk;
    const double y_tr = Clip(m * (ydr * tip_ratio * tip_ratio * controls.tail_pitch_rad +
                                  yv * tip_ratio * mu_z_tr * tail_tip),
                             tr.max_thrust_coefficient * tail_scale);
    const double ct_tr = -y_tr / tail_scale;
    const double sigma_tr = Solidity(tr.chord_m, tr.radius_m);
    const double lambda_tr =
        mu_z_tr - 2.0 * (2.0 * ct_tr / (tr.lift_slope_per_rad * sigma_tr) -
                         controls.tail_pitch_rad * (1.0 / 3.0 + 0.5 * mu_tr * mu_tr));
    const double v_induced_tr = lambda_tr * tail_tip;
    const double cq_tr = ct_tr * (lambda_tr - mu_z_tr) +
                         tr.drag_coefficient * sigma_tr / 8.0 * (1.0 + 7.0 * mu_tr * mu_tr / 3.0);
    const double q_tail = cq_tr * rho * tail_tip * tail_tip * tail_disk * tr.radius_m;
    const double n_tr = -y_tr * tr.arm_m;
    const double l_tr = y_tr * tr.height_m;

    // ---- vertical fin (§2.10) ----
    const double v_vf = va - af.fin_tail_wash_fraction * v_induced_tr - tr.arm_m * r;
    const double v_inf_tr = std::sqrt(ua * ua + w_tr * w_tr);
    const double y_vf_cap = 0.5 * rho * af.fin_area_m2 * (v_inf_tr * v_inf_tr + v_vf * v_vf);
    const double y_vf = Clip(
        -0.5 * rho * af.fin_area_m2 * (af.fin_lift_slope_per_rad * v_inf_tr + std::abs(v_vf)) * v_vf,
        y_vf_cap);
    const double n_vf = -y_vf * tr.arm_m;
    const double l_vf = y_vf * tr.height_m;

    // ---- horizontal stabiliser (§2.11, R3) ----
    const double w_ht = wa + af.stabilizer_arm_m * q - k_lambda * v_induced;
    const double stab_sign = res.r3_stabilizer_restoring ? -1.0 : 1.0;
    const double z_ht_cap = 0.5 * rho * af.stabilizer_area_m2 * (ua * ua + w_ht * w_ht);
    const double z_ht = Clip(stab_sign * 0.5 * rho * af.stabilizer_area_m2 *
                                 (af.stabilizer_lift_slope_per_rad * std::abs(ua) * w_ht +
                                  std::abs(w_ht) * w_ht),
                             z_ht_cap);
    const double m_ht = z_ht * af.stabilizer_arm_m;

    // ---- engine and governor (§2.6) ----
    const double speed_error = controls.rotor_speed_command_rad_s - omega;
    const double throttle_raw =
        engine.governor_kp_s_rad * speed_error + engine.governor_ki_per_rad * x(kGovernorIntegral);
    const double throttle = std::clamp(throttle_raw, 0.0, 1.0);
    const double power = engine.idle_power_w + (engine.max_power_w - engine.idle_power_w) * throttle;
    engine_torque = power / std::max(omega, kMinRotorSpeedForTorque);
    const bool windup = (throttle_raw > 1.0 && speed_error > 0.0) || (throttle_raw < 0.0 && speed_error < 0.0);
    governor_dot = windup ? 0.0 : speed_error;
    omega_rotor_accel = (engine_torque - q_main - tr.gear_ratio * q_tail) / engine.rotating_inertia_kg_m2;

    force << x_mr + x_fus, y_mr + y_fus + y_tr + y_vf, z_mr + z_fus + z_ht;
    moment << l_mr + l_vf + l_tr, m_mr + m_ht, -engine_torque + n_vf + n_tr + n_mr;

    out.thrust_n = thrust;
    out.inflow_ratio = inflow.inflow_ratio;
    out.induced_velocity_m_s = v_induced;
    out.main_rotor_torque_n_m = q_main;
    out.tail_thrust_n = y_tr;
    out.tail_torque_n_m = q_tail;
    out.engine_torque_n_m = engine_torque;
    out.throttle = throttle;
    out.wake_factor = k_lambda;
  }

  // ---- rigid body (§2.3) ----
  const Vector3d gravity_b =
      options.gravity ? Vector3d(r_nb.transpose() * Vector3d(0, 0, params.environment.gravity_m_s2))
                      : Vector3d::Zero();
  const double u = v_b(0), v = v_b(1), w = v_b(2);
  const double ixx = body.inertia_xx_kg_m2, iyy = body.inertia_yy_kg_m2, izz = body.inertia_zz_kg_m2;

  AirframeState dx;
  dx.segment<3>(kPosition.start) = r_nb * v_b;
  dx(kVelocity.start) = v * r - w * q + gravity_b(0) + force(0) / m;
  dx(kVelocity.start + 1) = w * p - u * r + gravity_b(1) + force(1) / m;
  dx(kVelocity.start + 2) = u * q - v * p + gravity_b(2) + force(2) / m;
  const double q0 = quat(0), q1 = quat(1), q2 = quat(2), q3 = quat(3);
  dx(kQuaternion.start) = 0.5 * (-q1 * p - q2 * q - q3 * r);
  dx(kQuaternion.start + 1) = 0.5 * (q0 * p + q2 * r - q3 * q);
  dx(kQuaternion.start + 2) = 0.5 * (q0 * q - q1 * r + q3 * p);
  dx(kQuaternion.start + 3) = 0.5 * (q0 * r + q1 * q - q2 * p);
  const double p_dot = q * r * (iyy - izz) / ixx + moment(0) / ixx;
  const double q_dot = p * r * (izz - ixx) / iyy + moment(1) / iyy;
  const double r_dot = p * q * (ixx - iyy) / izz + moment(2) / izz;
  dx(kBodyRate.start) = p_dot;
  dx(kBodyRate.start + 1) = q_dot;
  dx(kBodyRate.start + 2) = r_dot;
  dx(kFlapA) = a1_dot;
  dx(kFlapB) = b1_dot;
  if (options.aerodynamics) {
    const double yaw_coupling = res.r5_rotor_speed_minus_yaw_rate ? -r_dot : r_dot;
    dx(kRotorSpeedState) = yaw_coupling + omega_rotor_accel;
  } else {
    dx(kRotorSpeedState) = 0.0;
  }
  dx(kGovernorIntegral) = governor_dot;

  if (outputs != nullptr) {
    out.force_B = force;
    out.moment_B = moment;
    *outputs = out;
  }
  return dx;
}

EulerState EulerDerivative(const HeliParameters& params, const EulerState& x,
                           const RotorControls& controls) {
  const AirframeState dq = AirframeDerivative(params, FromEuler(x), controls);
  EulerState dx;
  dx.segment<3>(0) = dq.segment<3>(kPosition.start);
  dx.segment<3>(3) = dq.segment<3>(kVelocity.start);
  const double phi = x(6), theta = x(7);
  const double p = x(9), q = x(10), r = x(11);
  const double sphi = std::sin(phi), cphi = std::cos(phi), ctheta = std::cos(theta);
  dx(6) = p + (q * sphi + r * cphi) * std::tan(theta);
  dx(7) = q * cphi - r * sphi;
  dx(8) = (q * sphi + r * cphi) / ctheta;
  dx.segment<3>(9) = dq.segment<3>(kBodyRate.start);
  dx(12) = dq(kFlapA);
  dx(13) = dq(kFlapB);
  dx(kEulerRotorSpeed) = dq(kRotorSpeedState);
  dx(kEulerGovernorIntegral) = dq(kGovernorIntegral);
  return dx;
}

double KineticEnergy(const HeliParameters& params, const AirframeState& x) {
  const Vector3d v = x.segment<3>(kVelocity.start);
  const Vector3d w = x.segment<3>(kBodyRate.start);
  const Vector3d inertia(params.body.inertia_xx_kg_m2, params.body.inertia_yy_kg_m2,
                         params.body.inertia_zz_kg_m2);
  return 0.5 * params.body.mass_kg * v.squaredNorm() + 0.5 * w.dot(inertia.cwiseProduct(w));
}

Vector3d AngularMomentumNed(const HeliParameters& params, const AirframeState& x) {
  const Vector3d w = x.segment<3>(kBodyRate.start);
  const Vector3d inertia(params.body.inertia_xx_kg_m2, params.body.inertia_yy_kg_m2,
                         params.body.inertia_zz_kg_m2);
  return RotationFromQuaternion(x.segment<4>(kQuaternion.start)) * inertia.cwiseProduct(w);
}

}  // namespace shc::model
