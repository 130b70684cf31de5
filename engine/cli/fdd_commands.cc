// shc lnn train | shc fdd calibrate
//
// `lnn train` takes the LNN training spec (campaigns/lnn/NAME.toml, engine/fdd_io/lnn_training_spec.h),
// flies its training and validation flights and writes the weights file. `fdd calibrate` takes
// either that spec (fault-free hover flights: its model, seed and [calibration] table) or a
// campaign spec (engine/campaign/spec.h; recognised by its [campaign] table: fault-free flights of
// the campaign's own scene, controller, noise and [fdd] options), and prints γ for the WSSR
// detector from the flights' persistent WSSR maxima (docs/fdd.md §3, §9).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "analysis/stats/intervals.h"
#include "analysis/stats/quantiles.h"
#include "engine/campaign/spec.h"
#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"
#include "engine/common/random.h"
#include "engine/common/version.h"
#include "engine/fdd/detector.h"
#include "engine/fdd/fdd_flight.h"
#include "engine/fdd/hover_lqr.h"
#include "engine/fdd/lnn_training.h"
#include "engine/fdd_io/lnn_training_spec.h"
#include "engine/fdd_io/lnn_weights_file.h"
#include "engine/io/toml_reader.h"
#include "engine/model/canonical.h"
#include "engine/model/state.h"
#include "engine/shc/flight.h"

