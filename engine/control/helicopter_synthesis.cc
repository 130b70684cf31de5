#include "engine/control/helicopter_synthesis.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"
#include "engine/model/canonical.h"
#include "engine/model/state.h"
#include "engine/model/trim.h"

namespace shc::control {
namespace {

// Design-model sizes (seed E130).
constexpr int kPlantStates = model::kDesignStates;
constexpr int kInputs = model::kNumActuators;
constexpr int kOutputs = model::kDesignOutputs;
constexpr int kExtendedStates = kPlantStates + kOutputs;

// Effectiveness at or above this is "healthy": the bias has no effect (1 - λ = 0).
constexpr double kHealthyEffectiveness = 1.0;

}  // namespace

HelicopterDesignBasis MakeHoverDesignBasis(const model::HeliParameters& params) {
  HelicopterDesignBasis basis;
  const model::TrimResult trim = model::Trim(params, 0.0);
  basis.trim_converged = trim.converged;
  basis.model_hash = model::ModelHash(params);
  basis.trim_servos = VectorXd(trim.servos);
  if (!trim.converged) return basis;
  const model::FullLinearModel full = model::LinearizeFull(params, trim);
  basis.design = model::ReduceToDesign(full, params.integration.control_period_s);
  return basis;
}

LqrWeights ChapterWeights() {
  VectorXd qx(kExtendedStates);
  qx << 0, 0, 0, 0.01, 0.01, 0.01, 3, 1, 0.02, 0, 0, 0, 0.1, 0.1, 0.001, 0.001, 0.003, 0.01;
  VectorXd qu(kInputs);
  qu << 1, 1, 1, 0.5, 0.1;
  return LqrWeights{MatrixXd(qx.asDiagonal()), MatrixXd(qu.asDiagonal())};
}

Headroom SaturationHeadroom(const VectorXd& trim_servos, const VectorXd& effectiveness,
                            const VectorXd& bias, double lambda_width, double bias_width) {
  const int m = static_cast<int>(trim_servos.size());
  SHC_CHECK(m > 0 && effectiveness.size() == m && bias.size() == m)
      << "SaturationHeadroom: trim, effectiveness and bias must have the same size";
  SHC_CHECK(lambda_width >= 0.0 && bias_width >= 0.0) << "cell widths must be >= 0";
  Headroom h;
  h.holdable = true;
  h.equilibrium_command = VectorXd::Zero(m);
  h.levels = VectorXd::Zero(m);
  for (int i = 0; i < m; ++i) {
    const double s = trim_servos(i);
    const double lambda = effectiveness(i);
    SHC_CHECK(lambda >= 0.0 && lambda <= 1.0 && std::abs(bias(i)) <= 1.0 + 1e-12)
        << "actuator " << i << ": effectiveness must be in [0, 1] and |bias| <= 1";
    double worst = s;
    if (lambda < kHealthyEffectiveness) {
      if (lambda < kMinEffectiveness) {
        h.holdable = false;
        h.message = "actuator " + std::to_string(i) + " effectiveness " + std::to_string(lambda) +
                    " below " + std::to_string(kMinEffectiveness) +
                    ": trim not holdable through the command (stuck-actuator re-trim not modelled)";
        worst = 1.0;
      } else {
        const double lambda_hi = std::min(1.0, lambda + lambda_width);
        worst = 0.0;
        for (double l : {lambda, lambda_hi}) {
          for (double b : {bias(i), bias(i) + bias_width}) {
            const double v_eq = (s - (1.0 - l) * b) / l;
            if (std::abs(v_eq) > std::abs(worst)) worst = v_eq;
          }
        }
      }
    }
    h.equilibrium_command(i) = worst;
    h.levels(i) = 1.0 - std::abs(worst);
    if (!(h.levels(i) > 0.0) && h.holdable) {
      h.holdable = false;
      h.message = "actuator " + std::to_string(i) + ": equilibrium command " +
                  std::to_string(worst) + " leaves no headroom within |v| <= 1";
    }
  }
  return h;
}

MatrixXd PositionSelection(int num_states) {
  SHC_CHECK(num_states >= 3) << "need at least 3 states";
  MatrixXd L = MatrixXd::Zero(3, num_states);
  L.leftCols(3).setIdentity();
  return L;
}

HelicopterSynthesis SynthesizeHelicopter(const HelicopterDesignBasis& basis,
                                         const HelicopterSynthesisRequest& request) {
  SHC_CHECK(basis.trim_converged) << "SynthesizeHelicopter: the design basis has no converged trim";
  SHC_CHECK(basis.trim_servos.size() == kInputs) << "trim_servos must have " << kInputs << " entries";
  const VectorXd lambda =
      request.effectiveness.size() == 0 ? VectorXd::Ones(kInputs) : request.effectiveness;
  SHC_CHECK(lambda.size() == kInputs) << "effectiveness must have " << kInputs << " entries";

  HelicopterSynthesis out;
  out.system = BuildExtendedSystem(basis.design.Ad, basis.design.Bd, basis.design.C,
                                   basis.design.Ts, lambda);
  out.theorem3 = std::isfinite(request.obstacle_clearance_m);
  if (request.saturation_levels.size() != 0) {
    SHC_CHECK(request.saturation_levels.size() == kInputs)
        << "saturation_levels must have " << kInputs << " entries";
    out.saturation_levels = request.saturation_levels;
  } else {
    const Headroom h =
        SaturationHeadroom(basis.trim_servos, lambda, VectorXd::Zero(kInputs));
    if (!h.holdable) {
      out.result.message = h.message;
      return out;
    }
    out.saturation_levels = h.levels;
  }
  if (!(out.saturation_levels.array() > 0.0).all()) {
    out.result.message = "no saturation headroom on some actuator";
    return out;
  }
  AntiWindupOptions options = request.options;
  options.saturation_levels = out.saturation_levels;
  if (!out.theorem3) {
    out.result = SynthesizeTheorem2(out.system, request.weights, options);
    return out;
  }
  if (!(request.obstacle_clearance_m > 0.0)) {
    out.result.message = "obstacle clearance " + std::to_string(request.obstacle_clearance_m) +
                         " m <= 0: no invariant set fits";
    return out;
  }
  Theorem3Request t3;
  t3.eta = 0.0;  // Rs = I: lambda plays eta's role (file comment)
  t3.obstacle_selection = PositionSelection(out.system.num_states());
  const double c = request.obstacle_clearance_m;
  t3.obstacle_W0 = c * c * MatrixXd::Identity(3, 3);
  out.result = SynthesizeTheorem3(out.system, request.weights, t3, options);
  return out;
}

}  // namespace shc::control
