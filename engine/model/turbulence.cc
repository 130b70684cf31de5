#include "engine/model/turbulence.h"

#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>

#include "engine/common/check.h"

namespace shc::model {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFeetPerMetre = 1.0 / 0.3048;

// ∫₀^Δ τⁿ e^{−βτ} dτ = γ(n + 1, x)/β^{n+1}, x = βΔ. For x ≤ 1 by the series
// γ(s, x) = xˢ e^{−x} Σₖ xᵏ/(s(s+1)…(s+k)), which has no cancellation (x is ~1e-4 for long scale
// lengths, where the closed form loses most of its digits); above by the closed form.
double MomentIntegral(int n, double beta, double delta) {
  const double x = beta * delta;
  if (x > 1.0) {
    double poly = 0.0, term = 1.0;  // Σ_{k≤n} x^k/k!
    for (int k = 0; k <= n; ++k) {
      if (k > 0) term *= x / k;
      poly += term;
    }
    double factorial = 1.0;
    for (int k = 2; k <= n; ++k) factorial *= k;
    return factorial * (1.0 - std::exp(-x) * poly) / std::pow(beta, n + 1);
  }
  double sum = 0.0, term = 1.0 / (n + 1);
  for (int k = 0; k < 200 && term > 1e-18 * sum; ++k) {
    sum += term;
    term *= x / (n + 2 + k);
  }
  return std::pow(delta, n + 1) * std::exp(-x) * sum;
}

}  // namespace

DrydenScales LowAltitudeScales(double w20_m_s, double altitude_m) {
  SHC_CHECK(std::isfinite(w20_m_s) && w20_m_s >= 0.0) << "W20 " << w20_m_s;
  SHC_CHECK(altitude_m >= kMinLowAltitudeM && altitude_m <= kMaxLowAltitudeM) << "altitude " << altitude_m;
  const double h_ft = altitude_m * kFeetPerMetre;
  const double base = 0.177 + 0.000823 * h_ft;
  DrydenScales s;
  const double sigma_w = 0.1 * w20_m_s;
  const double sigma_uv = sigma_w / std::pow(base, 0.4);
  s.sigma_m_s = Vector3d(sigma_uv, sigma_uv, sigma_w);
  const double length_uv_ft = h_ft / std::pow(base, 1.2);
  s.length_m = Vector3d(length_uv_ft, length_uv_ft, h_ft) / kFeetPerMetre;
  return s;
}

double TurbulenceAirspeed(double mean_air_speed_m_s) {
  return std::max(mean_air_speed_m_s, kMinTurbulenceAirspeed);
}

double DrydenPsd(const DrydenScales& scales, double airspeed_m_s, int c, double omega) {
  SHC_CHECK(c >= 0 && c < 3) << c;
  const double v = TurbulenceAirspeed(airspeed_m_s);
  const double sigma = scales.sigma_m_s(c), length = scales.length_m(c);
  const double x2 = std::pow(length * omega / v, 2);
  if (c == 0) return sigma * sigma * 2.0 * length / (kPi * v) / (1.0 + x2);
  return sigma * sigma * length / (kPi * v) * (1.0 + 3.0 * x2) / ((1.0 + x2) * (1.0 + x2));
}

double DrydenCorrelation(const DrydenScales& scales, double airspeed_m_s, int c, double lag_s) {
  SHC_CHECK(c >= 0 && c < 3 && lag_s >= 0.0) << c << " " << lag_s;
  const double xi = TurbulenceAirspeed(airspeed_m_s) * lag_s / scales.length_m(c);
  const double variance = scales.sigma_m_s(c) * scales.sigma_m_s(c);
  if (c == 0) return variance * std::exp(-xi);
  return variance * (1.0 - 0.5 * xi) * std::exp(-xi);
}

DrydenTurbulence::SecondOrder DrydenTurbulence::MakeSecondOrder(double sigma, double length, double airspeed,
                                                                double step) {
  SecondOrder m;
  const double t = length / airspeed;
  const double r = step / t;
  const double decay = std::exp(-r);
  m.transition << decay * (1.0 + r), decay * step, -decay * step / (t * t), decay * (1.0 - r);
  m.covariance << kPi * t * t * t / 4.0, 0.0, 0.0, kPi * t / 4.0;
  m.output << 1.0, std::sqrt(3.0) * t;
  m.output *= sigma * std::sqrt(t / kPi) / (t * t);
  // Q_d = π ∫₀^Δt e^{−2τ/T} g gᵀ dτ, g = [τ, 1 − τ/T] (e^{Aτ} B / √π), by the moment integrals.
  const double beta = 2.0 / t;
  const double i0 = MomentIntegral(0, beta, step), i1 = MomentIntegral(1, beta, step),
               i2 = MomentIntegral(2, beta, step);
  Matrix<2, 2> q;
  q(0, 0) = kPi * i2;
  q(0, 1) = q(1, 0) = kPi * (i1 - i2 / t);
  q(1, 1) = kPi * (i0 - 2.0 * i1 / t + i2 / (t * t));
  const Eigen::LLT<Matrix<2, 2>> llt(q);
  SHC_CHECK(llt.info() == Eigen::Success) << "discrete Dryden noise covariance not positive definite (T " << t
                                          << " s, step " << step << " s)";
  m.noise_factor = llt.matrixL();
  return m;
}

DrydenTurbulence::DrydenTurbulence(const DrydenScales& scales, double airspeed_m_s, double step_s)
    : scales_(scales), airspeed_(TurbulenceAirspeed(airspeed_m_s)), step_(step_s) {
  SHC_CHECK(step_s > 0.0 && std::isfinite(step_s)) << step_s;
  SHC_CHECK((scales.length_m.array() > 0.0).all() && (scales.sigma_m_s.array() >= 0.0).all())
      << scales.length_m.transpose() << " / " << scales.sigma_m_s.transpose();
  const double r = airspeed_ * step_ / scales.length_m(0);
  u_decay_ = std::exp(-r);
  u_gain_ = scales.sigma_m_s(0) * std::sqrt(-std::expm1(-2.0 * r));
  for (int c = 1; c < 3; ++c) {
    second_[c - 1] = MakeSecondOrder(scales.sigma_m_s(c), scales.length_m(c), airspeed_, step_);
  }
}

void DrydenTurbulence::Start(const TurbulenceNormals& n) {
  u_ = scales_.sigma_m_s(0) * n(0);
  for (int c = 0; c < 2; ++c) {
    const Matrix<2, 2>& p = second_[c].covariance;  // diagonal
    second_[c].state = Vector<2>(std::sqrt(p(0, 0)) * n(1 + 2 * c), std::sqrt(p(1, 1)) * n(2 + 2 * c));
  }
}

void DrydenTurbulence::Step(const TurbulenceNormals& n) {
  u_ = u_decay_ * u_ + u_gain_ * n(0);
  for (int c = 0; c < 2; ++c) {
    SecondOrder& m = second_[c];
    m.state = m.transition * m.state + m.noise_factor * n.segment<2>(1 + 2 * c);
  }
}

Matrix<2, 2> DrydenTurbulence::noise_covariance(int c) const {
  const Matrix<2, 2>& l = second_[c - 1].noise_factor;
  return l * l.transpose();
}

Vector3d DrydenTurbulence::velocity() const {
  return Vector3d(u_, second_[0].output.dot(second_[0].state), second_[1].output.dot(second_[1].state));
}

}  // namespace shc::model
