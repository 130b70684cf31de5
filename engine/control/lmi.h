#pragma once
/// @file
/// A small builder for linear matrix inequalities (LMIs) in the unknowns y in R^m:
///
///     minimise  c'y   subject to   F_b(y) = F_b0 + sum_i y_i F_bi  >=  margin_b I,  b = 1..nb,
///
/// where each block F_b is written ONCE, with Eigen, as a function of the matrix-valued
/// unknowns (exactly as in the paper), and the affine data (F_b0, F_bi) are obtained by
/// evaluating it at y = 0 and at every unit vector e_i:  F_bi = F_b(e_i) - F_b(0)
/// (docs/lmi.md §8.3). The block functions must therefore be affine in
/// the unknowns; Vectorize() checks this at a random point and rejects non-affine blocks.
///
/// Unknowns are registered as SymVar (n(n+1)/2 entries, upper triangle column by column),
/// FullVar (rows*cols, column-major), DiagVar (n) or ScalarVar (1). Solve with csdp_backend.h.
///
/// Thread-safety: an LmiProblem is a plain value; distinct problems may be built concurrently.

#include <functional>
#include <string>
#include <vector>

#include "engine/common/eigen_types.h"

namespace shc::control {

/// Handles to the unknowns (index ranges into y). Cheap values.
struct SymVar { int offset = 0; int n = 0; };
struct FullVar { int offset = 0; int rows = 0; int cols = 0; };
struct DiagVar { int offset = 0; int n = 0; };
struct ScalarVar { int offset = 0; };

/// Values of the unknowns for one y: turns handles into Eigen matrices.
class LmiValues {
 public:
  explicit LmiValues(const VectorXd& y) : y_(y) {}
  MatrixXd operator()(const SymVar& v) const;     ///< n x n symmetric.
  MatrixXd operator()(const FullVar& v) const;    ///< rows x cols.
  MatrixXd operator()(const DiagVar& v) const;    ///< n x n diagonal.
  double operator()(const ScalarVar& v) const;
  const VectorXd& y() const { return y_; }

 private:
  const VectorXd& y_;
};

/// A block as a function of the unknowns; must return a symmetric size x size matrix that is
/// affine in y.
using LmiBlockFunction = std::function<MatrixXd(const LmiValues&)>;
/// The objective (minimised) as an affine function of the unknowns.
using LmiObjectiveFunction = std::function<double(const LmiValues&)>;

/// One block of the vectorised problem: F(y) = constant + sum_i y_i coefficient[i].
struct VectorizedBlock {
  std::string name;
  int size = 0;
  double margin = 0.0;                    ///< required:  F(y) - margin I >= 0.
  MatrixXd constant;                      ///< F_b0 (symmetric).
  /// Upper-triangle non-zeros of F_bi, as (unknown index, row, col, value), row <= col,
  /// sorted by unknown then column then row, no duplicates.
  struct Entry { int unknown; int row; int col; double value; };
  std::vector<Entry> entries;
};

/// The problem in the standard form every SDP backend takes.
struct VectorizedLmi {
  int num_unknowns = 0;
  VectorXd objective;                     ///< c (length m).
  double objective_constant = 0.0;        ///< objective(0).
  std::vector<VectorizedBlock> blocks;
  std::vector<std::string> unknown_names; ///< "W(2,3)", "eta", ... for messages.
};

/// Registry of unknowns plus the list of LMI blocks.
class LmiProblem {
 public:
  SymVar AddSymmetric(const std::string& name, int n);
  FullVar AddFull(const std::string& name, int rows, int cols);
  DiagVar AddDiagonal(const std::string& name, int n);
  ScalarVar AddScalar(const std::string& name);

  /// Adds the constraint F(y) >= margin * I (size x size). margin > 0 makes it strict.
  void AddLmi(const std::string& name, int size, LmiBlockFunction block, double margin = 0.0);
  /// Sets the affine objective to minimise (default: 0, a feasibility problem).
  void SetObjective(LmiObjectiveFunction objective) { objective_ = std::move(objective); }

  int num_unknowns() const { return num_unknowns_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  /// Name of the block b.
  const std::string& block_name(int b) const { return blocks_[b].name; }

  /// Evaluates block b at y (exact, not via the vectorised data).
  MatrixXd EvaluateBlock(int b, const VectorXd& y) const;
  double EvaluateObjective(const VectorXd& y) const;

  /// Builds (F_b0, F_bi, c) by m+1 evaluations. Entries |v| <= drop_tolerance * scale_b are
  /// dropped, scale_b = max(1, max |F_b0|, max |F_bi|) (round-off of the differences).
  /// @throws std::logic_error if a block has the wrong size, is not symmetric, is not
  ///   affine, or returns non-finite values (these are programming errors in the block code).
  VectorizedLmi Vectorize(double drop_tolerance = 1e-13) const;

 private:
  struct Block {
    std::string name;
    int size;
    LmiBlockFunction function;
    double margin;
  };
  int Register(const std::string& name, int count);

  int num_unknowns_ = 0;
  std::vector<std::string> unknown_names_;
  std::vector<Block> blocks_;
  LmiObjectiveFunction objective_;
};

}  // namespace shc::control
