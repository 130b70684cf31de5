#include "engine/control/csdp_backend.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <new>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wshadow"
extern "C" {
#include <csdp/declarations.h>
}
#pragma GCC diagnostic pop

namespace shc::control {
namespace {

// The one piece of global state in shc::control: CSDP is not reentrant (static work arrays in
// op_o.c), so every call into the library takes this lock.
std::mutex& CsdpMutex() {
  static std::mutex mutex;
  return mutex;
}

template <class T>
T* CAlloc(std::size_t count) {
  // CSDP frees these with free(): allocate with calloc, never new.
  void* p = std::calloc(count == 0 ? 1 : count, sizeof(T));
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<T*>(p);
}

paramstruc MakeParams(const SdpOptions& options) {
  // CSDP 6.2 defaults (lib/initparams.c), except perturbobj = 0: with the default objective
  // perturbation the returned y can violate the LMI by ~1e-9 (docs/lmi.md §8.2).
  paramstruc p{};
  p.axtol = 1.0e-8;
  p.atytol = 1.0e-8;
  p.objtol = 1.0e-8;
  p.pinftol = 1.0e8;
  p.dinftol = 1.0e8;
  p.maxiter = options.max_iterations;
  p.minstepfrac = 0.90;
  p.maxstepfrac = 0.97;
  p.minstepp = 1.0e-8;
  p.minstepd = 1.0e-8;
  p.usexzgap = 1;
  p.tweakgap = 0;
  p.affine = 0;
  p.perturbobj = 0.0;
  p.fastmode = 0;
  return p;
}

struct CsdpOutput {
  int code = -1;
  VectorXd y;
  double pobj = 0.0;
  double dobj = 0.0;
};

// C = margin I - F0: dense MATRIX blocks, column-major, 1-based (CSDP's layout).
blockmatrix CsdpObjectiveMatrix(const VectorizedLmi& problem) {
  const int nb = static_cast<int>(problem.blocks.size());
  blockmatrix C;
  C.nblocks = nb;
  C.blocks = CAlloc<blockrec>(nb + 1);
  for (int b = 0; b < nb; ++b) {
    const VectorizedBlock& vb = problem.blocks[b];
    blockrec& rec = C.blocks[b + 1];
    rec.blockcategory = MATRIX;
    rec.blocksize = vb.size;
    rec.data.mat = CAlloc<double>(static_cast<std::size_t>(vb.size) * vb.size);
    for (int j = 1; j <= vb.size; ++j) {
      for (int i = 1; i <= vb.size; ++i) {
        const double identity = i == j ? vb.margin : 0.0;
        rec.data.mat[ijtok(i, j, vb.size)] = identity - vb.constant(i - 1, j - 1);
      }
    }
  }
  return C;
}

// Constraint i: linked list (ascending block number) of the blocks where unknown i appears.
// Block entries are sorted by (unknown, col, row) in VectorizedBlock, so each list is built
// by one pass per block. 1-based, k + 1 entries.
constraintmatrix* CsdpConstraints(const VectorizedLmi& problem) {
  const int k = problem.num_unknowns;
  const int nb = static_cast<int>(problem.blocks.size());
  constraintmatrix* constraints = CAlloc<constraintmatrix>(k + 1);
  for (int b = nb - 1; b >= 0; --b) {  // prepend in reverse -> ascending order in the list
    const VectorizedBlock& vb = problem.blocks[b];
    std::size_t e = 0;
    while (e < vb.entries.size()) {
      const int unknown = vb.entries[e].unknown;
      std::size_t end = e;
      while (end < vb.entries.size() && vb.entries[end].unknown == unknown) ++end;
      const int count = static_cast<int>(end - e);
      sparseblock* sb = CAlloc<sparseblock>(1);
      sb->blocknum = b + 1;
      sb->blocksize = vb.size;
      sb->constraintnum = unknown + 1;
      sb->numentries = count;
      sb->entries = CAlloc<double>(count + 1);
      sb->iindices = CAlloc<int>(count + 1);
      sb->jindices = CAlloc<int>(count + 1);
      for (int t = 0; t < count; ++t) {
        const VectorizedBlock::Entry& entry = vb.entries[e + t];
        sb->iindices[t + 1] = entry.row + 1;
        sb->jindices[t + 1] = entry.col + 1;
        sb->entries[t + 1] = entry.value;
      }
      sb->next = constraints[unknown + 1].blocks;
      constraints[unknown + 1].blocks = sb;
      e = end;
    }
  }
  return constraints;
}

// Builds CSDP's data, runs sdp() (the body of easy_sdp() without its parameter file and its
// printing), copies y out and frees everything. The caller has validated `problem`.
CsdpOutput RunCsdp(const VectorizedLmi& problem, const SdpOptions& options) {
  const int k = problem.num_unknowns;
  const int nb = static_cast<int>(problem.blocks.size());
  int n = 0;
  for (const VectorizedBlock& b : problem.blocks) n += b.size;

  blockmatrix C = CsdpObjectiveMatrix(problem);
  double* a = CAlloc<double>(k + 1);
  for (int i = 0; i < k; ++i) a[i + 1] = problem.objective(i);

  constraintmatrix* constraints = CsdpConstraints(problem);

  blockmatrix X, Z;
  double* y = nullptr;
  initsoln(n, k, C, a, constraints, &X, &y, &Z);

  // Working storage, as easy_sdp() allocates it.
  blockmatrix work1, work2, work3, bestx, bestz, cholxinv, cholzinv, Zi, dZ, dX;
  alloc_mat(C, &work1);
  alloc_mat(C, &work2);
  alloc_mat(C, &work3);
  alloc_mat_packed(C, &bestx);
  alloc_mat_packed(C, &bestz);
  alloc_mat_packed(C, &cholxinv);
  alloc_mat_packed(C, &cholzinv);
  alloc_mat(C, &Zi);
  alloc_mat(C, &dZ);
  alloc_mat(C, &dX);
  const std::size_t nk = static_cast<std::size_t>(std::max(n, k)) + 1;
  std::vector<double*> workvec(8);
  for (double*& w : workvec) w = CAlloc<double>(nk);
  double* diag_o = CAlloc<double>(nk);
  double* besty = CAlloc<double>(k + 1);
  double* rhs = CAlloc<double>(k + 1);
  double* dy = CAlloc<double>(k + 1);
  double* dy1 = CAlloc<double>(k + 1);
  double* fp = CAlloc<double>(k + 1);
  const int ldam = (k % 2 == 0) ? k + 1 : k;
  double* o = CAlloc<double>(static_cast<std::size_t>(ldam) * ldam);

  // Sparse/dense flag per constraint block (easy_sdp's hand-tuned rule) and cross links
  // between constraints sharing a block.
  for (int i = 1; i <= k; ++i) {
    for (sparseblock* p = constraints[i].blocks; p != nullptr; p = p->next) {
      const double kk = 1.0 * k;
      const double ne = 1.0 * p->numentries;
      const double bs = 1.0 * p->blocksize;
      p->issparse = (kk * kk * ne * ne > 0.125 * kk * bs * bs * bs && p->numentries > 5) ? 0 : 1;
      p->nextbyblock = nullptr;
    }
  }
  {
    std::vector<sparseblock*> last(nb + 1, nullptr);
    for (int i = 1; i <= k; ++i) {
      for (sparseblock* p = constraints[i].blocks; p != nullptr; p = p->next) {
        if (last[p->blocknum] != nullptr) last[p->blocknum]->nextbyblock = p;
        last[p->blocknum] = p;
      }
    }
  }
  sparseblock** byblocks = CAlloc<sparseblock*>(nb + 1);
  for (int i = 1; i <= k; ++i) {
    for (sparseblock* p = constraints[i].blocks; p != nullptr; p = p->next) {
      if (byblocks[p->blocknum] == nullptr) byblocks[p->blocknum] = p;
    }
  }
  constraintmatrix fill;
  const int printlevel = 0;
  makefill(k, C, constraints, &fill, work1, printlevel);
  sort_entries(k, C, constraints);

  CsdpOutput out;
  out.code = sdp(n, k, C, a, 0.0, constraints, byblocks, fill, X, y, Z, cholxinv, cholzinv,
                 &out.pobj, &out.dobj, work1, work2, work3, workvec[0], workvec[1], workvec[2],
                 workvec[3], workvec[4], workvec[5], workvec[6], workvec[7], diag_o, bestx,
                 besty, bestz, Zi, o, rhs, dZ, dX, dy, dy1, fp, printlevel, MakeParams(options));
  out.y.resize(k);
  for (int i = 0; i < k; ++i) out.y(i) = y[i + 1];

  free_mat(work1);
  free_mat(work2);
  free_mat(work3);
  free_mat_packed(bestx);
  free_mat_packed(bestz);
  free_mat_packed(cholxinv);
  free_mat_packed(cholzinv);
  free_mat(Zi);
  free_mat(dZ);
  free_mat(dX);
  for (double* w : workvec) std::free(w);
  std::free(diag_o);
  std::free(besty);
  std::free(rhs);
  std::free(dy);
  std::free(dy1);
  std::free(fp);
  std::free(o);
  std::free(byblocks);
  for (sparseblock* p = fill.blocks; p != nullptr;) {
    sparseblock* next = p->next;
    std::free(p->entries);
    std::free(p->iindices);
    std::free(p->jindices);
    std::free(p);
    p = next;
  }
  free_prob(n, k, C, a, constraints, X, y, Z);
  return out;
}

using BlockEvaluator = std::function<MatrixXd(int block, const VectorXd& y)>;

// Fills margins and checks every block by Cholesky; returns "" or the first failing block.
std::string Verify(const VectorizedLmi& problem, const BlockEvaluator& evaluate,
                   const SdpOptions& options, SdpResult* result) {
  std::string failure;
  result->margins.clear();
  result->block_names.clear();
  for (int b = 0; b < static_cast<int>(problem.blocks.size()); ++b) {
    const VectorizedBlock& vb = problem.blocks[b];
    MatrixXd F = evaluate(b, result->y);
    F = (0.5 * (F + F.transpose())).eval();
    result->block_names.push_back(vb.name);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(F, Eigen::EigenvaluesOnly);
    const double lambda_min = eig.info() == Eigen::Success ? eig.eigenvalues()(0) : -INFINITY;
    result->margins.push_back(lambda_min - vb.margin);
    const double scale = std::max(1.0, F.cwiseAbs().maxCoeff());
    const double shift = vb.margin > 0.0 ? options.verify_fraction * vb.margin
                                         : -options.nonstrict_tolerance * scale;
    const Eigen::LLT<MatrixXd> llt(F - shift * MatrixXd::Identity(vb.size, vb.size));
    if (!F.allFinite() || llt.info() != Eigen::Success) {
      if (failure.empty()) {
        failure = "block '" + vb.name + "': lambda_min = " + std::to_string(lambda_min) +
                  " below the required " + std::to_string(shift);
      }
    }
  }
  return failure;
}

SdpResult Solve(const VectorizedLmi& problem, const BlockEvaluator& evaluate,
                const std::function<double(const VectorXd&)>& objective,
                const SdpOptions& options) {
  SdpResult result;
  for (const VectorizedBlock& b : problem.blocks) result.block_names.push_back(b.name);
  const std::string invalid = ValidateForCsdp(problem, options);
  if (!invalid.empty()) {
    result.status = SdpStatus::kInvalidProblem;
    result.message = invalid;
    return result;
  }
  CsdpOutput out;
  {
    const std::lock_guard<std::mutex> lock(CsdpMutex());
    out = RunCsdp(problem, options);
  }
  result.solver_code = out.code;
  result.y = out.y;
  result.primal_objective = out.pobj;
  result.dual_objective = out.dobj;
  result.objective = objective(result.y);
  result.reduced_accuracy = out.code == 3;
  const std::string failure = Verify(problem, evaluate, options, &result);
  result.verified = failure.empty();
  switch (out.code) {
    case 0:
    case 3:
      if (failure.empty()) {
        result.status = SdpStatus::kOptimal;
      } else {
        result.status = SdpStatus::kUnverified;
        result.message = "CSDP code " + std::to_string(out.code) + " but " + failure;
      }
      break;
    case 2:
      result.status = SdpStatus::kInfeasible;
      result.message = "CSDP certified the LMI infeasible (code 2)";
      break;
    case 1:
      result.status = SdpStatus::kUnbounded;
      result.message = "CSDP: objective unbounded below on the LMI (code 1)";
      break;
    default:
      result.status = SdpStatus::kNumericalFailure;
      result.message = "CSDP failed with code " + std::to_string(out.code) +
                       (failure.empty() ? " (last iterate satisfies the LMI)" : "; " + failure);
      break;
  }
  return result;
}

}  // namespace

const char* ToString(SdpStatus status) { return NameIn(kSdpStatusNames, status); }

std::string ValidateForCsdp(const VectorizedLmi& problem, const SdpOptions& options) {
  const int m = problem.num_unknowns;
  if (m <= 0) return "the problem has no unknowns (CSDP needs m > 0)";
  if (problem.blocks.empty()) return "the problem has no LMI blocks";
  if (problem.objective.size() != m) return "objective has the wrong length";
  if (!problem.objective.allFinite()) return "objective is not finite";
  std::vector<int> uses(m, 0);
  Eigen::Index rows = 0;
  for (const VectorizedBlock& b : problem.blocks) {
    if (b.size <= 0) return "block '" + b.name + "' has size <= 0";
    if (b.constant.rows() != b.size || b.constant.cols() != b.size)
      return "block '" + b.name + "' constant has the wrong size";
    if (!b.constant.allFinite()) return "block '" + b.name + "' constant is not finite";
    if (!(b.constant - b.constant.transpose()).isZero(0.0))
      return "block '" + b.name + "' constant is not exactly symmetric";
    if (!std::isfinite(b.margin) || b.margin < 0.0)
      return "block '" + b.name + "' margin must be finite and >= 0";
    for (std::size_t e = 0; e < b.entries.size(); ++e) {
      const VectorizedBlock::Entry& x = b.entries[e];
      if (x.unknown < 0 || x.unknown >= m)
        return "block '" + b.name + "': unknown index out of range";
      if (x.row < 0 || x.col < 0 || x.row >= b.size || x.col >= b.size)
        return "block '" + b.name + "': entry index out of range";
      if (x.row > x.col)
        return "block '" + b.name + "': entry below the diagonal (CSDP takes the upper triangle)";
      if (!std::isfinite(x.value)) return "block '" + b.name + "': non-finite entry";
      if (e > 0) {
        const VectorizedBlock::Entry& p = b.entries[e - 1];
        const bool ordered = p.unknown < x.unknown ||
                             (p.unknown == x.unknown &&
                              (p.col < x.col || (p.col == x.col && p.row < x.row)));
        if (!ordered) {
          const bool duplicate = p.unknown == x.unknown && p.row == x.row && p.col == x.col;
          return "block '" + b.name + "': " +
                 (duplicate ? "duplicate entry" : "entries not sorted") + " for unknown " +
                 (x.unknown < static_cast<int>(problem.unknown_names.size())
                      ? problem.unknown_names[x.unknown]
                      : std::to_string(x.unknown));
        }
      }
      ++uses[x.unknown];
    }
    rows += b.size * (b.size + 1) / 2;
  }
  for (int i = 0; i < m; ++i) {
    if (uses[i] == 0) {
      const std::string name = i < static_cast<int>(problem.unknown_names.size())
                                   ? problem.unknown_names[i]
                                   : std::to_string(i);
      return "unknown '" + name + "' appears in no LMI block (CSDP would exit)";
    }
  }
  if (options.check_linear_independence) {
    // Gram matrix of the F_i in the trace inner product: off-diagonal entries count twice.
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::Index offset = 0;
    for (const VectorizedBlock& b : problem.blocks) {
      for (const VectorizedBlock::Entry& x : b.entries) {
        const Eigen::Index row = offset + static_cast<Eigen::Index>(x.col) * (x.col + 1) / 2 + x.row;
        triplets.emplace_back(row, x.unknown, x.row == x.col ? x.value : std::sqrt(2.0) * x.value);
      }
      offset += b.size * (b.size + 1) / 2;
    }
    Eigen::SparseMatrix<double> M(rows, m);
    M.setFromTriplets(triplets.begin(), triplets.end());
    const MatrixXd gram = MatrixXd(M.transpose() * M);
    // Scale invariance: normalise by the column norms first.
    const VectorXd d = gram.diagonal().cwiseSqrt().cwiseInverse();
    const MatrixXd normalised = d.asDiagonal() * gram * d.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(normalised, Eigen::EigenvaluesOnly);
    if (eig.info() != Eigen::Success || eig.eigenvalues()(0) < options.independence_tolerance) {
      return "the coefficient matrices F_i are linearly dependent (smallest normalised Gram "
             "eigenvalue " +
             std::to_string(eig.eigenvalues()(0)) + "): some unknowns are redundant";
    }
  }
  return "";
}

SdpResult SolveVectorizedLmi(const VectorizedLmi& problem, const SdpOptions& options) {
  if (problem.objective.size() != problem.num_unknowns) {
    SdpResult result;
    result.status = SdpStatus::kInvalidProblem;
    result.message = "objective has the wrong length";
    return result;
  }
  const BlockEvaluator evaluate = [&problem](int b, const VectorXd& y) {
    const VectorizedBlock& vb = problem.blocks[b];
    MatrixXd F = vb.constant;
    for (const VectorizedBlock::Entry& e : vb.entries) {
      F(e.row, e.col) += y(e.unknown) * e.value;
      if (e.row != e.col) F(e.col, e.row) += y(e.unknown) * e.value;
    }
    return F;
  };
  return Solve(
      problem, evaluate,
      [&problem](const VectorXd& y) {
        return problem.objective_constant + problem.objective.dot(y);
      },
      options);
}

SdpResult SolveLmi(const LmiProblem& problem, const SdpOptions& options) {
  const VectorizedLmi vectorized = problem.Vectorize();
  return Solve(
      vectorized, [&problem](int b, const VectorXd& y) { return problem.EvaluateBlock(b, y); },
      [&problem](const VectorXd& y) { return problem.EvaluateObjective(y); }, options);
}

}  // namespace shc::control
