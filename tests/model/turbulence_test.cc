// Dryden turbulence (engine/model/turbulence.h): the low-altitude scales, the exactness of the
// discretisation (deterministic), and the statistics of the generated process against its own
// stated covariance and PSD (seeded, long samples).

#include "engine/model/turbulence.h"

#include <cmath>
#include <complex>
#include <functional>
#include <cstring>
#include <numbers>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "engine/common/random.h"

namespace shc::model {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kStep = 0.02;       // the control period the flight samples at
constexpr double kAirspeed = 10.0;   // m/s
constexpr double kAltitude = 10.0;   // m (32.8 ft)
constexpr double kModerateW20 = 15.4;

// Floating-point identities of closed forms: a few ulps of products of O(1) terms.
constexpr double kExactRelative = 1e-10;

TEST(TurbulenceTest, LowAltitudeScalesMatchTheStandardAt10m) {
  // Reference values of MIL-F-8785C at h = 32.8 ft, W20 = 7.7 m/s (light).
  const DrydenScales s = LowAltitudeScales(7.7, kAltitude);
  EXPECT_NEAR(s.sigma_m_s(2), 0.77, 1e-12);
  EXPECT_NEAR(s.sigma_m_s(0), 1.45, 0.01);
  EXPECT_EQ(s.sigma_m_s(0), s.sigma_m_s(1));
  EXPECT_NEAR(s.length_m(0), 67.0, 1.0);
  EXPECT_NEAR(s.length_m(2), kAltitude, 1e-12);
  EXPECT_THROW(LowAltitudeScales(-1.0, kAltitude), std::logic_error);
  EXPECT_THROW(LowAltitudeScales(7.7, 1.0), std::logic_error);
  EXPECT_EQ(TurbulenceAirspeed(0.0), kMinTurbulenceAirspeed);
}

// The discrete model reproduces the continuous covariance: stationary variance σ², P = A P Aᵀ + Q,
// and the lag-k correlation cᵀA^kPc equals R(kΔt); also for long scale lengths (h = 1000 ft, V at
// the floor), where Δt/T ≈ 1e-4 and a naive Q = P − A P Aᵀ would have lost its digits.
TEST(TurbulenceTest, DiscretisationIsExact) {
  for (const auto& [altitude, airspeed] : {std::pair{kAltitude, kAirspeed}, std::pair{kMaxLowAltitudeM, 0.0}}) {
    const DrydenScales s = LowAltitudeScales(kModerateW20, altitude);
    const DrydenTurbulence turbulence(s, airspeed, kStep);
    for (int c = 1; c < 3; ++c) {
      const Matrix<2, 2>& a = turbulence.transition(c);
      const Matrix<2, 2>& p = turbulence.stationary_covariance(c);
      const Vector<2>& out = turbulence.output(c);
      const double variance = s.sigma_m_s(c) * s.sigma_m_s(c);
      EXPECT_NEAR(out.dot(p * out), variance, kExactRelative * variance) << c;
      const Matrix<2, 2> q = turbulence.noise_covariance(c);
      const Matrix<2, 2> lyapunov = a * p * a.transpose() + q - p;
      EXPECT_LT(lyapunov.cwiseAbs().maxCoeff(), kExactRelative * p.cwiseAbs().maxCoeff()) << c << " " << altitude;
      EXPECT_GT(q.determinant(), 0.0);
      Matrix<2, 2> power = Matrix<2, 2>::Identity();
      for (int k = 1; k <= 400; ++k) {
        power = a * power;
        const double expected = DrydenCorrelation(s, airspeed, c, k * kStep);
        EXPECT_NEAR(out.dot(power * p * out), expected, kExactRelative * variance) << c << " lag " << k;
      }
    }
  }
}

// ---- statistics of the generated process ----------------------------------------------------

constexpr int kSeeds = 4;
constexpr int kSamplesPerSeed = 1 << 17;  // 2621 s: ~390 T_u, ~2600 T_w per seed

struct Record {
  std::vector<Vector3d> samples;
};

Record Generate(std::uint64_t seed, const DrydenScales& s) {
  DrydenTurbulence turbulence(s, kAirspeed, kStep);
  RandomStream stream(seed, 0, StreamId("turbulence"));
  auto normals = [&stream] {
    TurbulenceNormals n;
    for (int i = 0; i < kTurbulenceNormals; ++i) n(i) = stream.Normal();
    return n;
  };
  turbulence.Start(normals());
  Record r;
  r.samples.reserve(kSamplesPerSeed);
  for (int k = 0; k < kSamplesPerSeed; ++k) {
    r.samples.push_back(turbulence.velocity());
    turbulence.Step(normals());
  }
  return r;
}

class TurbulenceStatisticsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scales_ = LowAltitudeScales(kModerateW20, kAltitude);
    for (int seed = 0; seed < kSeeds; ++seed) records_.push_back(Generate(1000 + seed, scales_));
  }
  // Exact correlation coefficient ρ_c(k) of the sampled process.
  static double Rho(int c, int k) {
    return DrydenCorrelation(scales_, kAirspeed, c, k * kStep) / DrydenCorrelation(scales_, kAirspeed, c, 0.0);
  }
  // Pooled Σ x_c(i) x_d(i + k) / N over all seeds.
  static double Covariance(int c, int d, int k) {
    double sum = 0.0;
    long n = 0;
    for (const Record& r : records_) {
      for (int i = 0; i + k < kSamplesPerSeed; ++i) sum += r.samples[i](c) * r.samples[i + k](d);
      n += kSamplesPerSeed - k;
    }
    return sum / static_cast<double>(n);
  }
  static int Lag(int c) { return static_cast<int>(std::lround(scales_.length_m(c) / kAirspeed / kStep)); }
  static inline DrydenScales scales_;
  static inline std::vector<Record> records_;
};

