#include "engine/shc/diagnosis.h"

#include <algorithm>
#include <cmath>

#include "engine/common/check.h"
#include "engine/fdd/diagnoser.h"
#include "engine/fdd/joint_diagnoser.h"
#include "engine/shc/flight.h"

namespace shc {
namespace {

double Param(const ComponentParams& params, const char* key, double fallback) {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

// The chapter's FDD (fdd/diagnoser.h), the base of ekf_lnn, oracle and none.
class ChapterFdd : public Diagnosis {
 public:
  explicit ChapterFdd(const DiagnosisSetup& setup)
      : diagnoser_(*setup.context.fdd_model, setup.context.lnn, setup.spec.fdd) {
    diagnoser_.Reset(setup.start);
  }

  DiagnosisStep Step(const DiagnosisInput& in) override {
    const fdd::DiagnoserStep fdd_step = diagnoser_.Step(in.t, in.command, in.measurement);
    DiagnosisStep out;
    out.estimate = diagnoser_.ekf().state();
    out.statistic = fdd_step.detection.wssr;
    out.isolation_residual = fdd_step.isolation.mean_residual;
    out.isolated = diagnoser_.bank().isolated();
    out.lambda_hat = diagnoser_.ahc().valid ? diagnoser_.ahc().effectiveness : 1.0;
    if (out.isolated >= 0 && std::isnan(t_isolate_)) t_isolate_ = in.t;
    out.condition = Condition(in, out);
    return out;
  }

  DiagnosisSummary Summary() const override {
    DiagnosisSummary s;
    const fdd::WssrDetector& detector = diagnoser_.detector();
    s.detected = detector.detected();
    s.t_alarm = detector.alarm_time();
    s.t_detect = detector.detect_time();
    s.max_statistic = detector.max_wssr();
    s.max_persistent_statistic = detector.max_persistent_wssr();
    s.isolated = diagnoser_.bank().isolated();
    if (diagnoser_.ahc().valid) {
      s.lambda_hat = diagnoser_.ahc().effectiveness;
      if (diagnoser_.ahc().bias_identified) s.bias_hat = diagnoser_.ahc().bias;
    }
    return s;
  }

 protected:
  virtual std::optional<FaultCondition> Condition(const DiagnosisInput& in, const DiagnosisStep& step) const = 0;
  const fdd::FaultDiagnoser& diagnoser() const { return diagnoser_; }
  double t_isolate() const { return t_isolate_; }  // first isolation (NaN before)

 private:
  fdd::FaultDiagnoser diagnoser_;
  double t_isolate_ = kAbsent;
};

// ekf_lnn: isolated, λ̂ valid, identification_delay_s after the first isolation.
class EkfLnn final : public ChapterFdd {
 public:
  EkfLnn(const DiagnosisSetup& setup, double identification_delay_s)
      : ChapterFdd(setup), delay_s_(identification_delay_s) {}

 private:
  std::optional<FaultCondition> Condition(const DiagnosisInput& in, const DiagnosisStep& step) const override {
    const fdd::AhcEstimate& ahc = diagnoser().ahc();
    if (step.isolated < 0 || !ahc.valid || !(in.t >= t_isolate() + delay_s_)) return std::nullopt;
    FaultCondition c;
    c.actuator = step.isolated;
    c.effectiveness = ahc.effectiveness;
    if (ahc.bias_identified) c.bias = std::clamp(ahc.bias, -1.0, 1.0);
    return c;
  }
  double delay_s_;
};

// oracle: the true condition from onset + delay_s.
class Oracle final : public ChapterFdd {
 public:
  Oracle(const DiagnosisSetup& setup, double delay_s) : ChapterFdd(setup), delay_s_(delay_s) {}

 private:
  std::optional<FaultCondition> Condition(const DiagnosisInput& in, const DiagnosisStep&) const override {
    const model::ActuatorFault& fault = in.fault;
    if (!fault.active() || !(in.t >= fault.onset_s + delay_s_)) return std::nullopt;
    FaultCondition c;
    c.actuator = fault.actuator;
    c.known = true;
    const bool held = fault.kind == model::FaultKind::kStuck || fault.kind == model::FaultKind::kHardOver;
    c.effectiveness = held ? 0.0 : fault.effectiveness;
    if (fault.kind == model::FaultKind::kHardOver) {
      c.bias = fault.hard_over_position;
    } else if (fault.kind == model::FaultKind::kStuck) {
      c.bias = in.servo_position(fault.actuator);
    } else {
      c.bias = fault.bias;
    }
    return c;
  }
  double delay_s_;
};

// none: the chapter's EKF as the state estimator; nothing diagnosed, nothing recorded.
class NoDiagnosis final : public ChapterFdd {
 public:
  explicit NoDiagnosis(const DiagnosisSetup& setup) : ChapterFdd(setup) {}
  DiagnosisStep Step(const DiagnosisInput& in) override {
    DiagnosisStep out;
    out.estimate = ChapterFdd::Step(in).estimate;
    return out;
  }
  DiagnosisSummary Summary() const override { return {}; }

 private:
  std::optional<FaultCondition> Condition(const DiagnosisInput&, const DiagnosisStep&) const override {
    return std::nullopt;
  }
};

// joint_ekf: the joint state–health EKF and the band rule; λ̂ read off the filter.
class JointEkf final : public Diagnosis {
 public:
  JointEkf(const DiagnosisSetup& setup, double identification_delay_s)
      : diagnoser_(*setup.context.fdd_model, fdd::DefaultJointDiagnoserOptions(setup.context.params)),
        delay_s_(identification_delay_s) {
    diagnoser_.Reset(setup.start);
  }

  DiagnosisStep Step(const DiagnosisInput& in) override {
    const fdd::JointDiagnoserStep step = diagnoser_.Step(in.t, in.command, in.measurement);
    DiagnosisStep out;
    out.estimate = diagnoser_.filter().model_state();
    out.isolated = step.band.isolated;
    out.lambda_hat = step.isolated_effectiveness;
    for (int i = 0; i < 4; ++i) out.isolation_residual[static_cast<std::size_t>(i)] = step.band.deviation(i);
    if (out.isolated >= 0 && in.t >= diagnoser_.band().detect_time() + delay_s_) {
      FaultCondition c;
      c.actuator = out.isolated;
      c.effectiveness = std::clamp(step.isolated_effectiveness, 0.0, 1.0);
      out.condition = c;
    }
    return out;
  }

  DiagnosisSummary Summary() const override {
    DiagnosisSummary s;
    const fdd::HealthBandDetector& band = diagnoser_.band();
    s.detected = band.detected();
    s.t_alarm = band.alarm_time();
    s.t_detect = band.detect_time();
    s.isolated = band.isolated();
    s.max_persistent_statistic = band.max_persistent_deviation();
    if (s.isolated >= 0) s.lambda_hat = diagnoser_.filter().effectiveness()(s.isolated);
    return s;
  }

 private:
  fdd::JointDiagnoser diagnoser_;
  double delay_s_;
};

}  // namespace

std::unique_ptr<Diagnosis> MakeEkfLnnDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup) {
  return std::make_unique<EkfLnn>(setup, Param(params, "identification_delay_s", setup.spec.identification_delay_s));
}

std::unique_ptr<Diagnosis> MakeJointEkfDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup) {
  return std::make_unique<JointEkf>(setup, Param(params, "identification_delay_s", setup.spec.identification_delay_s));
}

std::unique_ptr<Diagnosis> MakeOracleDiagnosis(const ComponentParams& params, const DiagnosisSetup& setup) {
  return std::make_unique<Oracle>(setup, Param(params, "delay_s", 0.0));
}

std::unique_ptr<Diagnosis> MakeNoDiagnosis(const ComponentParams&, const DiagnosisSetup& setup) {
  return std::make_unique<NoDiagnosis>(setup);
}

}  // namespace shc
