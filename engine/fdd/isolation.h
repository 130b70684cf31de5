#pragma once
/// @file
/// Fault isolation bank (seed §3.2, Fig. 2, Eq. E105): four identification modules in parallel,
/// module i assuming actuator i (left, right, back, tail) faulty.
///
/// Module i: p_i from Eq. (3) (identification.h), isolation manipulated variable û_i = LNN_i(p_i)
/// (= λ̂_i v_i, the isolation AHC λ̂_i = û_i / v_i with the others at 1), input
/// u_iso,i = u° with component i replaced by û_i, state x_iso,i = f(x̂k−1|k−1, u_iso,i), and
///     res_i = (x_iso,i − x_est)ᵀ W (x_iso,i − x_est),    x_est = x̂k|k,
/// with W = I as printed (option: the WSSR weights diag(1/σ²)). res_i is averaged over a
/// sliding window of `window` samples. After detection the module with the smallest averaged
/// residual is the candidate; it is isolated (and the isolation is held) once it has been the
/// candidate for `hold` consecutive samples; a different candidate replaces it only by the same
/// rule. This hold window suppresses the early misdiagnosis reported in seed §7.1.
///
/// No heap; not thread-safe (one per flight).

#include <array>
#include <limits>

#include "engine/fdd/lnn.h"
#include "engine/fdd/simplified_model.h"

namespace shc::fdd {

inline constexpr int kMaxIsolationWindow = 256;

struct IsolationOptions {
  int window = 10;          ///< samples in the residual average (0.2 s), 1..kMaxIsolationWindow
  int hold = 15;            ///< consecutive samples as candidate before isolation (0.3 s)
  bool weighted = false;    ///< false: W = I (seed E105); true: W = diag(1/σ²) of the filter
  double gain_floor = 1e-4; ///< see PerEquationEstimates
};

struct IsolationStep {
  std::array<double, kFailable> residual{};       ///< res_i of this sample
  std::array<double, kFailable> mean_residual{};  ///< window average
  std::array<double, kFailable> estimate{};       ///< û_i
  std::array<LnnInput, kFailable> lnn_input{};    ///< p_i
  int candidate = -1;       ///< argmin of the averaged residuals (after detection), else −1
  int isolated = -1;        ///< isolated actuator, −1 until isolation
};

class IsolationBank {
 public:
  IsolationBank(const SimplifiedModel& model, const LnnWeights& weights, const IsolationOptions& options);
  void Reset();

  /// One sample. `previous_state` = x̂k−1|k−1, `filter_input` = u° of the last prediction,
  /// `estimate` = x̂k|k, `residual` = r_k, `G` = ∂f/∂u of the last prediction, `variance` =
  /// diag(K S Kᵀ) (used when weighted). `detected`: decisions start at detection. `t` [s].
  IsolationStep Step(double t, const State& previous_state, const Input& filter_input,
                     const State& estimate, const State& residual, const InputMatrix& G,
                     const State& variance, bool detected);

  int isolated() const { return isolated_; }
  /// Time of the first isolation; NaN before.
  double isolate_time() const { return isolate_time_; }
  /// Number of changes of the isolated actuator after the first isolation.
  int switches() const { return switches_; }

 private:
  SimplifiedModel model_;
  LnnWeights weights_;
  IsolationOptions options_;
  std::array<std::array<double, kMaxIsolationWindow>, kFailable> history_{};
  int count_ = 0;
  int leader_ = -1;
  int leader_run_ = 0;
  int isolated_ = -1;
  double isolate_time_ = std::numeric_limits<double>::quiet_NaN();
  int switches_ = 0;
};

}  // namespace shc::fdd
