#include "engine/control/controller_library.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "engine/common/check.h"
#include "engine/common/hash.h"
#include "engine/model/state.h"

namespace shc::control {
namespace {

// Added before flooring a value onto the grid, so that a value printed as a grid point
// (0.6 = 12 * 0.05 up to round-off) lands in its own bucket, not the one below.
constexpr double kGridSnap = 1e-9;
// Relative tolerance of the "obstacle inactive" test (W's position block against c²).
constexpr double kInactiveTolerance = 1e-9;
constexpr int kSerialVersion = 1;

// Grid values are printed and compared; strip the round-off of n * grid (0.6000000000000001).
constexpr double kGridDigits = 1e12;

double FloorToGrid(double value, double grid) {
  return std::round(std::floor(value / grid + kGridSnap) * grid * kGridDigits) / kGridDigits;
}

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void HashMatrix(Fnv1a64* h, const MatrixXd& m) {
  h->Update(std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  for (Eigen::Index i = 0; i < m.size(); ++i) h->Update(Format("%.17g,", m.data()[i]));
}

nlohmann::json ToJson(const MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

MatrixXd MatrixFromJson(const nlohmann::json& j) {
  if (!j.is_array()) throw std::invalid_argument("matrix");
  const Eigen::Index rows = static_cast<Eigen::Index>(j.size());
  const Eigen::Index cols = rows == 0 ? 0 : static_cast<Eigen::Index>(j.at(0).size());
  MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    if (static_cast<Eigen::Index>(j.at(i).size()) != cols) throw std::invalid_argument("ragged");
    for (Eigen::Index k = 0; k < cols; ++k) m(i, k) = j.at(i).at(k).get<double>();
  }
  return m;
}

VectorXd VectorFromJson(const nlohmann::json& j) {
  VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = j.at(i).get<double>();
  return v;
}

nlohmann::json VectorToJson(const VectorXd& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size()));
}

double ClearanceToJson(double c) { return std::isfinite(c) ? c : -1.0; }
double ClearanceFromJson(double c) {
  return c < 0.0 ? std::numeric_limits<double>::infinity() : c;
}

nlohmann::json CertificateToJson(const Certificate& c) {
  return {{"block_names", c.block_names},
          {"block_margins", c.block_margins},
          {"spectral_radius", c.spectral_radius},
          {"max_inclusion", c.max_inclusion},
          {"max_reference_excess", c.max_reference_excess},
          {"sampled_num_samples", c.sampled.num_samples},
          {"sampled_saturating_share", c.sampled.saturating_share},
          {"sampled_max_next_value", c.sampled.max_next_value},
          {"sampled_max_decrease_excess", c.sampled.max_decrease_excess},
          {"sampled_num_violations", c.sampled.num_violations}};
}

}  // namespace

std::string SerializeCertificate(const Certificate& certificate) { return CertificateToJson(certificate).dump(); }

std::string SerializeEntry(const LibraryEntry& e) {
  const AntiWindupResult& r = e.result;
  nlohmann::json j;
  j["version"] = kSerialVersion;
  j["key"] = e.key;
  j["bucket"] = {{"actuator", e.bucket.actuator},
                 {"effectiveness", e.bucket.effectiveness},
                 {"bias", e.bucket.bias},
                 {"clearance_m", ClearanceToJson(e.bucket.clearance_m)}};
  j["obstacle_active"] = e.obstacle_active;
  j["saturation_levels"] = VectorToJson(e.saturation_levels);
  j["synthesis_ms"] = e.synthesis_ms;
  j["outcome"] = ToString(r.outcome);
  j["message"] = r.message;
  j["eta"] = r.eta;
  j["lambda"] = r.lambda;
  j["objective"] = r.objective;
  j["sdp_status"] = ToString(r.sdp_status);
  j["solver_code"] = r.solver_code;
  j["solver_converged"] = r.solver_converged;
  j["certificate"] = CertificateToJson(r.certificate);
  j["K"] = ToJson(r.K);
  j["G"] = ToJson(r.G);
  j["Ec"] = ToJson(r.Ec);
  j["P"] = ToJson(r.P);
  j["Qr"] = ToJson(r.Qr);
  j["W"] = ToJson(r.W);
  j["Wr"] = ToJson(r.Wr);
  j["S"] = VectorToJson(r.S);
  j["lqr_K"] = ToJson(r.lqr_K);
  j["lqr_outcome"] = ToString(r.lqr_outcome);
  return j.dump();
}

