#pragma once
/// @file
/// The numerical core of `shc campaign search` (docs/adaptive.md §2): a derivative-free worst-case
/// search over a box and a bisection for a recoverability boundary. Both take the objective as a
/// function, so an analytic test objective goes through exactly the code that flies flights
/// (search_flights.h builds the flight objective).
///
/// Worst case: maximise f(x) over the box [lower, upper] ⊂ ℝⁿ with NLopt, first globally with
/// DIRECT-L (Gablonsky & Kelley, "A locally-biased form of the DIRECT algorithm", J. Global Optim.
/// 21 (2001) 27–37: deterministic, needs only the box, no starting point and no gradient; suited to
/// a few coordinates and a noisy-looking but deterministic flight objective), then locally from the
/// best point found with BOBYQA (Powell, "The BOBYQA algorithm for bound constrained optimization
/// without derivatives", Cambridge NA Report 2009/06: bound constraints are native and it builds a
/// quadratic model, so it converges fast on a smooth optimum; COBYLA would only be needed for
/// general inequality constraints, which a box of supports does not have). BOBYQA needs n ≥ 2; for
/// one coordinate the local stage is NLopt's Sbplx (Rowan's subplex, Nelder–Mead on subspaces).
/// The objective is called sequentially in NLopt's order, so the search is deterministic.
///
/// Boundary: for a predicate survives(λ) that is false at the low end and true at the high end of
/// [lo, hi], bisection halves the bracket until its width is ≤ tolerance and returns the midpoint
/// λ*; |λ* − λ_true| ≤ tolerance / 2 for a monotone predicate.
///
/// Thread-safety: pure functions of their arguments (the objective may fly flights in parallel).

#include <functional>
#include <string>
#include <vector>

namespace shc::campaign {

/// A box [lower, upper] (same size, lower < upper component-wise).
struct SearchBox {
  std::vector<double> lower;
  std::vector<double> upper;
};

struct OptimizerOptions {
  int evaluations = 200;        ///< total budget of objective calls, ≥ 10
  double global_share = 0.6;    ///< share of the budget for DIRECT-L, in (0, 1)
  double x_tolerance = 1e-8;    ///< local stage: stop when a step moves x by less (relative to the box)
  bool maximise = true;
};

/// One call of the objective, in call order: what was evaluated and what it gave.
struct Evaluation {
  int iteration = 0;            ///< 0-based call number
  std::string stage;            ///< "global" | "local"
  std::vector<double> x;
  double value = 0.0;
};

struct OptimumResult {
  std::vector<double> x;        ///< the best point of either stage
  double value = 0.0;
  std::vector<Evaluation> evaluations;
  std::string global_termination;  ///< NLopt's result code name
  std::string local_termination;
};

/// Maximises (or minimises) `objective` over `box`. A non-finite objective value counts as the
/// worst possible value (−∞ when maximising). @throws std::logic_error for an empty or inverted box
/// or options out of range.
OptimumResult OptimiseDerivativeFree(const std::function<double(const std::vector<double>&)>& objective,
                                     const SearchBox& box, const OptimizerOptions& options);

struct BisectionResult {
  bool bracketed = false;   ///< survives(lo) false and survives(hi) true
  bool survives_low = false;
  bool survives_high = false;
  double boundary = 0.0;    ///< midpoint of the final bracket (when bracketed)
  double low = 0.0;         ///< the final bracket: fails at low, survives at high
  double high = 0.0;
  std::vector<std::pair<double, bool>> evaluations;  ///< (λ, survived) in call order
};

/// Bisection of `survives` on [lo, hi] to a bracket of width ≤ tolerance (> 0).
BisectionResult BisectBoundary(const std::function<bool(double)>& survives, double lo, double hi, double tolerance);

}  // namespace shc::campaign