// The known-mean estimator s² = (1/n) Σ x² of a stationary Gaussian sequence has
// Var(s²) = (2σ⁴/n²) Σ_i Σ_j ρ(i − j)²; the 99 % band is σ² ± 2.576 sd (per seed record, pooled).
TEST_F(TurbulenceStatisticsTest, VarianceOfEachComponentIsInsideTheEstimators99PercentBand) {
  for (int c = 0; c < 3; ++c) {
    const double variance = scales_.sigma_m_s(c) * scales_.sigma_m_s(c);
    double pairs = kSamplesPerSeed;  // Σ_i Σ_j ρ(i − j)² of one record
    for (int k = 1; k < kSamplesPerSeed; ++k) {
      const double rho = Rho(c, k);
      if (std::abs(rho) < 1e-9) break;
      pairs += 2.0 * (kSamplesPerSeed - k) * rho * rho;
    }
    const double n = static_cast<double>(kSeeds) * kSamplesPerSeed;
    const double sd = std::sqrt(2.0 * variance * variance * kSeeds * pairs) / n;
    const double estimate = Covariance(c, c, 0);
    EXPECT_NEAR(estimate, variance, 2.576 * sd) << "component " << c << ": σ² " << variance << ", sd " << sd;
  }
}

// Bartlett's variance of the sample autocorrelation r_k of a long record:
// Var r_k ≈ (1/n) Σ_m (ρ²_{m+k} + ρ_{m−k}ρ_{m+k} − 4ρ_kρ_mρ_{m+k} + 2ρ²_mρ²_k).
double BartlettSd(const std::function<double(int)>& rho, int k, double n) {
  double sum = 0.0;
  for (int m = -4000; m <= 4000; ++m) {
    auto r = [&rho](int j) { return rho(std::abs(j)); };
    sum += r(m + k) * r(m + k) + r(m - k) * r(m + k) - 4 * r(k) * r(m) * r(m + k) + 2 * r(m) * r(m) * r(k) * r(k);
  }
  return std::sqrt(sum / n);
}

// u: exp(−Vτ/L_u); w: (1 − Vτ/2L_w) exp(−Vτ/L_w), at τ = T/2, T, 2T; within 4 Bartlett sd.
TEST_F(TurbulenceStatisticsTest, AutocorrelationFollowsTheDrydenForms) {
  const double n = static_cast<double>(kSeeds) * kSamplesPerSeed;
  for (int c : {0, 2}) {
    const double c0 = Covariance(c, c, 0);
    for (int k : {Lag(c) / 2, Lag(c), 2 * Lag(c)}) {
      const double tau = k * kStep;
      const double xi = kAirspeed * tau / scales_.length_m(c);
      const double analytic = c == 0 ? std::exp(-xi) : (1.0 - 0.5 * xi) * std::exp(-xi);
      const double sd = BartlettSd([c](int j) { return Rho(c, j); }, k, n);
      EXPECT_NEAR(Covariance(c, c, k) / c0, analytic, 4.0 * sd) << "component " << c << " lag " << tau << " s";
    }
  }
}