std::optional<LibraryEntry> ParseEntry(const std::string& text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.at("version").get<int>() != kSerialVersion) return std::nullopt;
    LibraryEntry e;
    e.key = j.at("key").get<std::string>();
    const auto& b = j.at("bucket");
    e.bucket.actuator = b.at("actuator").get<int>();
    e.bucket.effectiveness = b.at("effectiveness").get<double>();
    e.bucket.bias = b.at("bias").get<double>();
    e.bucket.clearance_m = ClearanceFromJson(b.at("clearance_m").get<double>());
    e.obstacle_active = j.at("obstacle_active").get<bool>();
    e.saturation_levels = VectorFromJson(j.at("saturation_levels"));
    e.synthesis_ms = j.at("synthesis_ms").get<double>();
    AntiWindupResult& r = e.result;
    const std::string outcome = j.at("outcome").get<std::string>();
    if (outcome == ToString(AntiWindupOutcome::kSuccess)) {
      r.outcome = AntiWindupOutcome::kSuccess;
    } else if (outcome == ToString(AntiWindupOutcome::kInfeasibleSynthesis)) {
      r.outcome = AntiWindupOutcome::kInfeasibleSynthesis;
    } else {
      return std::nullopt;
    }
    r.message = j.at("message").get<std::string>();
    r.eta = j.at("eta").get<double>();
    r.lambda = j.at("lambda").get<double>();
    r.objective = j.at("objective").get<double>();
    const std::string status = j.at("sdp_status").get<std::string>();
    for (SdpStatus s : {SdpStatus::kOptimal, SdpStatus::kInfeasible, SdpStatus::kUnbounded,
                        SdpStatus::kNumericalFailure, SdpStatus::kUnverified,
                        SdpStatus::kInvalidProblem}) {
      if (status == ToString(s)) r.sdp_status = s;
    }
    r.solver_code = j.at("solver_code").get<int>();
    r.solver_converged = j.at("solver_converged").get<bool>();
    const auto& c = j.at("certificate");
    r.certificate.block_names = c.at("block_names").get<std::vector<std::string>>();
    r.certificate.block_margins = c.at("block_margins").get<std::vector<double>>();
    r.certificate.spectral_radius = c.at("spectral_radius").get<double>();
    r.certificate.max_inclusion = c.at("max_inclusion").get<double>();
    r.certificate.max_reference_excess = c.at("max_reference_excess").get<double>();
    r.certificate.sampled.num_samples = c.at("sampled_num_samples").get<int>();
    r.certificate.sampled.saturating_share = c.at("sampled_saturating_share").get<double>();
    r.certificate.sampled.max_next_value = c.at("sampled_max_next_value").get<double>();
    r.certificate.sampled.max_decrease_excess = c.at("sampled_max_decrease_excess").get<double>();
    r.certificate.sampled.num_violations = c.at("sampled_num_violations").get<int>();
    r.K = MatrixFromJson(j.at("K"));
    r.G = MatrixFromJson(j.at("G"));
    r.Ec = MatrixFromJson(j.at("Ec"));
    r.P = MatrixFromJson(j.at("P"));
    r.Qr = MatrixFromJson(j.at("Qr"));
    r.W = MatrixFromJson(j.at("W"));
    r.Wr = MatrixFromJson(j.at("Wr"));
    r.S = VectorFromJson(j.at("S"));
    r.lqr_K = MatrixFromJson(j.at("lqr_K"));
    r.lqr_outcome = j.at("lqr_outcome").get<std::string>() == ToString(DareOutcome::kSuccess)
                        ? DareOutcome::kSuccess
                        : DareOutcome::kNumericalFailure;
    return e;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

