#include "engine/campaign/search.h"

#include <cmath>
#include <limits>

#include <nlopt.h>

#include "engine/common/check.h"

namespace shc::campaign {
namespace {

struct Call {
  const std::function<double(const std::vector<double>&)>* objective;
  OptimumResult* result;
  const char* stage;
  bool maximise;
  bool have_best = false;
};

// NLopt's callback: records the call, keeps the best, maps non-finite values to the worst.
double Trampoline(unsigned n, const double* x, double* gradient, void* data) {
  SHC_CHECK(gradient == nullptr) << "derivative-free algorithms ask no gradient";
  Call* call = static_cast<Call*>(data);
  std::vector<double> point(x, x + n);
  double value = (*call->objective)(point);
  const double worst = call->maximise ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  if (!std::isfinite(value)) value = worst;
  OptimumResult& r = *call->result;
  r.evaluations.push_back({static_cast<int>(r.evaluations.size()), call->stage, point, value});
  const bool better = call->maximise ? value > r.value : value < r.value;
  if (r.x.empty() || better) {
    r.x = point;
    r.value = value;
  }
  // NLopt cannot handle ±∞; a large finite value keeps the worst point worst.
  return std::isfinite(value) ? value : (call->maximise ? -1e300 : 1e300);
}

std::string RunStage(nlopt_algorithm algorithm, const SearchBox& box, int evaluations, double x_tolerance,
                     std::vector<double>* x, Call* call) {
  const auto n = static_cast<unsigned>(box.lower.size());
  nlopt_opt opt = nlopt_create(algorithm, n);
  SHC_CHECK(opt != nullptr) << "nlopt_create failed";
  nlopt_set_lower_bounds(opt, box.lower.data());
  nlopt_set_upper_bounds(opt, box.upper.data());
  if (call->maximise) {
    nlopt_set_max_objective(opt, Trampoline, call);
  } else {
    nlopt_set_min_objective(opt, Trampoline, call);
  }
  nlopt_set_maxeval(opt, evaluations);
  if (x_tolerance > 0.0) nlopt_set_xtol_rel(opt, x_tolerance);
  std::vector<double> step(n);
  for (unsigned i = 0; i < n; ++i) step[i] = 0.1 * (box.upper[i] - box.lower[i]);
  if (algorithm != NLOPT_GN_DIRECT_L) nlopt_set_initial_step(opt, step.data());
  double value = 0.0;
  const nlopt_result code = nlopt_optimize(opt, x->data(), &value);
  nlopt_destroy(opt);
  return nlopt_result_to_string(code);
}

}  // namespace

OptimumResult OptimiseDerivativeFree(const std::function<double(const std::vector<double>&)>& objective,
                                     const SearchBox& box, const OptimizerOptions& options) {
  SHC_CHECK(!box.lower.empty() && box.lower.size() == box.upper.size()) << "the search box needs >= 1 coordinate";
  for (std::size_t i = 0; i < box.lower.size(); ++i) {
    SHC_CHECK(box.lower[i] < box.upper[i]) << "search box coordinate " << i << " is empty";
  }
  SHC_CHECK(options.evaluations >= 10) << "at least 10 evaluations";
  SHC_CHECK(options.global_share > 0.0 && options.global_share < 1.0) << "global_share in (0, 1)";
  OptimumResult result;
  Call call{&objective, &result, "global", options.maximise};
  const int global = std::max(1, static_cast<int>(options.global_share * options.evaluations));
  std::vector<double> x(box.lower.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.5 * (box.lower[i] + box.upper[i]);
  result.global_termination = RunStage(NLOPT_GN_DIRECT_L, box, global, 0.0, &x, &call);
  const int local = options.evaluations - static_cast<int>(result.evaluations.size());
  if (local > 0) {
    call.stage = "local";
    x = result.x;
    const nlopt_algorithm algorithm = box.lower.size() >= 2 ? NLOPT_LN_BOBYQA : NLOPT_LN_SBPLX;
    result.local_termination = RunStage(algorithm, box, local, options.x_tolerance, &x, &call);
  }
  return result;
}

BisectionResult BisectBoundary(const std::function<bool(double)>& survives, double lo, double hi, double tolerance) {
  SHC_CHECK(lo < hi && tolerance > 0.0) << "bisection needs lo < hi and tolerance > 0";
  BisectionResult r;
  auto ask = [&](double lambda) {
    const bool s = survives(lambda);
    r.evaluations.emplace_back(lambda, s);
    return s;
  };
  r.survives_low = ask(lo);
  r.survives_high = ask(hi);
  r.bracketed = !r.survives_low && r.survives_high;
  r.low = lo;
  r.high = hi;
  if (!r.bracketed) return r;
  while (r.high - r.low > tolerance) {
    const double middle = 0.5 * (r.low + r.high);
    (ask(middle) ? r.high : r.low) = middle;
  }
  r.boundary = 0.5 * (r.low + r.high);
  return r;
}

}  // namespace shc::campaign
