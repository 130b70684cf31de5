#include "engine/fdd/isolation.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"
#include "engine/fdd/identification.h"

namespace shc::fdd {

IsolationBank::IsolationBank(const SimplifiedModel& model, const LnnWeights& weights,
                             const IsolationOptions& options)
    : model_(model), weights_(weights), options_(options) {
  SHC_CHECK(options.window >= 1 && options.window <= kMaxIsolationWindow) << options.window;
  SHC_CHECK(options.hold >= 1) << options.hold;
  Reset();
}

void IsolationBank::Reset() {
  for (auto& h : history_) h.fill(0.0);
  count_ = 0;
  leader_ = -1;
  leader_run_ = 0;
  isolated_ = -1;
  isolate_time_ = std::numeric_limits<double>::quiet_NaN();
  switches_ = 0;
}

IsolationStep IsolationBank::Step(double t, const State& previous_state, const Input& filter_input,
                                  const State& estimate, const State& residual, const InputMatrix& G,
                                  const State& variance, bool detected) {
  IsolationStep out;
  const int w = options_.window;
  const int slot = count_ % w;
  ++count_;
  const int n = std::min(count_, w);
  for (int i = 0; i < kFailable; ++i) {
    out.lnn_input[i] = PerEquationEstimates(i, residual, G, filter_input, options_.gain_floor);
    out.estimate[i] = weights_.neuron[i].Evaluate(out.lnn_input[i]);
    Input u_iso = filter_input;
    u_iso(i) = out.estimate[i];
    const State difference = model_.Step(previous_state, u_iso) - estimate;
    double res = 0.0;
    for (int j = 0; j < kStates; ++j) {
      const double weight = options_.weighted ? 1.0 / std::max(variance(j), 1e-24) : 1.0;
      res += weight * difference(j) * difference(j);
    }
    out.residual[i] = std::isfinite(res) ? res : std::numeric_limits<double>::infinity();
    history_[i][slot] = out.residual[i];
    double sum = 0.0;
    for (int k = 0; k < n; ++k) sum += history_[i][k];
    out.mean_residual[i] = sum / n;
  }
  if (detected) {
    int best = 0;
    for (int i = 1; i < kFailable; ++i) {
      if (out.mean_residual[i] < out.mean_residual[best]) best = i;
    }
    out.candidate = best;
    if (best == leader_) {
      ++leader_run_;
    } else {
      leader_ = best;
      leader_run_ = 1;
    }
    if (leader_run_ >= options_.hold && leader_ != isolated_) {
      if (isolated_ < 0) {
        isolate_time_ = t;
      } else {
        ++switches_;
      }
      isolated_ = leader_;
    }
  }
  out.isolated = isolated_;
  return out;
}

}  // namespace shc::fdd