ControllerLibrary::ControllerLibrary(HelicopterDesignBasis basis, LibraryOptions options,
                                     ControllerStore* store)
    : basis_(std::move(basis)), options_(std::move(options)), store_(store) {
  SHC_CHECK(basis_.trim_converged) << "ControllerLibrary: the design basis has no converged trim";
  SHC_CHECK(options_.effectiveness_grid > 0.0 && options_.effectiveness_grid <= 1.0 &&
            options_.bias_grid > 0.0 && options_.clearance_grid_m > 0.0 &&
            options_.max_clearance_m > 0.0)
      << "ControllerLibrary: grid widths must be > 0";
  // Everything besides the bucket that the LMI data depend on.
  Fnv1a64 h;
  HashMatrix(&h, basis_.design.Ad);
  HashMatrix(&h, basis_.design.Bd);
  HashMatrix(&h, basis_.design.C);
  HashMatrix(&h, basis_.trim_servos);
  h.Update(Format("Ts=%.17g;", basis_.design.Ts));
  HashMatrix(&h, options_.weights.Qx);
  HashMatrix(&h, options_.weights.Qu);
  const AntiWindupOptions& s = options_.synthesis;
  for (double v : {s.decrease_margin, s.decay, s.sample_tolerance, s.inclusion_tolerance,
                   options_.effectiveness_grid, options_.bias_grid, options_.clearance_grid_m,
                   options_.max_clearance_m, static_cast<double>(s.num_samples),
                   static_cast<double>(s.sample_seed), s.diagonal_reference_set ? 1.0 : 0.0}) {
    h.Update(Format("%.17g;", v));
  }
  HashMatrix(&h, s.reference_embedding);
  setup_hash_ = Hex64(h.digest());
}

DesignRequest ControllerLibrary::Bucket(const DesignRequest& request) const {
  SHC_CHECK(request.actuator >= -1 && request.actuator < model::kNumFailableActuators)
      << "actuator must be -1 (healthy) or 0..3, got " << request.actuator;
  SHC_CHECK(request.effectiveness >= 0.0 && request.effectiveness <= 1.0)
      << "effectiveness must be in [0, 1], got " << request.effectiveness;
  SHC_CHECK(std::abs(request.bias) <= 1.0) << "|bias| must be <= 1, got " << request.bias;
  SHC_CHECK(!std::isnan(request.clearance_m)) << "clearance must not be NaN";
  DesignRequest b;
  b.actuator = request.actuator;
  b.effectiveness = std::min(1.0, FloorToGrid(request.effectiveness, options_.effectiveness_grid));
  b.bias = FloorToGrid(request.bias, options_.bias_grid);
  if (b.actuator < 0 || b.effectiveness >= 1.0) {  // healthy: the bias has no effect
    b.actuator = -1;
    b.effectiveness = 1.0;
    b.bias = 0.0;
  }
  b.clearance_m = request.clearance_m > options_.max_clearance_m
                      ? std::numeric_limits<double>::infinity()
                      : std::max(0.0, FloorToGrid(request.clearance_m, options_.clearance_grid_m));
  return b;
}

std::string ControllerLibrary::Key(const DesignRequest& b) const {
  const std::string actuator =
      b.actuator < 0 ? "none" : model::ActuatorName(static_cast<model::Actuator>(b.actuator));
  return "model=" + basis_.model_hash + ";setup=" + setup_hash_ + ";actuator=" + actuator +
         ";lambda=" + Format("%.4f", b.effectiveness) + ";bias=" + Format("%.4f", b.bias) +
         ";clearance=" + (std::isfinite(b.clearance_m) ? Format("%.4f", b.clearance_m) : "none");
}

std::shared_ptr<const LibraryEntry> ControllerLibrary::Find(const std::string& key) const {
  std::shared_lock lock(map_mutex_);
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : it->second;
}

ExtendedSystem ControllerLibrary::SystemFor(const DesignRequest& b) const {
  VectorXd lambda = VectorXd::Ones(model::kNumActuators);
  if (b.actuator >= 0) lambda(b.actuator) = b.effectiveness;
  return BuildExtendedSystem(basis_.design.Ad, basis_.design.Bd, basis_.design.C, basis_.design.Ts,
                             lambda);
}

