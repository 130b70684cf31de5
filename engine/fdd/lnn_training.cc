#include "engine/fdd/lnn_training.h"

#include <cmath>

#include <Eigen/QR>
#include <ceres/ceres.h>

#include "engine/common/check.h"

namespace shc::fdd {
namespace {

constexpr int kParameters = kLnnInputs + 1;  // W (6) and b

// r = W p + b − u with its exact (constant) Jacobian [pᵀ 1].
class NeuronResidual final : public ceres::SizedCostFunction<1, kParameters> {
 public:
  explicit NeuronResidual(const LnnSample& sample) : sample_(sample) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* w = parameters[0];
    double a = w[kLnnInputs];
    for (int i = 0; i < kLnnInputs; ++i) a += w[i] * sample_.p(i);
    residuals[0] = a - sample_.target;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int i = 0; i < kLnnInputs; ++i) jacobians[0][i] = sample_.p(i);
      jacobians[0][kLnnInputs] = 1.0;
    }
    return true;
  }

 private:
  LnnSample sample_;
};

}  // namespace

std::vector<LnnSample> SamplesFromTrace(const std::vector<FddTraceRow>& trace, int actuator,
                                        const LnnTrainingOptions& options) {
  SHC_CHECK(actuator >= 0 && actuator < kFailable) << actuator;
  std::vector<LnnSample> samples;
  const double faulty_from = options.fault_time_s + options.skip_after_onset_s;
  for (const FddTraceRow& row : trace) {
    const bool faulty = row.t >= faulty_from - 1e-9;
    const bool healthy = options.include_healthy_samples && row.t >= options.healthy_from_s - 1e-9 &&
                         row.t < options.fault_time_s - 1e-9;
    if (!faulty && !healthy) continue;
    samples.push_back(LnnSample{row.lnn_input[actuator], row.manipulated(actuator)});
  }
  return samples;
}

ClosedFormFit FitNeuronClosedForm(std::span<const LnnSample> samples) {
  SHC_CHECK(samples.size() >= static_cast<std::size_t>(kParameters)) << samples.size();
  MatrixXd A(samples.size(), kParameters);
  VectorXd y(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    A.row(k).head<kLnnInputs>() = samples[k].p.transpose();
    A(k, kLnnInputs) = 1.0;
    y(k) = samples[k].target;
  }
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(A);
  ClosedFormFit fit;
  fit.rank_deficient = qr.rank() < kParameters;
  const VectorXd x = qr.solve(y);
  fit.neuron.W = x.head<kLnnInputs>();
  fit.neuron.b = x(kLnnInputs);
  return fit;
}

NeuronFit FitNeuronCeres(std::span<const LnnSample> samples, bool robust, double huber_scale,
                         int max_iterations) {
  SHC_CHECK(!samples.empty());
  SHC_CHECK(!robust || huber_scale > 0.0) << huber_scale;
  // Start from the plain average of the per-equation estimates (W = 1/6, b = 0).
  double parameters[kParameters];
  for (int i = 0; i < kLnnInputs; ++i) parameters[i] = 1.0 / kLnnInputs;
  parameters[kLnnInputs] = 0.0;
  ceres::Problem problem;
  for (const LnnSample& s : samples) {
    ceres::LossFunction* loss = robust ? new ceres::HuberLoss(huber_scale) : nullptr;
    problem.AddResidualBlock(new NeuronResidual(s), loss, parameters);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  // The problem is linear: an (almost) undamped first step is the Gauss–Newton = least-squares
  // solution, which later steps refine to round-off.
  options.initial_trust_region_radius = 1e16;
  options.max_trust_region_radius = 1e32;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  NeuronFit fit;
  for (int i = 0; i < kLnnInputs; ++i) fit.neuron.W(i) = parameters[i];
  fit.neuron.b = parameters[kLnnInputs];
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
  fit.iterations = static_cast<int>(summary.iterations.size());
  fit.final_cost = summary.final_cost;
  return fit;
}

double Rmse(const LinearNeuron& neuron, std::span<const LnnSample> samples) {
  if (samples.empty()) return 0.0;
  double sum = 0.0;
  for (const LnnSample& s : samples) {
    const double e = neuron.Evaluate(s.p) - s.target;
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(samples.size()));
}

LnnTrainingResult TrainLnn(const FddFlightSetup& setup, const LnnTrainingOptions& options) {
  SHC_CHECK(!options.effectiveness.empty());
  SHC_CHECK(options.fault_time_s + options.skip_after_onset_s < options.duration_s)
      << options.fault_time_s << " + " << options.skip_after_onset_s << " vs " << options.duration_s;
  LnnTrainingResult result;
  const LnnWeights untrained;  // p does not depend on the weights
  std::uint64_t index = 0;
  for (int actuator = 0; actuator < kFailable; ++actuator) {
    std::vector<LnnSample> train, validation;
    for (double lambda : options.effectiveness) {
      SHC_CHECK(lambda >= 0.0 && lambda <= 1.0) << lambda;
      for (int role = 0; role < 2; ++role) {
        FddFlightSpec spec;
        spec.seed = options.seed;
        spec.index = index++;
        spec.duration_s = options.duration_s;
        spec.fault.actuator = actuator;
        spec.fault.kind = model::FaultKind::kAbrupt;
        spec.fault.onset_s = options.fault_time_s;
        spec.fault.effectiveness = lambda;
        spec.fault.bias = options.bias;
        spec.fdd = DefaultDiagnoserOptions(setup.params);
        std::vector<FddTraceRow> trace;
        const FddFlightResult flight = FlyFddFlight(setup, spec, untrained, &trace);
        ++result.flights;
        if (flight.outcome != FddFlightOutcome::kCompleted) ++result.lost_flights;
        const std::vector<LnnSample> s = SamplesFromTrace(trace, actuator, options);
        (role == 0 ? train : validation).insert((role == 0 ? train : validation).end(), s.begin(), s.end());
      }
    }
    const NeuronFit fit = FitNeuronCeres(train, options.robust_loss, options.huber_scale, options.max_iterations);
    result.weights.neuron[actuator] = fit.neuron;
    LnnActuatorReport& report = result.report[actuator];
    report.train_samples = static_cast<int>(train.size());
    report.validation_samples = static_cast<int>(validation.size());
    report.train_rmse = Rmse(fit.neuron, train);
    report.validation_rmse = Rmse(fit.neuron, validation);
    report.converged = fit.converged;
  }
  return result;
}

}  // namespace shc::fdd
