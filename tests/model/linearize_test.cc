// Linearisation about hover: published analytic poles and gains (docs/model.md §5.1), stability,
// the R1 switch, the residualised design model.

#include "engine/model/linearize.h"

#include <algorithm>
#include <complex>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "engine/model/trim.h"
#include "tests/support/compare.h"

namespace shc::model {
namespace {

using Complex = std::complex<double>;

// Issue 2: pole pairs and the rate gain within 1 %, heave damping within 3 %.
constexpr double kPoleTolerance = 0.01;
constexpr double kRateGainTolerance = 0.01;
constexpr double kHeaveTolerance = 0.03;
// Eigenvalues of the position and heading integrators are exactly 0; numerically they come out
// at the round-off of the central differences.
constexpr double kZeroPole = 1e-6;
// Residualisation error is O(ε) in the slow/fast ratio; modes below 0.5 rad/s are ≥ 2× slower than
// the governor/yaw modes (≥ 1 rad/s), and match to better than this.
constexpr double kSlowModeTolerance = 0.01;
constexpr double kSlowModeLimit = 0.5;

std::vector<Complex> Eigenvalues(const MatrixXd& a) {
  Eigen::EigenSolver<MatrixXd> es(a, false);
  return {es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size()};
}

Complex Closest(const std::vector<Complex>& set, Complex target) {
  return *std::min_element(set.begin(), set.end(), [&](Complex a, Complex b) {
    return std::abs(a - target) < std::abs(b - target);
  });
}

class HoverLinearization : public ::testing::Test {
 protected:
  void SetUp() override {
    trim_ = Trim(params_, 0.0);
    ASSERT_TRUE(trim_.converged);
    full_ = LinearizeFull(params_, trim_);
    design_ = ReduceToDesign(full_, params_.integration.control_period_s);
  }
  HeliParameters params_;
  TrimResult trim_;
  FullLinearModel full_;
  DesignModel design_;
};

// §5.1: p/δlat = (Bδlat/τe) ωnp²/(s² + s/τe + ωnp²), ωnp² = (Kβ + T hmr)/Ixx (and pitch with Iyy),
// with T the trimmed thrust.
TEST_F(HoverLinearization, RollAndPitchPolesMatchTheAnalyticModel) {
  const MainRotorParameters& mr = params_.main_rotor;
  const double tau_e = 16.0 / (mr.bar_lock_number * mr.nominal_speed_rad_s);
  const double stiffness = mr.hub_stiffness_n_m_rad + trim_.outputs.thrust_n * mr.hub_height_m;
  const std::vector<Complex> poles = Eigenvalues(full_.A);
  for (double inertia : {params_.body.inertia_xx_kg_m2, params_.body.inertia_yy_kg_m2}) {
    const double wn2 = stiffness / inertia;
    const Complex analytic(-0.5 / tau_e, std::sqrt(wn2 - 0.25 / (tau_e * tau_e)));
    const Complex found = Closest(poles, analytic);
    EXPECT_LT(std::abs(found - analytic) / std::abs(analytic), kPoleTolerance)
        << "analytic " << analytic << " found " << found;
  }
  // The published T = mg values, for the record: roll −4.175 ± 19.69j, pitch −4.175 ± 14.04j.
  const Complex roll_mg = Closest(poles, Complex(-4.175, 19.69));
  EXPECT_LT(std::abs(roll_mg - Complex(-4.175, 19.69)) / 20.13, 0.005);
}

TEST_F(HoverLinearization, SteadyRateGainIsBdeltaLatOverTauE) {
  // The two-state roll subsystem [p, b1] of the full linearisation driven by δlat: its DC gain
  // −C A⁻¹ B is Bδlat/τe = 4.2/0.1198 = 35.07 (rad/s)/rad. Same for pitch with [q, a1] and δlon.
  const Matrix<5, 5> mix = ControlsFromServosJacobian(params_.actuators);
  // Column of d(ẋ)/dδlat: B_full maps servos; δ = J s ⇒ d/dδ = B_full J⁻¹.
  const Matrix<kEulerStates, 5> b_delta = full_.B * mix.inverse();
  struct Axis { int rate, flap, input; };
  for (const Axis axis : {Axis{9, 13, 2}, Axis{10, 12, 1}}) {
    Eigen::Matrix2d a;
    a << full_.A(axis.rate, axis.rate), full_.A(axis.rate, axis.flap), full_.A(axis.flap, axis.rate),
        full_.A(axis.flap, axis.flap);
    const Eigen::Vector2d b(b_delta(axis.rate, axis.input), b_delta(axis.flap, axis.input));
    const double gain = -(a.inverse() * b)(0);
    EXPECT_NEAR(gain, 35.07, 35.07 * kRateGainTolerance) << "rate state " << axis.rate;
  }
}

TEST_F(HoverLinearization, HeaveDampingMatchesMomentumTheory) {
  // Zw ≈ −0.80 1/s (§5.1, Eqs. 15.9–15.10).
  EXPECT_NEAR(full_.A(5, 5), -0.80, 0.80 * kHeaveTolerance);
}

TEST_F(HoverLinearization, CollectiveHeaveGainMatchesTheNote) {
  // §5.1: with ηw = 0.9 and the fuselage download, Zcol = −131.8 m/s² per rad of collective.
  // A swash servo moves the collective by k_s/3 per unit, so B(w, s_L) = Zcol · k_s/3.
  const double zcol = full_.B(5, 0) * 3.0 / params_.actuators.swash_servo_gain_rad;
  EXPECT_NEAR(zcol, -131.8, 131.8 * kPoleTolerance);
}

TEST_F(HoverLinearization, EveryHoverModeButHeadingAndPositionIsStable) {
  int zero_poles = 0;
  for (const Complex& e : Eigenvalues(full_.A)) {
    if (std::abs(e) < kZeroPole) {
      ++zero_poles;
    } else {
      EXPECT_LT(e.real(), 0.0) << "unstable hover pole " << e;
    }
  }
  EXPECT_EQ(zero_poles, 4) << "three position integrators and the heading";
}

TEST(PrintedEquationsTest, R1SwitchedOffBringsBackTheUnstableDihedralPole) {
  HeliParameters p;
  p.resolutions = PrintedEquations();
  const TrimResult t = Trim(p, 0.0);
  ASSERT_TRUE(t.converged);
  const std::vector<Complex> poles = Eigenvalues(LinearizeFull(p, t).A);
  double max_real = -1;
  for (const Complex& e : poles) max_real = std::max(max_real, e.real());
  // docs/model.md §5.3: "an unstable real pole near +0.11 1/s (from R1)".
  EXPECT_NEAR(max_real, 0.11, 0.02);
  // And only R1 is responsible: resolved everything except R1 still shows it.
  HeliParameters only_r1 = HeliParameters{};
  only_r1.resolutions.r1_dihedral_away_from_wind = false;
  const TrimResult t1 = Trim(only_r1, 0.0);
  double max_real_1 = -1;
  for (const Complex& e : Eigenvalues(LinearizeFull(only_r1, t1).A)) max_real_1 = std::max(max_real_1, e.real());
  EXPECT_GT(max_real_1, 0.08);
}

TEST(PrintedEquationsTest, R3SwitchedOffDestabilisesForwardFlight) {
  // §6 R3: the printed stabiliser sign gives a real pole near +0.20 1/s at 10 m/s.
  HeliParameters p;
  p.resolutions.r3_stabilizer_restoring = false;
  const TrimResult t = Trim(p, 10.0);
  ASSERT_TRUE(t.converged);
  double max_real = -1;
  for (const Complex& e : Eigenvalues(LinearizeFull(p, t).A)) max_real = std::max(max_real, e.real());
  HeliParameters resolved;
  const TrimResult tr = Trim(resolved, 10.0);
  double max_real_resolved = -1;
  for (const Complex& e : Eigenvalues(LinearizeFull(resolved, tr).A)) {
    if (std::abs(e) > kZeroPole) max_real_resolved = std::max(max_real_resolved, e.real());
  }
  EXPECT_GT(max_real, 0.0);
  EXPECT_LT(max_real_resolved, 0.0);
}

TEST_F(HoverLinearization, ResidualisedDesignModelKeepsTheSlowModes) {
  const std::vector<Complex> full = Eigenvalues(full_.A);
  const std::vector<Complex> reduced = Eigenvalues(design_.A);
  int checked = 0;
  for (const Complex& e : full) {
    if (std::abs(e) >= kSlowModeLimit || std::abs(e) < kZeroPole) continue;
    const Complex match = Closest(reduced, e);
    EXPECT_LT(std::abs(match - e) / std::abs(e), kSlowModeTolerance) << e << " vs " << match;
    ++checked;
  }
  EXPECT_GE(checked, 4) << "two slow oscillatory pairs at hover";
  // The rotor flapping/body modes are far faster than Ω and ωi and are kept too.
  for (const Complex& e : full) {
    if (std::abs(e) < 10.0) continue;
    EXPECT_LT(std::abs(Closest(reduced, e) - e) / std::abs(e), kSlowModeTolerance) << e;
  }
}

TEST_F(HoverLinearization, TruncationWouldLoseTheTorqueYawCoupling) {
  const DesignModel truncated = TruncateToDesign(full_, design_.Ts);
  // Yaw-rate row: collective changes the rotor torque, which the governor meets with engine torque
  // that reacts on the airframe. Truncation drops it; residualisation keeps it.
  constexpr int kYawRate = 11;
  EXPECT_GT(std::abs(design_.B(kYawRate, 0)), 1.0);
  EXPECT_EQ(truncated.B(kYawRate, 0), 0.0);
  // The tail column changes by tens of percent (rotor inertia shares the yaw acceleration).
  const double change = std::abs(design_.B(kYawRate, 3) - truncated.B(kYawRate, 3)) /
                        std::abs(truncated.B(kYawRate, 3));
  EXPECT_GT(change, 0.2);
}

TEST_F(HoverLinearization, DiscreteModelIsTheZeroOrderHoldOfTheContinuousOne) {
  // Ad = e^{A Ts}; for small Ts, Bd ≈ Ts B + Ts²/2 A B (series), checked to O(Ts³).
  const double ts = design_.Ts;
  const MatrixXd a = design_.A;
  MatrixXd series = MatrixXd::Identity(kDesignStates, kDesignStates);
  MatrixXd term = series;
  for (int k = 1; k < 30; ++k) {
    term = term * a * ts / k;
    series += term;
  }
  EXPECT_TRUE(test::CompareMatrices(design_.Ad, series, 1e-10, test::Tolerance::kRelative));
  EXPECT_TRUE(test::CompareMatrices(design_.Bd, ts * design_.B + 0.5 * ts * ts * a * design_.B,
                                    2e-2 * ts * ts * ts * a.norm() * a.norm() * design_.B.norm(),
                                    test::Tolerance::kAbsolute));
  EXPECT_EQ(design_.C(0, 0), 1.0);
  EXPECT_EQ(design_.C(3, 8), 1.0);
}

}  // namespace
}  // namespace shc::model