// Welch (Hann, 4096-sample segments, 50 % overlap: 252 segments) at 0.1, 0.5 and 2 Hz, averaged
// over the 5 bins around each, against the analytic PSD of the sampled process (the continuous
// one-sided PSD folded at Nyquist). Relative sd of the 5-bin average ≈ 4 %; Hann leakage at ≥ 8
// bins from DC on a 1/f² slope < 2 %: tolerance 15 %.
TEST_F(TurbulenceStatisticsTest, WelchPsdMatchesTheAnalyticPsdAtThreeFrequencies) {
  constexpr int kSegment = 4096;
  constexpr double kTolerance = 0.15;
  constexpr int kHalfBins = 2;
  const double df = 1.0 / (kSegment * kStep), fs = 1.0 / kStep;
  std::vector<double> window(kSegment);
  double window_power = 0.0;
  for (int i = 0; i < kSegment; ++i) {
    window[i] = 0.5 - 0.5 * std::cos(2 * kPi * i / kSegment);
    window_power += window[i] * window[i];
  }
  auto sampled_psd = [&](int c, double f) {  // one-sided, per Hz
    double sum = 0.0;
    for (int m = -200; m <= 200; ++m) sum += 2 * kPi * DrydenPsd(scales_, kAirspeed, c, 2 * kPi * std::abs(f + m * fs));
    return sum;
  };
  for (double f0 : {0.1, 0.5, 2.0}) {
    const int centre = static_cast<int>(std::lround(f0 / df));
    for (int c = 0; c < 3; ++c) {
      double estimate = 0.0, analytic = 0.0;
      int segments = 0;
      for (int bin = centre - kHalfBins; bin <= centre + kHalfBins; ++bin) {
        analytic += sampled_psd(c, bin * df);
        const std::complex<double> rotation = std::polar(1.0, -2 * kPi * bin / kSegment);
        for (const Record& r : records_) {
          for (int start = 0; start + kSegment <= kSamplesPerSeed; start += kSegment / 2) {
            std::complex<double> phase = 1.0, sum = 0.0;
            for (int i = 0; i < kSegment; ++i) {
              sum += window[i] * r.samples[start + i](c) * phase;
              phase *= rotation;
            }
            estimate += 2.0 * kStep * std::norm(sum) / window_power;
            if (bin == centre && c == 0) ++segments;
          }
        }
      }
      if (c == 0) {
        EXPECT_EQ(segments, 252);
      }
      estimate /= (2 * kHalfBins + 1) * (kSeeds * (2 * kSamplesPerSeed / kSegment - 1));
      analytic /= 2 * kHalfBins + 1;
      EXPECT_NEAR(estimate / analytic, 1.0, kTolerance) << "component " << c << " at " << f0 << " Hz";
    }
  }
}

// Independent components: |r_cd| within 4 sd of 0, Var r_cd = (1/n) Σ_k ρ_c(k) ρ_d(k) (Bartlett).
TEST_F(TurbulenceStatisticsTest, ComponentsAreUncorrelated) {
  const double n = static_cast<double>(kSeeds) * kSamplesPerSeed;
  for (const auto& [c, d] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    double sum = 1.0;
    for (int k = 1; k < 20000; ++k) sum += 2.0 * Rho(c, k) * Rho(d, k);
    const double sd = std::sqrt(sum / n);
    const double r = Covariance(c, d, 0) / std::sqrt(Covariance(c, c, 0) * Covariance(d, d, 0));
    EXPECT_NEAR(r, 0.0, 4.0 * sd) << c << " " << d;
  }
}

TEST(TurbulenceTest, SameSeedSameBytesOtherSeedOtherBytes) {
  const DrydenScales s = LowAltitudeScales(kModerateW20, kAltitude);
  const Record a = Generate(42, s), b = Generate(42, s), c = Generate(43, s);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(std::memcmp(a.samples.data(), b.samples.data(), a.samples.size() * sizeof(Vector3d)), 0);
  EXPECT_NE(std::memcmp(a.samples.data(), c.samples.data(), a.samples.size() * sizeof(Vector3d)), 0);
}

}  // namespace
}  // namespace shc::model