namespace shc::cli {
namespace {

// One-sided confidence of the bound on the achieved false-alarm probability.
constexpr double kBoundConfidence = 0.95;

fdd_io::LnnTrainingSpec LoadSpecOrThrow(const std::string& path) {
  Result<fdd_io::LnnTrainingSpec> r = fdd_io::LoadLnnTrainingSpec(path);
  if (!r.ok()) throw InputError(r.errors());
  return std::move(r).value();
}

// Model of the spec, trimmed, with the hover LQR: the setup of every FDD flight.
fdd::FddFlightSetup SetupOrThrow(const fdd_io::LnnTrainingSpec& spec, model_io::ModelFile* model) {
  *model = LoadModelOrThrow(spec.model_path);
  const fdd::HoverLqrResult lqr = fdd::SolveHoverLqr(model->params);
  if (!lqr.ok) throw InputError(std::vector<Diagnostic>{{spec.model_path, 0, 0, "", lqr.message}});
  return fdd::MakeFddFlightSetup(model->params, lqr.gain);
}

const char* Name(int actuator) { return model::ActuatorName(static_cast<model::Actuator>(actuator)); }

struct TrainOptions {
  std::string spec;
  std::string output;
  bool json = false;
};

void RunTrain(const TrainOptions& o) {
  const fdd_io::LnnTrainingSpec spec = LoadSpecOrThrow(o.spec);
  CheckOutputsOrThrow({{"-o", o.output}}, {o.spec, spec.model_path});
  model_io::ModelFile model;
  const fdd::FddFlightSetup setup = SetupOrThrow(spec, &model);
  const fdd::LnnTrainingResult trained = fdd::TrainLnn(setup, spec.options);

  fdd_io::LnnWeightsFile file;
  file.model_hash = model::ModelHash(model.params);
  file.training_spec_hash = fdd_io::TrainingSpecHash(spec.options);
  file.seed = spec.options.seed;
  file.engine_version = kEngineVersion;
  file.flights = trained.flights;
  file.lost_flights = trained.lost_flights;
  file.weights = trained.weights;
  file.report = trained.report;
  for (int i = 0; i < fdd::kFailable; ++i) {
    const fdd::LinearNeuron& n = trained.weights.neuron[i];
    const bool finite = n.W.allFinite() && std::isfinite(n.b) && std::isfinite(trained.report[i].train_rmse) &&
                        std::isfinite(trained.report[i].validation_rmse);
    if (!finite || trained.report[i].train_samples <= fdd::kLnnInputs) {
      throw std::runtime_error(std::string("training of the ") + Name(i) +
                               " neuron gave no usable fit (non-finite weights or too few samples); nothing written");
    }
  }
  WriteOutput(o.output, fdd_io::LnnWeightsToJson(file));

  nlohmann::json j;
  j["output"] = o.output;
  j["weights_hash"] = fdd_io::LnnWeightsHash(file);
  j["model_hash"] = file.model_hash;
  j["training_spec_hash"] = file.training_spec_hash;
  j["seed"] = file.seed;
  j["flights"] = file.flights;
  j["lost_flights"] = file.lost_flights;
  for (int i = 0; i < fdd::kFailable; ++i) {
    const fdd::LnnActuatorReport& r = trained.report[i];
    j["actuators"][Name(i)] = {{"train_rmse", r.train_rmse},       {"validation_rmse", r.validation_rmse},
                               {"train_samples", r.train_samples}, {"validation_samples", r.validation_samples},
                               {"converged", r.converged}};
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("LNN trained on %s (model %s, seed %llu): %d flights (%d lost), spec hash %s\n", model.name.c_str(),
              file.model_hash.c_str(), static_cast<unsigned long long>(file.seed), file.flights, file.lost_flights,
              file.training_spec_hash.c_str());
  std::printf("  %-6s %12s %16s %14s %18s %s\n", "servo", "train RMSE", "validation RMSE", "train samples",
              "validation samples", "converged");
  for (int i = 0; i < fdd::kFailable; ++i) {
    const fdd::LnnActuatorReport& r = trained.report[i];
    std::printf("  %-6s %12.3e %16.3e %14d %18d %s\n", Name(i), r.train_rmse, r.validation_rmse, r.train_samples,
                r.validation_samples, r.converged ? "yes" : "no");
  }
  std::printf("weights written to %s (hash %s)\n", o.output.c_str(), j["weights_hash"].get<std::string>().c_str());
}

struct CalibrateOptions {
  std::string spec;
  // Each applies when given (its has_ flag); otherwise the spec's value (training spec: its
  // [calibration] table; campaign spec: kCampaignCalibrationFlights and the campaign's
  // duration_s). A flag, not a sentinel value: `--margin nan` or `--flights -1` is refused, not
  // read as "not given".
  int flights = -1;
  double false_alarm = std::nan("");
  double margin = std::nan("");
  double duration_s = std::nan("");
  bool has_flights = false, has_false_alarm = false, has_margin = false, has_duration = false;
  std::string weights;
  bool json = false;
};

// Campaign-spec calibration flights by default: as many as the training spec's [calibration]
// default (0 of 50 above γ bounds the false-alarm probability by 0.058); 50 flights of the
// paper-7-2 scene (180 s, lmi) take about 20 s here.
constexpr int kCampaignCalibrationFlights = 50;

nlohmann::json Distribution(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return {{"min", values.front()},
          {"median", *stats::QuantileType7(values, 0.5)},
          {"p95", *stats::QuantileType7(values, 0.95)},
          {"max", values.back()}};
}

// The settings with the command-line overrides applied, validated (exit 2 naming the option).
fdd_io::CalibrationSettings SettingsOrThrow(const CalibrateOptions& o, fdd_io::CalibrationSettings c) {
  if (o.has_flights) c.flights = o.flights;
  if (o.has_false_alarm) c.false_alarm = o.false_alarm;
  if (o.has_margin) c.margin = o.margin;
  if (o.has_duration) c.duration_s = o.duration_s;
  std::vector<Diagnostic> bad;
  if (!(c.flights >= 1 && c.flights <= 100000)) bad.push_back({"", 0, 0, "--flights", "must be in [1, 100000]"});
  if (!(c.false_alarm > 0.0 && c.false_alarm < 1.0)) bad.push_back({"", 0, 0, "--false-alarm", "must be in (0, 1)"});
  if (!(c.margin >= 1.0 && c.margin <= 1e6)) bad.push_back({"", 0, 0, "--margin", "must be in [1, 1e6]"});
  if (!(c.duration_s > 0.0 && c.duration_s <= 3600.0)) bad.push_back({"", 0, 0, "--duration", "must be in (0, 3600] s"});
  if (!bad.empty()) throw InputError(bad);
  return c;
}

// Per calibration flight, the detector's maxima; a diverged filter's NaN counts as an
// exceedance (detector.h): +∞.
struct CalibrationFlights {
  std::vector<double> persistent;
  std::vector<double> raw;
  int not_completed = 0;
  void Add(double max_persistent_wssr, double max_wssr) {
    persistent.push_back(std::isnan(max_persistent_wssr) ? INFINITY : max_persistent_wssr);
    raw.push_back(std::isnan(max_wssr) ? INFINITY : max_wssr);
  }
};

// γ from the persistent maxima, the in-sample count above it and its Clopper–Pearson bound,
// into `j`; then the report (JSON, or text after print_header()).
void Report(const CalibrationFlights& flights, const fdd_io::CalibrationSettings& c,
            const std::function<void()>& print_header, bool json, nlohmann::json* j) {
  const double gamma = fdd::CalibrateThreshold(flights.persistent, c.false_alarm, c.margin);
  const std::vector<double>& persistent = flights.persistent;
  const auto above = static_cast<std::uint64_t>(
      std::count_if(persistent.begin(), persistent.end(), [gamma](double m) { return m > gamma; }));
  const stats::Proportion achieved = stats::MakeProportion(above, static_cast<std::uint64_t>(c.flights));
  const double upper = *stats::UpperBound(achieved, stats::IntervalMethod::kClopperPearson, kBoundConfidence);
  (*j)["flights"] = c.flights;
  (*j)["duration_s"] = c.duration_s;
  (*j)["flights_not_completed"] = flights.not_completed;
  (*j)["target_false_alarm"] = c.false_alarm;
  (*j)["margin"] = c.margin;
  (*j)["persistent_wssr_max"] = Distribution(flights.persistent);
  (*j)["wssr_max"] = Distribution(flights.raw);
  (*j)["gamma"] = gamma;
  (*j)["flights_above_gamma"] = above;
  (*j)["false_alarm_estimate"] = static_cast<double>(above) / c.flights;
  (*j)["false_alarm_upper_95"] = upper;
  (*j)["bound"] = "one-sided Clopper-Pearson 95 %";
  if (json) {
    std::printf("%s\n", j->dump(2).c_str());
    return;
  }
  print_header();
  if (flights.not_completed > 0) std::printf("  warning: %d flights did not complete\n", flights.not_completed);
  for (const char* key : {"persistent_wssr_max", "wssr_max"}) {
    const nlohmann::json& d = (*j)[key];
    std::printf("  %-20s min %8.2f  median %8.2f  p95 %8.2f  max %8.2f\n",
                std::string(key) == "wssr_max" ? "raw WSSR maxima" : "persistent maxima", d["min"].get<double>(),
                d["median"].get<double>(), d["p95"].get<double>(), d["max"].get<double>());
  }
  std::printf("gamma = %.4g  (target false-alarm probability %.3g per flight, margin %.3g)\n", gamma, c.false_alarm,
              c.margin);
  std::printf("achieved on these flights: %llu of %d above gamma; false-alarm probability <= %.4f "
              "(Clopper-Pearson one-sided 95 %% upper bound)\n",
              static_cast<unsigned long long>(above), c.flights, upper);
}

// Training spec: fault-free hover flights under the hover LQR (fdd_flight.h).
void CalibrateOnHover(const CalibrateOptions& o) {
  const fdd_io::LnnTrainingSpec spec = LoadSpecOrThrow(o.spec);
  const fdd_io::CalibrationSettings c = SettingsOrThrow(o, spec.calibration);

  model_io::ModelFile model;
  const fdd::FddFlightSetup setup = SetupOrThrow(spec, &model);
  fdd::LnnWeights weights;  // WSSR does not depend on the weights; the bank runs with them
  std::string weights_hash;
  if (!o.weights.empty()) {
    Result<fdd_io::LnnWeightsFile> w = fdd_io::LoadLnnWeightsFile(o.weights, model::ModelHash(model.params));
    if (!w.ok()) throw InputError(w.errors());
    weights = w.value().weights;
    weights_hash = fdd_io::LnnWeightsHash(w.value());
  }

  // Calibration flights draw their noise from a seed derived from the spec seed with its own
  // stream name, so they never share streams with the training flights of the same spec.
  const std::uint64_t seed = RandomStream(spec.options.seed, 0, StreamId("fdd-calibrate")).Bits();
  const fdd::DiagnoserOptions fdd_options = fdd::DefaultDiagnoserOptions(model.params);
  CalibrationFlights flights;
  for (int i = 0; i < c.flights; ++i) {
    fdd::FddFlightSpec flight;
    flight.seed = seed;
    flight.index = static_cast<std::uint64_t>(i);
    flight.duration_s = c.duration_s;
    flight.fdd = fdd_options;
    const fdd::FddFlightResult r = fdd::FlyFddFlight(setup, flight, weights);
    if (r.outcome != fdd::FddFlightOutcome::kCompleted) ++flights.not_completed;
    flights.Add(r.max_persistent_wssr, r.max_wssr);
  }

  nlohmann::json j;
  j["spec"] = o.spec;
  j["model"] = model.name;
  j["model_hash"] = model::ModelHash(model.params);
  if (!weights_hash.empty()) j["weights_hash"] = weights_hash;
  j["seed"] = spec.options.seed;
  j["persistence"] = fdd_options.detector.persistence;
  auto header = [&] {
    std::printf("WSSR calibration on %s (model %s): %d fault-free flights of %.1f s, persistence %d\n",
                model.name.c_str(), j["model_hash"].get<std::string>().c_str(), c.flights, c.duration_s,
                fdd_options.detector.persistence);
  };
  Report(flights, c, header, o.json, &j);
}

// Campaign spec: fault-free flights of the campaign's own scene (shc::Fly with its model, LNN
// weights, controller mode, noise and [fdd] options). Flight k takes the scene, noise scale and
// initial offset of campaign flight k mod F (F = [campaign] flights), without its fault, with
// the seed RandomStream(campaign seed, 0, StreamId("fdd-calibrate")).Bits() and flight index k:
// never the noise of a campaign flight. Detection is switched off (γ = DBL_MAX): up to the
// first detection a flight does not depend on γ, so each flight's persistent maximum says
// exactly whether it would false-alarm at any γ — and no flight switches to the post-detection
// filter or reconfigures, so every arm flies the fault-free controller (flown as no_ftc).
void CalibrateOnCampaign(const CalibrateOptions& o) {
  if (!o.weights.empty()) {
    throw InputError("--weights", "applies to an LNN training spec only; a campaign spec names its weights in "
                                  "[campaign] lnn_weights (" + o.spec + ")");
  }
  const campaign::Campaign spec = LoadOrThrow(o.spec);
  fdd_io::CalibrationSettings defaults;
  defaults.flights = kCampaignCalibrationFlights;
  defaults.duration_s = spec.spec.duration_s;
  const fdd_io::CalibrationSettings c = SettingsOrThrow(o, defaults);

  const FlightContext context = ContextOrThrow(spec);
  const campaign::Design design = campaign::MakeDesign(spec.spec);
  const std::uint64_t seed = RandomStream(spec.spec.seed, 0, StreamId("fdd-calibrate")).Bits();
  CalibrationFlights flights;
  std::map<std::string, int> outcomes;
  for (int k = 0; k < c.flights; ++k) {
    FlightSpec flight = campaign::FlightSpecFor(spec.spec, design, k % spec.spec.flights);
    flight.fault = model::ActuatorFault{};
    flight.seed = seed;
    flight.flight_index = k;
    flight.duration_s = c.duration_s;
    flight.trace_every = 0;
    flight.fdd.detector.threshold = std::numeric_limits<double>::max();
    WssrMaxima maxima;
    const FlightResult r = Fly(context, flight, Arm::kNoFtc, &maxima);
    const FlightOutcome outcome = r.record.outcome;
    if (outcome == FlightOutcome::kError || outcome == FlightOutcome::kInfeasibleSynthesis) {
      throw std::runtime_error("fault-free calibration flight " + std::to_string(k) + " of " + o.spec + " ended as " +
                               FlightOutcomeName(outcome) + ": " + r.record.message);
    }
    if (outcome != FlightOutcome::kReachedGoal && outcome != FlightOutcome::kTimeout) ++flights.not_completed;
    ++outcomes[FlightOutcomeName(outcome)];
    flights.Add(maxima.persistent, maxima.raw);
  }

  const double spec_gamma = spec.spec.fdd_options.detector.threshold;
  const auto above_spec = std::count_if(flights.persistent.begin(), flights.persistent.end(),
                                        [spec_gamma](double m) { return m > spec_gamma; });
  const int persistence = spec.spec.fdd_options.detector.persistence;
  nlohmann::json j;
  j["spec"] = o.spec;
  j["spec_kind"] = "campaign";
  j["campaign"] = spec.spec.name;
  j["model"] = spec.model_name;
  j["model_hash"] = spec.model_hash;
  j["lnn_hash"] = spec.lnn_hash;
  j["controller_mode"] = campaign::ToString(spec.spec.controller_mode);
  j["seed"] = spec.spec.seed;
  j["persistence"] = persistence;
  j["outcomes"] = outcomes;
  j["spec_threshold"] = spec_gamma;
  j["flights_above_spec_threshold"] = above_spec;
  auto header = [&] {
    std::printf("WSSR calibration on campaign %s (model %s %s, controller %s): %d fault-free flights of the "
                "scene, %.1f s each, persistence %d\n",
                spec.spec.name.c_str(), spec.model_name.c_str(), spec.model_hash.c_str(),
                campaign::ToString(spec.spec.controller_mode), c.flights, c.duration_s, persistence);
    std::printf("  spec threshold %.4g: %lld of %d flights above it (false detections)\n", spec_gamma,
                static_cast<long long>(above_spec), c.flights);
  };
  Report(flights, c, header, o.json, &j);
}

// A campaign spec has a [campaign] table. Anything else, a file that does not parse included,
// goes to the training-spec reader, whose diagnostics name the file.
bool IsCampaignSpec(const std::string& path) {
  const Result<toml::table> table = io::ParseTomlFile(path);
  return table.ok() && table.value().contains("campaign");
}

void RunCalibrate(const CalibrateOptions& o) {
  if (IsCampaignSpec(o.spec)) {
    CalibrateOnCampaign(o);
  } else {
    CalibrateOnHover(o);
  }
}

}  // namespace

void RegisterFddCommands(CLI::App& app) {
  CLI::App* lnn = app.add_subcommand("lnn", "Linear neurons of the FDD identification");
  lnn->callback([lnn] {
    if (lnn->get_subcommands().empty()) throw InputError("shc lnn", "a subcommand is required: train");
  });
  auto train_opts = std::make_shared<TrainOptions>();
  CLI::App* train = lnn->add_subcommand("train", "Fly the training flights of a spec and fit W, b per actuator (Ceres)");
  train->add_option("spec", train_opts->spec, "LNN training spec (TOML), e.g. campaigns/lnn/xcell60.toml")->required();
  train->add_option("-o,--output", train_opts->output, "Weights file to write (JSON, atomically)")->required();
  train->add_flag("--json", train_opts->json, "Print one JSON object");
  train->callback([train_opts] { RunTrain(*train_opts); });

  CLI::App* fdd = app.add_subcommand("fdd", "Fault detection and diagnosis");
  fdd->callback([fdd] {
    if (fdd->get_subcommands().empty()) throw InputError("shc fdd", "a subcommand is required: calibrate");
  });
  auto cal_opts = std::make_shared<CalibrateOptions>();
  CLI::App* cal = fdd->add_subcommand(
      "calibrate", "WSSR threshold gamma from fault-free flights: hover flights of an LNN training spec, or flights "
                   "of a campaign spec's own scene (a file with a [campaign] table: fault removed, detection off, noise "
                   "from a calibration stream; set its [fdd] threshold to gamma)");
  cal->add_option("spec", cal_opts->spec,
                  "LNN training spec (model, seed, [calibration]) or campaign spec (model, LNN weights, controller, "
                  "scene, duration, noise, [fdd]; its fault is removed)")
      ->required();
  cal->add_option("--flights", cal_opts->flights,
                  "Fault-free flights (default: training spec: its [calibration] flights, 50; campaign spec: " +
                      std::to_string(kCampaignCalibrationFlights) + ")")
      ->each([cal_opts](const std::string&) { cal_opts->has_flights = true; });
  cal->add_option("--false-alarm", cal_opts->false_alarm,
                  "Target false-detection probability per flight (default: [calibration] or 0.01)")
      ->each([cal_opts](const std::string&) { cal_opts->has_false_alarm = true; });
  cal->add_option("--margin", cal_opts->margin, "gamma = margin x empirical quantile, >= 1 (default: [calibration] or 1.25)")
      ->each([cal_opts](const std::string&) { cal_opts->has_margin = true; });
  cal->add_option("--duration", cal_opts->duration_s,
                  "Flight length [s] (default: training spec: [calibration] duration_s, 60; campaign spec: its duration_s)")
      ->each([cal_opts](const std::string&) { cal_opts->has_duration = true; });
  cal->add_option("--weights", cal_opts->weights,
                  "Training spec only: LNN weights file for the isolation bank (must match the model)");
  cal->add_flag("--json", cal_opts->json, "Print one JSON object");
  cal->callback([cal_opts] { RunCalibrate(*cal_opts); });
}

}  // namespace shc::cli
