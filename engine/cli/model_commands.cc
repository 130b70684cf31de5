// shc model trim | linearize | step

#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "engine/cli/cli_common.h"
#include "engine/model/canonical.h"
#include "engine/model/linearize.h"
#include "engine/model/plant.h"
#include "engine/model/trim.h"

namespace shc::cli {
namespace {

// Upper end of the model's validity: advance ratio μ < 0.15 (docs/model.md §1) ≈ 20 m/s.
constexpr double kMaxTrimSpeed = 20.0;

struct ModelOptions {
  std::string model_path;
  double speed = 0.0;
  bool json = false;
};

void AddModelOptions(CLI::App* sub, ModelOptions* o) {
  sub->add_option("--model", o->model_path, "Model file (TOML)")->default_str("campaigns/models/xcell60.toml");
  sub->add_option("--speed", o->speed, "Level-flight ground speed, north [m/s]")->default_val(0.0);
  sub->add_flag("--json", o->json, "Print one JSON object");
}

model_io::ModelFile Load(const ModelOptions& o) {
  if (!(o.speed >= 0.0 && o.speed <= kMaxTrimSpeed)) {
    throw InputError("--speed", "must be in [0, 20] m/s, the model's validity (got " + std::to_string(o.speed) + ")");
  }
  return LoadModelOrThrow(o.model_path.empty() ? DefaultModelPath() : o.model_path);
}

model::TrimResult TrimOrThrow(const model_io::ModelFile& m, double speed) {
  model::TrimResult t = model::Trim(m.params, speed);
  if (!t.converged) {
    throw std::runtime_error("trim at " + std::to_string(speed) + " m/s did not converge (max residual " +
                             std::to_string(t.residual_max) + ")");
  }
  return t;
}

nlohmann::json TrimJson(const model::HeliParameters& p, const model::TrimResult& t) {
  using namespace model;
  nlohmann::json j;
  j["delta_col_rad"] = t.controls.collective_rad;
  j["delta_lon_rad"] = t.controls.longitudinal_rad;
  j["delta_lat_rad"] = t.controls.lateral_rad;
  j["delta_tail_rad"] = t.controls.tail_pitch_rad;
  j["delta_tail_cmd_rad"] = t.controls.tail_pitch_rad - p.tail_rotor.pitch_trim_offset_rad;
  j["phi_rad"] = t.roll_rad;
  j["theta_rad"] = t.pitch_rad;
  j["a1_rad"] = t.state(kFlapA);
  j["b1_rad"] = t.state(kFlapB);
  j["u_m_s"] = t.state(kVelocity.start);
  j["v_m_s"] = t.state(kVelocity.start + 1);
  j["w_m_s"] = t.state(kVelocity.start + 2);
  j["thrust_n"] = t.outputs.thrust_n;
  j["rotor_speed_rad_s"] = t.state(kRotorSpeedState);
  j["inflow_ratio"] = t.outputs.inflow_ratio;
  j["induced_velocity_m_s"] = t.outputs.induced_velocity_m_s;
  j["main_rotor_torque_n_m"] = t.outputs.main_rotor_torque_n_m;
  j["tail_thrust_n"] = t.outputs.tail_thrust_n;
  j["engine_torque_n_m"] = t.outputs.engine_torque_n_m;
  j["throttle"] = t.outputs.throttle;
  j["governor_integral_rad"] = t.state(kGovernorIntegral);
  nlohmann::json servos;
  for (int i = 0; i < kNumActuators; ++i) servos[ActuatorName(static_cast<Actuator>(i))] = t.servos(i);
  j["servos"] = servos;
  return j;
}

nlohmann::json EigenJson(const MatrixXd& a) {
  Eigen::EigenSolver<MatrixXd> es(a, /*computeEigenvectors=*/false);
  std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + es.eigenvalues().size());
  std::sort(ev.begin(), ev.end(), [](auto x, auto y) {
    return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
  });
  nlohmann::json out = nlohmann::json::array();
  for (const auto& e : ev) out.push_back({e.real(), e.imag()});
  return out;
}

void RunTrim(const ModelOptions& o) {
  const model_io::ModelFile m = Load(o);
  const model::TrimResult t = TrimOrThrow(m, o.speed);
  nlohmann::json j;
  j["model"] = m.name;
  j["model_hash"] = model::ModelHash(m.params);
  j["speed_m_s"] = o.speed;
  j["converged"] = t.converged;
  j["residual_max"] = t.residual_max;
  j["iterations"] = t.iterations;
  j["trim"] = TrimJson(m.params, t);
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("trim of %s at %.2f m/s: converged, max residual %.2e after %d iterations\n", m.name.c_str(),
              o.speed, t.residual_max, t.iterations);
  for (const auto& [k, v] : j["trim"].items()) {
    if (v.is_number()) std::printf("  %-26s % .6f\n", k.c_str(), v.get<double>());
  }
  std::printf("  servos (normalised)        ");
  for (const auto& [k, v] : j["trim"]["servos"].items()) std::printf("%s %.4f  ", k.c_str(), v.get<double>());
  std::printf("\n");
}

void RunLinearize(const ModelOptions& o) {
  using namespace model;
  const model_io::ModelFile m = Load(o);
  const TrimResult t = TrimOrThrow(m, o.speed);
  const FullLinearModel full = LinearizeFull(m.params, t);
  const DesignModel d = ReduceToDesign(full, m.params.integration.control_period_s);
  nlohmann::json j;
  j["model"] = m.name;
  j["model_hash"] = ModelHash(m.params);
  j["speed_m_s"] = o.speed;
  nlohmann::json states = nlohmann::json::array(), full_states = nlohmann::json::array();
  for (int i = 0; i < kDesignStates; ++i) states.push_back(DesignStateName(i));
  for (int i = 0; i < kEulerStates; ++i) full_states.push_back(FullStateName(i));
  nlohmann::json inputs = nlohmann::json::array();
  for (int i = 0; i < kNumActuators; ++i) inputs.push_back(ActuatorName(static_cast<Actuator>(i)));
  j["states"] = states;
  j["full_states"] = full_states;
  j["inputs"] = inputs;
  j["outputs"] = {"px_m", "py_m", "pz_m", "psi_rad"};
  j["Ts"] = d.Ts;
  j["trim"] = TrimJson(m.params, t);
  j["A"] = MatrixToJson(d.A);
  j["B"] = MatrixToJson(d.B);
  j["Ad"] = MatrixToJson(d.Ad);
  j["Bd"] = MatrixToJson(d.Bd);
  j["C"] = MatrixToJson(d.C);
  j["A_full"] = MatrixToJson(full.A);
  j["B_full"] = MatrixToJson(full.B);
  j["eigenvalues_full"] = EigenJson(full.A);
  j["eigenvalues_design"] = EigenJson(d.A);
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("linearisation of %s at %.2f m/s (design model: %d states, %d inputs, Ts = %.3f s)\n",
              m.name.c_str(), o.speed, kDesignStates, kNumActuators, d.Ts);
  std::printf("eigenvalues of the full model (%d states):\n", kEulerStates);
  for (const auto& e : j["eigenvalues_full"]) std::printf("  % .5f %+.5fi\n", e[0].get<double>(), e[1].get<double>());
  std::printf("eigenvalues of the design model (rotor speed and governor residualised):\n");
  for (const auto& e : j["eigenvalues_design"]) std::printf("  % .5f %+.5fi\n", e[0].get<double>(), e[1].get<double>());
}

struct StepInput {
  int actuator;
  double delta;
  double time;
};

// "left:0.05@1" → servo, normalised increment, time [s].
StepInput ParseStepInput(const std::string& text) {
  const auto colon = text.find(':');
  const auto at = text.find('@');
  const std::string rule = "must be ACTUATOR:DELTA@TIME, e.g. left:0.05@1, with ACTUATOR one of left, right, "
                           "back, tail, rotor_speed (got '" + text + "')";
  if (colon == std::string::npos || at == std::string::npos || at < colon) throw InputError("--input", rule);
  StepInput s{};
  const std::optional<model::Actuator> actuator = model::ActuatorFromName(text.substr(0, colon));
  if (!actuator) throw InputError("--input", rule);
  s.actuator = static_cast<int>(*actuator);
  try {
    std::size_t used = 0;
    const std::string d = text.substr(colon + 1, at - colon - 1), t = text.substr(at + 1);
    s.delta = std::stod(d, &used);
    if (used != d.size()) throw std::invalid_argument(d);
    s.time = std::stod(t, &used);
    if (used != t.size()) throw std::invalid_argument(t);
  } catch (const std::exception&) {
    throw InputError("--input", rule);
  }
  if (!(std::abs(s.delta) <= 2.0)) throw InputError("--input", "DELTA must be in [-2, 2] normalised servo units");
  if (!(s.time >= 0.0)) throw InputError("--input", "TIME must be >= 0 s");
  return s;
}

struct StepOptions {
  ModelOptions model;
  std::vector<std::string> inputs;
  double duration = 5.0;
  std::string trace;
  bool trace_given = false;
};

void RunStep(const StepOptions& o) {
  using namespace model;
  std::vector<StepInput> steps;
  for (const std::string& s : o.inputs) steps.push_back(ParseStepInput(s));
  if (!(o.duration > 0.0 && o.duration <= 600.0)) throw InputError("--duration", "must be in (0, 600] s");
  const model_io::ModelFile m = Load(o.model);
  if (o.trace_given) CheckOutputsOrThrow({{"--trace", o.trace}}, {o.model.model_path.empty() ? DefaultModelPath() : o.model.model_path});
  const TrimResult t = TrimOrThrow(m, o.model.speed);
  Plant plant(m.params, t.state, t.servos);
  std::ostringstream csv;
  csv << "t_s";
  for (int i = 0; i < kEulerStates; ++i) csv << "," << FullStateName(i);
  for (int i = 0; i < kNumActuators; ++i) csv << ",servo_" << ActuatorName(static_cast<Actuator>(i));
  csv << "\n";
  auto row = [&]() {
    const EulerState e = ToEuler(plant.state());
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", plant.time());
    csv << buf;
    for (int i = 0; i < kEulerStates; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9g", e(i));
      csv << buf;
    }
    for (int i = 0; i < kNumActuators; ++i) {
      std::snprintf(buf, sizeof buf, ",%.9g", plant.servo_position()(i));
      csv << buf;
    }
    csv << "\n";
  };
  row();
  const int n = static_cast<int>(std::lround(o.duration / m.params.integration.control_period_s));
  for (int k = 0; k < n; ++k) {
    ServoVector command = t.servos;
    for (const StepInput& s : steps) {
      if (plant.time() + 1e-9 >= s.time) command(s.actuator) += s.delta;
    }
    plant.Step(command);
    row();
    if (!plant.finite()) break;
  }
  if (!o.trace.empty()) WriteOutput(o.trace, csv.str());
  const EulerState e = ToEuler(plant.state());
  const EulerState e0 = ToEuler(t.state);
  nlohmann::json j;
  j["model"] = m.name;
  j["duration_s"] = plant.time();
  j["finite"] = plant.finite();
  nlohmann::json fin, dev;
  for (int i = 0; i < kEulerStates; ++i) {
    fin[FullStateName(i)] = e(i);
    dev[FullStateName(i)] = e(i) - e0(i);
  }
  j["final_state"] = fin;
  j["deviation_from_trim"] = dev;
  if (o.model.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("open-loop response of %s from trim at %.2f m/s, %.2f s:\n", m.name.c_str(), o.model.speed,
              plant.time());
  for (int i = 0; i < kEulerStates; ++i) std::printf("  %-24s deviation % .6g\n", FullStateName(i), e(i) - e0(i));
  if (!o.trace.empty()) std::printf("trace written to %s\n", o.trace.c_str());
}

}  // namespace

void RegisterModelCommands(CLI::App& app) {
  CLI::App* model = app.add_subcommand("model", "Helicopter model: trim, linearisation, open-loop steps");
  model->callback([model] {
    if (model->get_subcommands().empty()) {
      throw InputError("shc model", "a subcommand is required: trim, linearize or step");
    }
  });

  auto trim_opts = std::make_shared<ModelOptions>();
  CLI::App* trim = model->add_subcommand("trim", "Trim for hover or level forward flight");
  AddModelOptions(trim, trim_opts.get());
  trim->callback([trim_opts] { RunTrim(*trim_opts); });

  auto lin_opts = std::make_shared<ModelOptions>();
  CLI::App* lin = model->add_subcommand("linearize", "Linearise about trim; the chapter's design model");
  AddModelOptions(lin, lin_opts.get());
  lin->callback([lin_opts] { RunLinearize(*lin_opts); });

  auto step_opts = std::make_shared<StepOptions>();
  CLI::App* step = model->add_subcommand("step", "Open-loop response to servo steps from trim");
  AddModelOptions(step, &step_opts->model);
  step->add_option("--input", step_opts->inputs, "Servo step ACTUATOR:DELTA@TIME (repeatable), e.g. left:0.05@1");
  step->add_option("--duration", step_opts->duration, "Simulated time [s]")->default_val(5.0);
  step->add_option("--trace", step_opts->trace, "Write the time series to this CSV file")
      ->each([step_opts](const std::string&) { step_opts->trace_given = true; });
  step->callback([step_opts] { RunStep(*step_opts); });
}

}  // namespace shc::cli
