#pragma once
/// @file
/// Every parameter of the X-Cell 60 SE helicopter model (Gavrilets, Handbook of UAVs 2015, ch. 15,
/// Table 15.1; see docs/model.md §3), with its unit, plus the actuator data of §4,
/// the sign resolutions R1–R9 of §6 as switches, and the integration settings.
///
/// One `Visit` per struct lists the fields once; that list drives TOML loading with strict checks
/// (model_io/model_file.h), hashing and printing. Units are SI unless the name says otherwise.

#include <array>
#include <string_view>

#include "engine/common/range.h"

namespace shc::model {

/// `Range` (engine/common/range.h) is the rule of each numeric field below.

/// Airspeed grid [m/s] of the digitized tail-rotor derivative curves (docs/model.md §5.1).
inline constexpr int kTailTableSize = 11;
using TailTable = std::array<double, kTailTableSize>;

struct BodyParameters {
  double mass_kg = 8.2;
  double inertia_xx_kg_m2 = 0.18;
  double inertia_yy_kg_m2 = 0.34;
  double inertia_zz_kg_m2 = 0.28;
  /// Position of the c.g. relative to the main-rotor shaft, body axes [m]: x > 0 c.g. ahead of
  /// the shaft, y > 0 c.g. to the right. The rotor force then has a moment arm about the c.g.
  /// (airframe.h); the other surfaces keep their arms (docs/world.md). Optional, default 0.
  double cg_offset_x_m = 0.0;
  double cg_offset_y_m = 0.0;
  template <class V> void Visit(V* v) {
    v->Field("mass_kg", &mass_kg, Range::Positive());
    v->Field("inertia_xx_kg_m2", &inertia_xx_kg_m2, Range::Positive());
    v->Field("inertia_yy_kg_m2", &inertia_yy_kg_m2, Range::Positive());
    v->Field("inertia_zz_kg_m2", &inertia_zz_kg_m2, Range::Positive());
    v->Field("cg_offset_x_m", &cg_offset_x_m, Range::Optional(-0.1, 0.1));
    v->Field("cg_offset_y_m", &cg_offset_y_m, Range::Optional(-0.1, 0.1));
  }
};

struct EnvironmentParameters {
  double gravity_m_s2 = 9.81;           ///< G1: not in the source.
  double air_density_kg_m3 = 1.225;     ///< G1: ISA sea level.
  double wind_north_m_s = 0.0;          ///< Constant wind, NED frame.
  double wind_east_m_s = 0.0;
  double wind_down_m_s = 0.0;
  template <class V> void Visit(V* v) {
    v->Field("gravity_m_s2", &gravity_m_s2, Range::Positive());
    v->Field("air_density_kg_m3", &air_density_kg_m3, Range::Positive());
    v->Field("wind_north_m_s", &wind_north_m_s, Range::Closed(-30, 30));
    v->Field("wind_east_m_s", &wind_east_m_s, Range::Closed(-30, 30));
    v->Field("wind_down_m_s", &wind_down_m_s, Range::Closed(-10, 10));
  }
};

struct MainRotorParameters {
  double hub_stiffness_n_m_rad = 54.0;        ///< Kβ
  double bar_lock_number = 0.8;               ///< γfb (stabilizer bar lumped)
  double lateral_flap_gain_rad_rad = 4.2;     ///< Bnom_δlat
  double longitudinal_flap_gain_rad_rad = 4.2;///< Anom_δlon
  double speed_flap_scaling = 0.2;            ///< Kμ
  double nominal_speed_rad_s = 167.0;         ///< Ωnom
  double radius_m = 0.775;
  double chord_m = 0.058;
  double lift_slope_per_rad = 5.5;
  double drag_coefficient = 0.024;            ///< CD0
  double max_thrust_coefficient = 0.0055;     ///< CTmax
  double blade_flap_inertia_kg_m2 = 0.038;    ///< Iβ
  double hub_height_m = 0.235;                ///< hmr, above the c.g.
  double wake_contraction = 0.9;              ///< ηw
  double newton_damping = 0.6;                ///< f of the λ0 iteration
  double inflow_tolerance = 1e-13;            ///< |Δλ0| at which the iteration stops
  double inflow_floor = 1e-8;                 ///< Λ floor against the vortex-ring singularity (G1)
  template <class V> void Visit(V* v) {
    v->Field("hub_stiffness_n_m_rad", &hub_stiffness_n_m_rad, Range::NonNegative());
    v->Field("bar_lock_number", &bar_lock_number, Range::Positive());
    v->Field("lateral_flap_gain_rad_rad", &lateral_flap_gain_rad_rad, Range::Positive());
    v->Field("longitudinal_flap_gain_rad_rad", &longitudinal_flap_gain_rad_rad, Range::Positive());
    v->Field("speed_flap_scaling", &speed_flap_scaling, Range::NonNegative());
    v->Field("nominal_speed_rad_s", &nominal_speed_rad_s, Range::Positive());
    v->Field("radius_m", &radius_m, Range::Positive());
    v->Field("chord_m", &chord_m, Range::Positive());
    v->Field("lift_slope_per_rad", &lift_slope_per_rad, Range::Positive());
    v->Field("drag_coefficient", &drag_coefficient, Range::NonNegative());
    v->Field("max_thrust_coefficient", &max_thrust_coefficient, Range::Positive());
    v->Field("blade_flap_inertia_kg_m2", &blade_flap_inertia_kg_m2, Range::Positive());
    v->Field("hub_height_m", &hub_height_m, Range::Any());
    v->Field("wake_contraction", &wake_contraction, Range::Closed(0.5, 1.0));
    v->Field("newton_damping", &newton_damping, Range::Closed(0.05, 1.0));
    v->Field("inflow_tolerance", &inflow_tolerance, Range::Closed(1e-16, 1e-6));
    v->Field("inflow_floor", &inflow_floor, Range::Closed(1e-14, 1e-4));
  }
};

struct TailRotorParameters {
  double radius_m = 0.13;
  double chord_m = 0.029;
  double lift_slope_per_rad = 5.0;
  double drag_coefficient = 0.024;
  double max_thrust_coefficient = 0.05;
  double gear_ratio = 4.66;                   ///< ntr = Ωtr / Ω
  double pitch_trim_offset_rad = 0.1;         ///< δr = δr_cmd + offset
  double arm_m = 0.91;                        ///< ltr, behind the c.g. (also the fin c.p.)
  double height_m = 0.08;                     ///< htr, above the c.g. (also the fin)
  /// Digitized Yv_tr [1/s] and Yδr_tr [m/s²/rad] of Figs. 15.8–15.9 against trim airspeed
  /// (option (a) of docs/model.md §2.9) on the grid `airspeed_grid_m_s`.
  TailTable airspeed_grid_m_s = {0, 1, 2, 3, 5, 7.5, 10, 12, 15, 20, 25};
  TailTable side_velocity_derivative_per_s = {-0.042, -0.042, -0.044, -0.047, -0.048, -0.052,
                                              -0.060, -0.065, -0.072, -0.080, -0.086};
  TailTable pitch_derivative_m_s2_rad = {-5.15, -5.08, -4.98, -4.87, -4.80, -4.73,
                                         -4.80, -4.93, -5.26, -5.80, -6.34};
  template <class V> void Visit(V* v) {
    v->Field("radius_m", &radius_m, Range::Positive());
    v->Field("chord_m", &chord_m, Range::Positive());
    v->Field("lift_slope_per_rad", &lift_slope_per_rad, Range::Positive());
    v->Field("drag_coefficient", &drag_coefficient, Range::NonNegative());
    v->Field("max_thrust_coefficient", &max_thrust_coefficient, Range::Positive());
    v->Field("gear_ratio", &gear_ratio, Range::Positive());
    v->Field("pitch_trim_offset_rad", &pitch_trim_offset_rad, Range::Closed(-0.5, 0.5));
    v->Field("arm_m", &arm_m, Range::Positive());
    v->Field("height_m", &height_m, Range::Any());
    v->Table("airspeed_grid_m_s", &airspeed_grid_m_s, Range::NonNegative());
    v->Table("side_velocity_derivative_per_s", &side_velocity_derivative_per_s, Range::Any());
    v->Table("pitch_derivative_m_s2_rad", &pitch_derivative_m_s2_rad, Range::Any());
  }
};

struct EngineParameters {
  double engine_gear_ratio = 9.0;             ///< nes (documented; Irot already lumps Ies)
  double idle_power_w = 0.0;
  double max_power_w = 2000.0;
  double governor_kp_s_rad = 0.01;            ///< Kp
  double governor_ki_per_rad = 0.02;          ///< Ki
  /// Irot referred to the main-rotor speed. 0.095 = 2.5 Iβ as printed (R6 default); 0.142
  /// reproduces the identified ζ = 0.63, ωn = 1.3 rad/s.
  double rotating_inertia_kg_m2 = 0.095;
  template <class V> void Visit(V* v) {
    v->Field("engine_gear_ratio", &engine_gear_ratio, Range::Positive());
    v->Field("idle_power_w", &idle_power_w, Range::NonNegative());
    v->Field("max_power_w", &max_power_w, Range::Positive());
    v->Field("governor_kp_s_rad", &governor_kp_s_rad, Range::NonNegative());
    v->Field("governor_ki_per_rad", &governor_ki_per_rad, Range::NonNegative());
    v->Field("rotating_inertia_kg_m2", &rotating_inertia_kg_m2, Range::Positive());
  }
};

struct AirframeParameters {
  double fuselage_frontal_area_m2 = 0.1;      ///< Sx
  double fuselage_side_area_m2 = 0.22;        ///< Sy
  double fuselage_vertical_area_m2 = 0.15;    ///< Sz
  double fin_area_m2 = 0.012;                 ///< Svf
  double fin_lift_slope_per_rad = 2.0;        ///< CLα_vf
  double fin_tail_wash_fraction = 0.2;        ///< εvf
  double stabilizer_area_m2 = 0.01;           ///< Sht
  double stabilizer_lift_slope_per_rad = 3.0; ///< CLα_ht
  double stabilizer_arm_m = 0.71;             ///< lht, behind the c.g.
  template <class V> void Visit(V* v) {
    v->Field("fuselage_frontal_area_m2", &fuselage_frontal_area_m2, Range::NonNegative());
    v->Field("fuselage_side_area_m2", &fuselage_side_area_m2, Range::NonNegative());
    v->Field("fuselage_vertical_area_m2", &fuselage_vertical_area_m2, Range::NonNegative());
    v->Field("fin_area_m2", &fin_area_m2, Range::NonNegative());
    v->Field("fin_lift_slope_per_rad", &fin_lift_slope_per_rad, Range::NonNegative());
    v->Field("fin_tail_wash_fraction", &fin_tail_wash_fraction, Range::Closed(0, 1));
    v->Field("stabilizer_area_m2", &stabilizer_area_m2, Range::NonNegative());
    v->Field("stabilizer_lift_slope_per_rad", &stabilizer_lift_slope_per_rad, Range::NonNegative());
    v->Field("stabilizer_arm_m", &stabilizer_arm_m, Range::Positive());
  }
};

/// Actuators (docs/model.md §4): command limits, 120° CCPM gearing, rate limits, servo dynamics.
struct ActuatorParameters {
  double collective_limit_rad = 0.183;
  double cyclic_limit_rad = 0.096;            ///< radius of the cyclic ring
  double tail_command_limit_rad = 0.38;       ///< |δr_cmd| at |s_T| = 1
  /// k_s: blade pitch per unit servo travel; 0.183 + 0.096 = 0.279 rad.
  double swash_servo_gain_rad = 0.279;
  double rotor_speed_command_range_rad_s = 16.7;  ///< Ωc = Ωnom + range · s_ω
  double swash_rate_limit_per_s = 8.0;        ///< normalized travel per second (placeholder)
  double tail_rate_limit_per_s = 12.0;
  double rotor_speed_rate_limit_per_s = 2.0;
  bool servo_dynamics = false;                ///< identified servo transfer functions on/off
  double swash_servo_zero_rad_s = 104.0;      ///< R11: corner frequencies, rad/s
  double swash_servo_pole_rad_s = 33.0;
  double swash_servo_natural_rad_s = 36.0;
  double swash_servo_damping = 0.5;
  double tail_servo_natural_rad_s = 43.98;
  double tail_servo_damping = 0.6;
  template <class V> void Visit(V* v) {
    v->Field("collective_limit_rad", &collective_limit_rad, Range::Positive());
    v->Field("cyclic_limit_rad", &cyclic_limit_rad, Range::Positive());
    v->Field("tail_command_limit_rad", &tail_command_limit_rad, Range::Positive());
    v->Field("swash_servo_gain_rad", &swash_servo_gain_rad, Range::Positive());
    v->Field("rotor_speed_command_range_rad_s", &rotor_speed_command_range_rad_s, Range::Positive());
    v->Field("swash_rate_limit_per_s", &swash_rate_limit_per_s, Range::Positive());
    v->Field("tail_rate_limit_per_s", &tail_rate_limit_per_s, Range::Positive());
    v->Field("rotor_speed_rate_limit_per_s", &rotor_speed_rate_limit_per_s, Range::Positive());
    v->Flag("servo_dynamics", &servo_dynamics);
    v->Field("swash_servo_zero_rad_s", &swash_servo_zero_rad_s, Range::Positive());
    v->Field("swash_servo_pole_rad_s", &swash_servo_pole_rad_s, Range::Positive());
    v->Field("swash_servo_natural_rad_s", &swash_servo_natural_rad_s, Range::Positive());
    v->Field("swash_servo_damping", &swash_servo_damping, Range::Positive());
    v->Field("tail_servo_natural_rad_s", &tail_servo_natural_rad_s, Range::Positive());
    v->Field("tail_servo_damping", &tail_servo_damping, Range::Positive());
  }
};

/// Sign resolutions of docs/model.md §6. `true` applies the resolution; `false` restores the
/// equation exactly as printed in the source (for the "switches really switch" test).
struct Resolutions {
  bool r1_dihedral_away_from_wind = true;     ///< +(1/τe)(∂b1/∂μv) va/ΩR
  bool r2_fuselage_downwash = true;           ///< (wa − V_imr) in V∞ and Zfus
  bool r3_stabilizer_restoring = true;        ///< Zht = −½ρSht(...)
  bool r4_sign_of_forward_speed = true;       ///< sign(ua) instead of sign(μ) ≡ 1
  bool r5_rotor_speed_minus_yaw_rate = true;  ///< Ω' = −ṙ + ...
  bool r7_tail_advance_sqrt = true;           ///< μtr = sqrt(ua² + w_tr²)/(Ωtr Rtr)
  bool r9_wake_height_from_disk = false;      ///< false: divide by htr as published
  template <class V> void Visit(V* v) {
    v->Flag("r1_dihedral_away_from_wind", &r1_dihedral_away_from_wind);
    v->Flag("r2_fuselage_downwash", &r2_fuselage_downwash);
    v->Flag("r3_stabilizer_restoring", &r3_stabilizer_restoring);
    v->Flag("r4_sign_of_forward_speed", &r4_sign_of_forward_speed);
    v->Flag("r5_rotor_speed_minus_yaw_rate", &r5_rotor_speed_minus_yaw_rate);
    v->Flag("r7_tail_advance_sqrt", &r7_tail_advance_sqrt);
    v->Flag("r9_wake_height_from_disk", &r9_wake_height_from_disk);
  }
};

/// Sensor noise standard deviations (the EKF's R of seed §7.1 by default).
struct SensorParameters {
  double position_sigma_m = 0.0316227766016838;        ///< sqrt(2.5e-5 · 40)
  double velocity_sigma_m_s = 0.005;                   ///< sqrt(2.5e-5)
  double attitude_sigma_rad = 0.005;
  double rate_sigma_rad_s = 0.005;
  template <class V> void Visit(V* v) {
    v->Field("position_sigma_m", &position_sigma_m, Range::NonNegative());
    v->Field("velocity_sigma_m_s", &velocity_sigma_m_s, Range::NonNegative());
    v->Field("attitude_sigma_rad", &attitude_sigma_rad, Range::NonNegative());
    v->Field("rate_sigma_rad_s", &rate_sigma_rad_s, Range::NonNegative());
  }
};

struct IntegrationParameters {
  double control_period_s = 0.02;             ///< Ts, 50 Hz as the real platform
  int plant_substeps = 4;                     ///< RK4 steps per control period (h = 5 ms)
  template <class V> void Visit(V* v) {
    v->Field("control_period_s", &control_period_s, Range::Closed(1e-4, 0.1));
    v->Integer("plant_substeps", &plant_substeps, 1, 100);
  }
};

/// The whole model: what `campaigns/models/<name>.toml` holds, section by section.
struct HeliParameters {
  BodyParameters body;
  EnvironmentParameters environment;
  MainRotorParameters main_rotor;
  TailRotorParameters tail_rotor;
  EngineParameters engine;
  AirframeParameters airframe;
  ActuatorParameters actuators;
  Resolutions resolutions;
  SensorParameters sensors;
  IntegrationParameters integration;
  template <class V> void Visit(V* v) {
    v->Section("body", &body);
    v->Section("environment", &environment);
    v->Section("main_rotor", &main_rotor);
    v->Section("tail_rotor", &tail_rotor);
    v->Section("engine", &engine);
    v->Section("airframe", &airframe);
    v->Section("actuators", &actuators);
    v->Section("resolutions", &resolutions);
    v->Section("sensors", &sensors);
    v->Section("integration", &integration);
  }
};

/// Resolutions all switched back to the printed equations (R1–R5, R7).
Resolutions PrintedEquations();

}  // namespace shc::model
