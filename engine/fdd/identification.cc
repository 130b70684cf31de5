#include "engine/fdd/identification.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"

namespace shc::fdd {

LnnInput PerEquationEstimates(int actuator, const State& residual, const InputMatrix& G,
                              const Input& filter_input, double gain_floor) {
  SHC_CHECK(actuator >= 0 && actuator < kFailable) << actuator;
  LnnInput p;
  for (int k = 0; k < kLnnInputs; ++k) {
    const int row = kLnnRows[k];
    const double gain = G(row, actuator);
    p(k) = filter_input(actuator) + (std::abs(gain) >= gain_floor ? residual(row) / gain : 0.0);
  }
  return p;
}

double LeastSquaresEstimate(int actuator, const State& residual, const InputMatrix& G,
                            const Input& filter_input) {
  SHC_CHECK(actuator >= 0 && actuator < kFailable) << actuator;
  const double gg = G.col(actuator).squaredNorm();
  if (gg <= 0.0) return filter_input(actuator);
  return filter_input(actuator) + G.col(actuator).dot(residual) / gg;
}

AhcEstimator::AhcEstimator(const AhcOptions& options) : options_(options) {
  SHC_CHECK(options.window >= 2 && options.window <= kMaxAhcWindow) << options.window;
  SHC_CHECK(options.command_min > 0.0) << options.command_min;
  Reset();
}

void AhcEstimator::Reset() {
  count_ = 0;
  estimate_ = AhcEstimate{};
}

AhcEstimate AhcEstimator::Add(double command, double estimate) {
  const int n_window = options_.window;
  v_[count_ % n_window] = command;
  u_[count_ % n_window] = estimate;
  ++count_;
  const int n = std::min(count_, n_window);
  // Sums recomputed over the window (N ≤ 1024 multiply-adds): no drift from running sums.
  double sv = 0, su = 0, svv = 0, suv = 0;
  for (int i = 0; i < n; ++i) {
    sv += v_[i];
    su += u_[i];
    svv += v_[i] * v_[i];
    suv += u_[i] * v_[i];
  }
  AhcEstimate e;
  e.samples = n;
  const double dn = static_cast<double>(n);
  if (svv >= dn * options_.command_min * options_.command_min) {
    e.valid = true;
    e.effectiveness = suv / svv;
  }
  const double mean_v = sv / dn, mean_u = su / dn;
  const double var_v = svv / dn - mean_v * mean_v;
  if (options_.estimate_bias && n >= 2 && var_v >= options_.excitation_min * options_.excitation_min) {
    const double cov = suv / dn - mean_u * mean_v;
    const double lambda = cov / var_v;
    const double offset = mean_u - lambda * mean_v;
    if (1.0 - lambda >= options_.bias_guard) {
      e.valid = true;
      e.effectiveness = lambda;
      e.bias_identified = true;
      e.bias = offset / (1.0 - lambda);
    }
  }
  estimate_ = e;
  return e;
}

}  // namespace shc::fdd
