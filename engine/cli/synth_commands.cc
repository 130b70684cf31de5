// shc synth: the anti-windup design (Theorem 2, or Theorem 3 with --clearance) of the
// fault-free or post-fault hover model, through the controller library (so the design is the
// one a campaign would use: λ̂, bias and clearance rounded down to the library grid).
//
// The model comes from a campaign spec (`shc synth SPEC`) or a model file (`--model`). With a
// spec, `--db FILE` keeps the designs in that campaign's results database (created with its
// campaign row if absent): `shc campaign run SPEC --db FILE --resume` then flies with them.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"
#include "engine/control/controller_library.h"
#include "engine/model/state.h"
#include "engine/planning/ellipsoid.h"

namespace shc::cli {
namespace {

struct SynthOptions {
  std::string spec;
  std::string db;
  bool db_given = false;
  std::string model_path;
  std::string fault;
  double bias = 0.0;
  double clearance = std::numeric_limits<double>::infinity();
  bool json = false;
  bool library = false;
  double lambda_min = 0.5;
};

// "left:0.6" → actuator 0, λ 0.6.
control::DesignRequest ParseFault(const SynthOptions& o) {
  control::DesignRequest r;
  if (!(std::abs(o.bias) <= 1.0)) throw InputError("--bias", "must be in [-1, 1] normalised servo units");
  if (!(o.clearance > 0.0)) throw InputError("--clearance", "must be > 0 m");
  r.clearance_m = o.clearance;
  if (o.fault.empty()) return r;
  const std::string rule = "must be ACTUATOR:LAMBDA with ACTUATOR one of left, right, back, tail and LAMBDA in "
                           "[0, 1], e.g. left:0.6 (got '" + o.fault + "')";
  const auto colon = o.fault.find(':');
  if (colon == std::string::npos) throw InputError("--fault", rule);
  const std::optional<model::Actuator> actuator = model::ActuatorFromName(o.fault.substr(0, colon));
  if (!actuator || static_cast<int>(*actuator) >= model::kNumFailableActuators) throw InputError("--fault", rule);
  r.actuator = static_cast<int>(*actuator);
  try {
    std::size_t used = 0;
    const std::string value = o.fault.substr(colon + 1);
    r.effectiveness = std::stod(value, &used);
    if (used != value.size()) throw std::invalid_argument(value);
  } catch (const std::exception&) {
    throw InputError("--fault", rule);
  }
  if (!(r.effectiveness >= 0.0 && r.effectiveness <= 1.0)) throw InputError("--fault", rule);
  r.bias = o.bias;
  return r;
}

nlohmann::json VectorJson(const VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

nlohmann::json EntryJson(const control::LibraryEntry& e, const control::DesignRequest& requested) {
  const control::AntiWindupResult& r = e.result;
  nlohmann::json j;
  j["key"] = e.key;
  auto request_json = [](const control::DesignRequest& q) {
    return nlohmann::json{{"actuator", q.actuator < 0 ? "none" : model::ActuatorName(static_cast<model::Actuator>(q.actuator))},
                          {"effectiveness", q.effectiveness},
                          {"bias", q.bias},
                          {"clearance_m", std::isfinite(q.clearance_m) ? nlohmann::json(q.clearance_m) : nlohmann::json()}};
  };
  j["requested"] = request_json(requested);
  j["bucket"] = request_json(e.bucket);
  j["theorem"] = e.obstacle_active ? 3 : 2;
  j["obstacle_active"] = e.obstacle_active;
  j["saturation_levels"] = VectorJson(e.saturation_levels);
  j["outcome"] = control::ToString(r.outcome);
  j["message"] = r.message;
  j["Ad_ext"] = MatrixToJson(e.system.A);
  j["Bd_ext"] = MatrixToJson(e.system.B);
  j["K"] = MatrixToJson(r.K);
  j["G"] = MatrixToJson(r.G);
  j["Ec"] = MatrixToJson(r.Ec);
  j["P"] = MatrixToJson(r.P);
  j["Qr"] = MatrixToJson(r.Qr);
  j["objective"] = r.objective;
  j["eta"] = r.eta;
  j["lambda"] = r.lambda;
  j["sdp_status"] = control::ToString(r.sdp_status);
  j["solver_code"] = r.solver_code;
  j["solver_converged"] = r.solver_converged;
  nlohmann::json margins;
  for (std::size_t b = 0; b < r.certificate.block_names.size(); ++b) margins[r.certificate.block_names[b]] = r.certificate.block_margins[b];
  j["certificate"] = {{"block_margins", margins},
                      {"spectral_radius", r.certificate.spectral_radius},
                      {"max_inclusion", r.certificate.max_inclusion},
                      {"max_reference_excess", r.certificate.max_reference_excess},
                      {"sampled_points", r.certificate.sampled.num_samples},
                      {"sampled_violations", r.certificate.sampled.num_violations},
                      {"sampled_max_next_value", r.certificate.sampled.max_next_value},
                      {"sampled_max_decrease_excess", r.certificate.sampled.max_decrease_excess},
                      {"saturating_share", r.certificate.sampled.saturating_share}};
  j["lqr_K"] = MatrixToJson(r.lqr_K);
  j["synthesis_ms"] = e.synthesis_ms;
  if (e.ok()) {
    j["invariant_set_position_semi_axes_m"] = VectorJson(planning::Ellipsoid{Vector3d::Zero(), planning::ProjectedShape(r.P)}.SemiAxes());
    j["reachable_set_position_semi_axes_m"] = VectorJson(planning::Ellipsoid{Vector3d::Zero(), planning::SlicedShape(r.Qr)}.SemiAxes());
  }
  return j;
}

void PrintSummary(const control::LibraryEntry& e) {
  const control::AntiWindupResult& r = e.result;
  std::printf("%s\n  outcome %s (Theorem %d), CSDP code %d (%s), %.0f ms%s\n", e.key.c_str(), control::ToString(r.outcome),
              e.obstacle_active ? 3 : 2, r.solver_code, control::ToString(r.sdp_status), e.synthesis_ms,
              e.loaded_from_store ? " (when solved; loaded from the database)" : "");
  if (!e.ok()) {
    std::printf("  %s\n", r.message.c_str());
    return;
  }
  const Vector3d s = planning::Ellipsoid{Vector3d::Zero(), planning::ProjectedShape(r.P)}.SemiAxes();
  const Vector3d sr = planning::Ellipsoid{Vector3d::Zero(), planning::SlicedShape(r.Qr)}.SemiAxes();
  std::printf("  eta %.6g  lambda %.6g  rho(A+BK) %.6f  max inclusion %.4f  saturating share %.4f\n", r.eta, r.lambda,
              r.certificate.spectral_radius, r.certificate.max_inclusion, r.certificate.sampled.saturating_share);
  std::printf("  invariant set S on positions: semi-axes %.3f %.3f %.3f m\n", s(0), s(1), s(2));
  std::printf("  reachable set Sr (psi = 0):   semi-axes %.3f %.3f %.3f m\n", sr(0), sr(1), sr(2));
}

// The results database `db` of campaign `c` (created with its campaign row if absent) as the
// library's store; a database of another campaign is refused.
std::unique_ptr<campaign::SqliteControllerStore> CampaignStoreOrThrow(const campaign::Campaign& c,
                                                                      const std::string& spec,
                                                                      const std::string& db) {
  const campaign::CampaignInfo info = InfoOf(c);
  std::error_code ec;
  if (std::filesystem::exists(db, ec)) {
    OpenSameCampaignOrThrow(db, info, spec);
  } else {
    Result<std::unique_ptr<campaign::SqliteStore>> created = campaign::SqliteStore::Create(db, info);
    if (!created.ok()) throw InputError(created.errors());
  }
  return SynthesisStoreOrThrow(db, false);
}

void RunSynth(const SynthOptions& o) {
  const control::DesignRequest request = ParseFault(o);
  if (!(o.lambda_min >= 0.0 && o.lambda_min <= 1.0)) throw InputError("--lambda-min", "must be in [0, 1]");
  if (!o.spec.empty() && !o.model_path.empty()) {
    throw InputError("--model", "give a campaign spec or --model, not both (the spec names its model)");
  }
  if ((o.db_given || !o.db.empty()) && o.spec.empty()) {
    throw InputError("--db", "needs a campaign spec: the database is that campaign's results database");
  }
  std::optional<campaign::Campaign> c;
  model::HeliParameters params;
  std::string model_name;
  if (!o.spec.empty()) {
    c = LoadOrThrow(o.spec);
    params = c->params;
    model_name = c->model_name;
  } else {
    const model_io::ModelFile m = LoadModelOrThrow(o.model_path.empty() ? DefaultModelPath() : o.model_path);
    params = m.params;
    model_name = m.name;
  }
  control::HelicopterDesignBasis basis = control::MakeHoverDesignBasis(params);
  if (!basis.trim_converged) throw std::runtime_error("hover trim of model '" + model_name + "' did not converge");
  // One writer per database, held while the designs are solved and stored.
  std::shared_ptr<io::WriterLock> lock;
  std::unique_ptr<campaign::SqliteControllerStore> store;
  if (o.db_given) {
    CheckOutputsOrThrow({{"--db", o.db}}, InputsOf(*c));
    lock = LockDatabaseOrThrow(o.db);
    store = CampaignStoreOrThrow(*c, o.spec, o.db);
  }
  control::LibraryOptions options;
  const auto t0 = std::chrono::steady_clock::now();
  options.clock_ms = [t0] { return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(); };
  control::ControllerLibrary library(std::move(basis), options, store.get());
  const auto report_store = [&](nlohmann::json* j) {
    if (!store) return;
    (*j)["db"] = o.db;
    (*j)["num_loads"] = library.num_loads();
    const Result<std::int64_t> rows = store->Rows();
    (*j)["stored_designs"] = rows.ok() ? rows.value() : -1;
    if (!store->error().empty()) throw std::runtime_error(store->error());
    for (const std::string& corrupt : store->corrupt_designs()) {
      std::fprintf(stderr, "warning: %s: solved again (the row is left as it is)\n", corrupt.c_str());
    }
  };
  if (!o.library) {
    const auto entry = library.Get(request);
    nlohmann::json j = EntryJson(*entry, request);
    j["model"] = model_name;
    j["model_hash"] = library.basis().model_hash;
    report_store(&j);
    if (o.json) {
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      PrintSummary(*entry);
    }
    return;
  }
  // --library: the healthy design and every failable actuator on the λ grid down to --lambda-min.
  nlohmann::json designs = nlohmann::json::array();
  auto add = [&](const control::DesignRequest& q) {
    const auto entry = library.Get(q);
    if (o.json) {
      designs.push_back({{"key", entry->key}, {"outcome", control::ToString(entry->result.outcome)},
                         {"eta", entry->result.eta}, {"lambda", entry->result.lambda}, {"solver_code", entry->result.solver_code},
                         {"synthesis_ms", entry->synthesis_ms}, {"loaded", entry->loaded_from_store},
                         {"message", entry->result.message}});
    } else {
      PrintSummary(*entry);
    }
  };
  add(control::DesignRequest{-1, 1.0, 0.0, request.clearance_m});
  const double grid = options.effectiveness_grid;
  for (int a = 0; a < model::kNumFailableActuators; ++a) {
    for (int k = static_cast<int>(std::floor((1.0 - 1e-9) / grid)); k * grid >= o.lambda_min - 1e-9; --k) {
      add(control::DesignRequest{a, k * grid, request.bias, request.clearance_m});
    }
  }
  if (o.json) {
    nlohmann::json j;
    j["model"] = model_name;
    j["model_hash"] = library.basis().model_hash;
    j["setup_hash"] = library.setup_hash();
    j["num_solves"] = library.num_solves();
    j["designs"] = designs;
    report_store(&j);
    std::printf("%s\n", j.dump(2).c_str());
  } else if (store) {
    nlohmann::json j;
    report_store(&j);
    std::printf("%d solved, %d loaded; %s holds %lld designs\n", library.num_solves(), library.num_loads(),
                o.db.c_str(), static_cast<long long>(j["stored_designs"].get<std::int64_t>()));
  }
}

}  // namespace

void RegisterSynthCommands(CLI::App& app) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* synth = app.add_subcommand("synth", "Anti-windup controller, invariant and reachable sets (Theorems 2/3)");
  synth->add_option("spec", o->spec, "Campaign spec (TOML): its model (instead of --model)");
  synth->add_option("--model", o->model_path, "Model file (TOML), when no spec is given")
      ->default_str("campaigns/models/xcell60.toml");
  synth->add_option("--db", o->db,
                    "With a spec: keep the designs in the campaign's results database (created if absent); "
                    "`shc campaign run SPEC --db FILE --resume` reuses them")
      ->each([o](const std::string&) { o->db_given = true; });
  synth->add_option("--fault", o->fault, "Post-fault model ACTUATOR:LAMBDA, e.g. left:0.6 (default: fault-free)");
  synth->add_option("--bias", o->bias, "Bias of the faulty actuator, normalised servo units")->default_val(0.0);
  synth->add_option("--clearance", o->clearance, "Obstacle clearance [m] from the equilibrium (Theorem 3)");
  synth->add_flag("--json", o->json, "Print one JSON object");
  synth->add_flag("--library", o->library, "Precompute the library grid (healthy + every actuator, λ >= --lambda-min)");
  synth->add_option("--lambda-min", o->lambda_min, "Lowest λ of the --library grid")->default_val(0.5);
  synth->callback([o] { RunSynth(*o); });
}

}  // namespace shc::cli