std::shared_ptr<const LibraryEntry> ControllerLibrary::Get(const DesignRequest& request) {
  const DesignRequest bucket = Bucket(request);
  const std::string key = Key(bucket);
  if (auto hit = Find(key)) return hit;
  std::lock_guard synthesis_lock(synthesis_mutex_);
  if (auto hit = Find(key)) return hit;  // solved by another thread meanwhile
  return Compute(bucket, key);
}

// Called with synthesis_mutex_ held and `key` absent.
std::shared_ptr<const LibraryEntry> ControllerLibrary::Compute(const DesignRequest& bucket,
                                                               const std::string& key) {
  auto insert = [&](std::shared_ptr<const LibraryEntry> entry, bool solved, bool loaded) {
    std::unique_lock lock(map_mutex_);
    entries_[key] = entry;
    if (solved) ++num_solves_;
    if (loaded) ++num_loads_;
    return entry;
  };
  if (std::isfinite(bucket.clearance_m)) {
    DesignRequest free_bucket = bucket;
    free_bucket.clearance_m = std::numeric_limits<double>::infinity();
    const std::string free_key = Key(free_bucket);
    std::shared_ptr<const LibraryEntry> base = Find(free_key);
    if (!base) base = Compute(free_bucket, free_key);
    // Theorem 3 (Rs = I) = Theorem 2 + obstacle block: if the unconstrained optimum meets the
    // block it is optimal here too; if Theorem 2 failed, the more constrained problem fails.
    bool fits = !base->ok();
    if (base->ok()) {
      const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(
          base->result.W.topLeftCorner(3, 3), Eigen::EigenvaluesOnly);
      const double c2 = bucket.clearance_m * bucket.clearance_m;
      fits = eig.eigenvalues().maxCoeff() <= c2 * (1.0 - kInactiveTolerance);
    }
    if (fits) return insert(base, false, false);
  }
  if (store_ != nullptr) {
    if (std::optional<std::string> text = store_->Load(key)) {
      if (std::optional<LibraryEntry> parsed = ParseEntry(*text); parsed && parsed->key == key) {
        parsed->system = SystemFor(bucket);
        parsed->loaded_from_store = true;
        return insert(std::make_shared<const LibraryEntry>(std::move(*parsed)), false, true);
      }
    }
  }
  auto entry = std::make_shared<LibraryEntry>();
  entry->key = key;
  entry->bucket = bucket;
  entry->obstacle_active = std::isfinite(bucket.clearance_m);
  VectorXd lambda = VectorXd::Ones(model::kNumActuators);
  VectorXd bias = VectorXd::Zero(model::kNumActuators);
  if (bucket.actuator >= 0) {
    lambda(bucket.actuator) = bucket.effectiveness;
    bias(bucket.actuator) = bucket.bias;
  }
  const Headroom headroom = SaturationHeadroom(basis_.trim_servos, lambda, bias,
                                               options_.effectiveness_grid, options_.bias_grid);
  const double t0 = options_.clock_ms ? options_.clock_ms() : 0.0;
  if (!headroom.holdable) {
    entry->system = SystemFor(bucket);
    entry->saturation_levels = headroom.levels;
    entry->result.message = headroom.message;
  } else {
    HelicopterSynthesisRequest request;
    request.effectiveness = lambda;
    request.saturation_levels = headroom.levels;
    request.obstacle_clearance_m = bucket.clearance_m;
    request.weights = options_.weights;
    request.options = options_.synthesis;
    HelicopterSynthesis synthesis = SynthesizeHelicopter(basis_, request);
    entry->system = std::move(synthesis.system);
    entry->saturation_levels = synthesis.saturation_levels;
    entry->result = std::move(synthesis.result);
  }
  entry->synthesis_ms = options_.clock_ms ? options_.clock_ms() - t0 : 0.0;
  if (store_ != nullptr) store_->Save(*entry, SerializeEntry(*entry));
  return insert(entry, headroom.holdable, false);
}

int ControllerLibrary::num_solves() const {
  std::shared_lock lock(map_mutex_);
  return num_solves_;
}

int ControllerLibrary::num_loads() const {
  std::shared_lock lock(map_mutex_);
  return num_loads_;
}

std::size_t ControllerLibrary::size() const {
  std::shared_lock lock(map_mutex_);
  return entries_.size();
}

}  // namespace shc::control
