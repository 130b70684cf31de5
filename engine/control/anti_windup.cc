#include "engine/control/anti_windup.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "engine/common/check.h"
#include "engine/control/lmi.h"

namespace shc::control {
namespace {

// Eigenvalues of Qx below this fraction of the largest are treated as zero when building
// the rank-revealing factor Lq (they would only add round-off rows to the LMI).
constexpr double kRankTolerance = 1e-12;

// Qx = Lq'Lq with Lq of full row rank (rank(Qx) x N).
MatrixXd PsdFactor(const MatrixXd& Q) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(0.5 * (Q + Q.transpose()));
  SHC_CHECK(eig.info() == Eigen::Success) << "eigen-decomposition of Qx failed";
  const double top = std::max(eig.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
  SHC_CHECK(eig.eigenvalues().minCoeff() >= -1e-10 * top) << "Qx must be positive semidefinite";
  std::vector<int> keep;
  for (int i = 0; i < eig.eigenvalues().size(); ++i)
    if (eig.eigenvalues()(i) > kRankTolerance * top) keep.push_back(i);
  MatrixXd L(keep.size(), Q.cols());
  for (std::size_t r = 0; r < keep.size(); ++r)
    L.row(r) = std::sqrt(eig.eigenvalues()(keep[r])) * eig.eigenvectors().col(keep[r]).transpose();
  return L;
}

MatrixXd SymmetricInverse(const MatrixXd& M) {
  const Eigen::LLT<MatrixXd> llt(M);
  MatrixXd inv = llt.solve(MatrixXd::Identity(M.rows(), M.cols()));
  return 0.5 * (inv + inv.transpose());
}

struct Problem {
  bool theorem3 = false;
  Theorem3Request request;
};

AntiWindupResult Synthesize(const ExtendedSystem& sys, const LqrWeights& weights,
                            const Problem& spec, const AntiWindupOptions& options) {
  const int N = sys.num_states();
  const int m = sys.num_inputs();
  const int p = sys.num_outputs();
  SHC_CHECK(N > 0 && m > 0 && p > 0) << "empty extended system";
  SHC_CHECK(sys.A.cols() == N && sys.B.rows() == N && sys.R.rows() == N && sys.R.cols() == p &&
            sys.C.cols() == N)
      << "inconsistent extended system sizes";
  SHC_CHECK(weights.Qx.rows() == N && weights.Qx.cols() == N) << "Qx must be " << N << "x" << N;
  SHC_CHECK(weights.Qu.rows() == m && weights.Qu.cols() == m) << "Qu must be " << m << "x" << m;
  const Eigen::LLT<MatrixXd> qu_llt(weights.Qu);
  SHC_CHECK(qu_llt.info() == Eigen::Success) << "Qu must be positive definite";
  SHC_CHECK(options.decay >= 0.0 && options.decay < 1.0) << "decay must be in [0, 1)";
  SHC_CHECK(options.decrease_margin >= 0.0) << "decrease_margin must be >= 0";
  SHC_CHECK(options.num_samples >= 0) << "num_samples must be >= 0";

  AntiWindupResult result;
  {  // The plain LQR of the same extended system, reported whatever the LMI does.
    const DareResult dare = SolveDare(sys.A, sys.B, 0.5 * (weights.Qx + weights.Qx.transpose()),
                                      weights.Qu);
    result.lqr_outcome = dare.outcome;
    if (dare.outcome == DareOutcome::kSuccess) result.lqr_K = dare.K;
  }

  const VectorXd u0 =
      options.saturation_levels.size() == 0 ? VectorXd::Ones(m) : options.saturation_levels;
  SHC_CHECK(u0.size() == m && (u0.array() > 0.0).all()) << "saturation_levels must be m > 0";
  MatrixXd embedding = options.reference_embedding;
  if (embedding.size() == 0) {
    embedding = sys.C.transpose() * (sys.C * sys.C.transpose()).ldlt().solve(
                                        MatrixXd::Identity(p, p));
  }
  SHC_CHECK(embedding.rows() == N && embedding.cols() == p) << "reference_embedding must be "
                                                            << N << "x" << p;
  const MatrixXd Lq = PsdFactor(weights.Qx);
  const MatrixXd Lu = qu_llt.matrixU();  // Qu = Lu'Lu
  const int rq = static_cast<int>(Lq.rows());

  MatrixXd Rs = MatrixXd::Identity(p, p);
  const Theorem3Request& req = spec.request;
  if (spec.theorem3) {
    if (req.reference_shape.size() != 0) Rs = req.reference_shape;
    SHC_CHECK(Rs.rows() == p && Rs.cols() == p) << "reference_shape must be " << p << "x" << p;
    SHC_CHECK(req.obstacle_selection.size() == 0 ||
              (req.obstacle_selection.cols() == N &&
               req.obstacle_W0.rows() == req.obstacle_selection.rows() &&
               req.obstacle_W0.cols() == req.obstacle_selection.rows()))
        << "obstacle_selection must be q x " << N << " and obstacle_W0 q x q";
  }

  // ---- unknowns --------------------------------------------------------------------------
  LmiProblem lmi;
  const SymVar W = lmi.AddSymmetric("W", N);
  const FullVar X = lmi.AddFull("X", m, N);
  const FullVar Y = lmi.AddFull("Y", m, N);
  const FullVar Z = lmi.AddFull("Z", p, m);
  const DiagVar S = lmi.AddDiagonal("S", m);
  SymVar Wr_sym{};
  DiagVar Wr_diag{};
  if (options.diagonal_reference_set) {
    Wr_diag = lmi.AddDiagonal("Wr", p);
  } else {
    Wr_sym = lmi.AddSymmetric("Wr", p);
  }
  const bool diag_wr = options.diagonal_reference_set;
  auto wr = [=](const LmiValues& v) { return diag_wr ? v(Wr_diag) : v(Wr_sym); };
  const ScalarVar objective_var = lmi.AddScalar(spec.theorem3 ? "lambda" : "eta");

  // ---- blocks ----------------------------------------------------------------------------
  const MatrixXd A = sys.A, B = sys.B, R = sys.R;
  const double decay = options.decay;
  const int size = N + m + N + rq + m;
  lmi.AddLmi("decrease", size, [=](const LmiValues& v) {
    const MatrixXd w = v(W), x = v(X), y = v(Y), z = v(Z), s = v(S);
    MatrixXd F = MatrixXd::Zero(size, size);
    const int r_psi = N, r_next = N + m, r_q = 2 * N + m, r_u = 2 * N + m + rq;
    F.block(0, 0, N, N) = (1.0 - decay) * w;
    F.block(r_psi, 0, m, N) = y;
    F.block(r_psi, r_psi, m, m) = 2.0 * s;
    F.block(r_next, 0, N, N) = A * w + B * x;
    F.block(r_next, r_psi, N, m) = B * s + R * z;
    F.block(r_next, r_next, N, N) = w;
    F.block(r_q, 0, rq, N) = Lq * w;
    F.block(r_q, r_q, rq, rq).setIdentity();
    F.block(r_u, 0, m, N) = Lu * x;
    F.block(r_u, r_u, m, m).setIdentity();
    return MatrixXd(F.selfadjointView<Eigen::Lower>());
  }, options.decrease_margin);
  for (int i = 0; i < m; ++i) {
    const double u0_sq = u0(i) * u0(i);
    lmi.AddLmi("inclusion_" + std::to_string(i), 1 + N, [=](const LmiValues& v) {
      MatrixXd F(1 + N, 1 + N);
      F(0, 0) = u0_sq;
      F.block(1, 0, N, 1) = (v(X).row(i) - v(Y).row(i)).transpose();
      F.block(0, 1, 1, N) = v(X).row(i) - v(Y).row(i);
      F.block(1, 1, N, N) = v(W);
      return F;
    });
  }
  lmi.AddLmi("reference_in_S", N, [=](const LmiValues& v) {
    return MatrixXd(v(W) - embedding * wr(v) * embedding.transpose());
  });
  auto size_block = [=](double scale_fixed, const MatrixXd& shape, bool variable) {
    return [=](const LmiValues& v) {
      MatrixXd F(2 * p, 2 * p);
      const double s = variable ? v(objective_var) : scale_fixed;
      F.block(0, 0, p, p) = s * shape;
      F.block(0, p, p, p).setIdentity();
      F.block(p, 0, p, p).setIdentity();
      F.block(p, p, p, p) = wr(v);
      return F;
    };
  };
  if (!spec.theorem3) {
    lmi.AddLmi("reference_size_eta", 2 * p, size_block(0.0, MatrixXd::Identity(p, p), true));
  } else {
    lmi.AddLmi("reference_size_lambda", 2 * p, size_block(0.0, Rs, true));
    if (req.eta > 0.0) {
      lmi.AddLmi("reference_size_eta", 2 * p,
                 size_block(req.eta, MatrixXd::Identity(p, p), false));
    }
    if (req.obstacle_selection.size() != 0) {
      const MatrixXd L = req.obstacle_selection, W0 = req.obstacle_W0;
      lmi.AddLmi("obstacle", static_cast<int>(L.rows()), [=](const LmiValues& v) {
        return MatrixXd(W0 - L * v(W) * L.transpose());
      });
    }
  }
  lmi.SetObjective([=](const LmiValues& v) { return v(objective_var); });

  // ---- solve -----------------------------------------------------------------------------
  const SdpResult sdp = SolveLmi(lmi, options.sdp);
  result.sdp_status = sdp.status;
  result.solver_code = sdp.solver_code;
  result.certificate.block_names = sdp.block_names;
  result.certificate.block_margins = sdp.margins;
  // The solver's status is advisory (docs/lmi.md §8.2): a stalled run whose last
  // iterate satisfies every LMI still gives a certified (if possibly suboptimal) design; all
  // the physical checks below apply to it as well.
  result.solver_converged = sdp.status == SdpStatus::kOptimal;
  const bool usable = sdp.status == SdpStatus::kOptimal ||
                      (sdp.status == SdpStatus::kNumericalFailure && sdp.verified);
  if (!usable) {
    result.message = std::string("LMI not solved (") + ToString(sdp.status) + "): " + sdp.message;
    return result;
  }

  // ---- recover and re-verify ---------------------------------------------------------------
  const LmiValues values(sdp.y);
  const MatrixXd w = values(W);
  const Eigen::LLT<MatrixXd> w_llt(w);
  const VectorXd s_diag = values(S).diagonal();
  if (w_llt.info() != Eigen::Success || !(s_diag.array() > 0.0).all()) {
    result.message = "recovered W or S not positive definite";
    return result;
  }
  const MatrixXd P = SymmetricInverse(w);
  const MatrixXd K = values(X) * P;
  const MatrixXd G = values(Y) * P;
  const MatrixXd Ec = values(Z) * s_diag.cwiseInverse().asDiagonal();
  const MatrixXd wr_value = wr(values);
  Certificate& cert = result.certificate;
  cert.spectral_radius = SpectralRadius(A + B * K);
  cert.max_inclusion = 0.0;
  for (int i = 0; i < m; ++i) {
    const Eigen::RowVectorXd d = K.row(i) - G.row(i);
    cert.max_inclusion = std::max(cert.max_inclusion, std::sqrt(d * w * d.transpose()) / u0(i));
  }
  {
    const MatrixXd L = w_llt.matrixL();
    // lambda_max(P^{1/2} N Wr N' P^{1/2}) = lambda_max(L^{-1} N Wr N' L^{-T}).
    const MatrixXd M = L.triangularView<Eigen::Lower>().solve(embedding);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(M * wr_value * M.transpose(),
                                                      Eigen::EigenvaluesOnly);
    cert.max_reference_excess = eig.eigenvalues().maxCoeff() - 1.0;
  }
  RandomStream rng(options.sample_seed, 0, StreamId("aw_check"));
  cert.sampled = CheckSampledInvariance(sys, weights, K, Ec, P, u0, options.num_samples,
                                        options.sample_tolerance, rng);

  std::string failure;
  if (!(cert.spectral_radius < 1.0)) {
    failure = "rho(A+BK) = " + std::to_string(cert.spectral_radius) + " >= 1";
  } else if (!(cert.max_inclusion <= 1.0 + options.inclusion_tolerance)) {
    failure = "S not inside the linear region: max |(K-G)_i x|/u0_i = " +
              std::to_string(cert.max_inclusion);
  } else if (!(cert.max_reference_excess <= options.inclusion_tolerance)) {
    failure = "reference set not inside S (excess " + std::to_string(cert.max_reference_excess) +
              ")";
  } else if (cert.sampled.num_violations > 0 ||
             !(cert.sampled.max_decrease_excess <= options.sample_tolerance)) {
    failure = "sampled check failed: " + std::to_string(cert.sampled.num_violations) +
              " boundary points leave S, max V(x+) = " +
              std::to_string(cert.sampled.max_next_value) +
              ", max decrease excess = " + std::to_string(cert.sampled.max_decrease_excess);
  }
  if (!failure.empty()) {
    result.message = "re-verification failed: " + failure;
    return result;
  }
  result.outcome = AntiWindupOutcome::kSuccess;
  result.K = K;
  result.G = G;
  result.Ec = Ec;
  result.P = P;
  result.W = w;
  result.Wr = wr_value;
  result.Qr = SymmetricInverse(wr_value);
  result.S = s_diag;
  result.objective = sdp.objective;
  if (spec.theorem3) {
    result.lambda = values(objective_var);
    result.eta = req.eta;
  } else {
    result.eta = values(objective_var);
  }
  return result;
}

}  // namespace

const char* ToString(AntiWindupOutcome outcome) { return NameIn(kAntiWindupOutcomeNames, outcome); }

VectorXd ExtendedSystem::Step(const VectorXd& x, const VectorXd& v, const VectorXd& u0,
                              const MatrixXd& Ec, const VectorXd& ubar,
                              const VectorXd& ref) const {
  const VectorXd u = v.cwiseMax(-u0).cwiseMin(u0);
  const VectorXd phi = v - u;
  VectorXd next = A * x + B * u - R * (Ec * phi);
  if (ubar.size() != 0) next += D1 * ubar;
  if (ref.size() != 0) next += D2 * ref;
  return next;
}

ExtendedSystem BuildExtendedSystem(const Eigen::Ref<const MatrixXd>& Ah,
                                   const Eigen::Ref<const MatrixXd>& Bh,
                                   const Eigen::Ref<const MatrixXd>& Ch, double sample_time,
                                   const VectorXd& effectiveness) {
  const int n = static_cast<int>(Ah.rows());
  const int m = static_cast<int>(Bh.cols());
  const int p = static_cast<int>(Ch.rows());
  SHC_CHECK(n > 0 && Ah.cols() == n) << "Ah must be square";
  SHC_CHECK(Bh.rows() == n && m > 0) << "Bh must be " << n << " x m";
  SHC_CHECK(Ch.cols() == n && p > 0) << "Ch must be p x " << n;
  SHC_CHECK(sample_time > 0.0) << "sample time must be > 0, got " << sample_time;
  const VectorXd lambda = effectiveness.size() == 0 ? VectorXd::Ones(m) : effectiveness;
  SHC_CHECK(lambda.size() == m && (lambda.array() >= 0.0).all() && (lambda.array() <= 1.0).all())
      << "effectiveness must have " << m << " entries in [0, 1]";
  const int N = n + p;
  ExtendedSystem sys;
  sys.sample_time = sample_time;
  sys.num_plant_states = n;
  sys.A = MatrixXd::Zero(N, N);
  sys.A.topLeftCorner(n, n) = Ah;
  sys.A.bottomLeftCorner(p, n) = -sample_time * Ch;
  sys.A.bottomRightCorner(p, p).setIdentity();
  sys.B = MatrixXd::Zero(N, m);
  sys.B.topRows(n) = Bh * lambda.asDiagonal();
  sys.D1 = MatrixXd::Zero(N, m);
  sys.D1.topRows(n) = Bh * (VectorXd::Ones(m) - lambda).asDiagonal();
  sys.R = MatrixXd::Zero(N, p);
  sys.R.bottomRows(p) = sample_time * MatrixXd::Identity(p, p);
  sys.D2 = sys.R;
  sys.C = MatrixXd::Zero(p, N);
  sys.C.leftCols(n) = Ch;
  return sys;
}

SampledCheck CheckSampledInvariance(const ExtendedSystem& system, const LqrWeights& weights,
                                    const MatrixXd& K, const MatrixXd& Ec, const MatrixXd& P,
                                    const VectorXd& u0, int num_samples, double tolerance,
                                    RandomStream& rng) {
  const int N = system.num_states();
  const int m = system.num_inputs();
  SHC_CHECK(K.rows() == m && K.cols() == N && P.rows() == N && P.cols() == N &&
            Ec.rows() == system.num_outputs() && Ec.cols() == m && u0.size() == m)
      << "CheckSampledInvariance: inconsistent sizes";
  const Eigen::LLT<MatrixXd> w_llt(SymmetricInverse(P));
  SHC_CHECK(w_llt.info() == Eigen::Success) << "P must be positive definite";
  const MatrixXd L = w_llt.matrixL();
  SampledCheck check;
  check.num_samples = num_samples;
  check.max_next_value = -INFINITY;
  check.max_decrease_excess = -INFINITY;
  int saturating = 0;
  VectorXd z(N), x(N), v(m), u(m), phi(m), next(N);
  for (int k = 0; k < num_samples; ++k) {
    for (int i = 0; i < N; ++i) z(i) = rng.Normal();
    x.noalias() = L * z;
    x /= std::sqrt(x.dot(P * x));  // exactly on the boundary up to round-off
    v.noalias() = K * x;
    u = v.cwiseMax(-u0).cwiseMin(u0);
    phi = v - u;
    if ((phi.array() != 0.0).any()) ++saturating;
    next.noalias() = system.A * x + system.B * u;
    next.noalias() -= system.R * (Ec * phi);
    const double v_next = next.dot(P * next);
    const double v_now = x.dot(P * x);
    const double cost = x.dot(weights.Qx * x) + v.dot(weights.Qu * v);
    check.max_next_value = std::max(check.max_next_value, v_next);
    check.max_decrease_excess = std::max(check.max_decrease_excess, v_next - v_now + cost);
    if (v_next > 1.0 + tolerance) ++check.num_violations;
  }
  check.saturating_share = num_samples > 0 ? static_cast<double>(saturating) / num_samples : 0.0;
  return check;
}

AntiWindupResult SynthesizeTheorem2(const ExtendedSystem& system, const LqrWeights& weights,
                                    const AntiWindupOptions& options) {
  return Synthesize(system, weights, Problem{false, {}}, options);
}

AntiWindupResult SynthesizeTheorem3(const ExtendedSystem& system, const LqrWeights& weights,
                                    const Theorem3Request& request,
                                    const AntiWindupOptions& options) {
  return Synthesize(system, weights, Problem{true, request}, options);
}

}  // namespace shc::control
