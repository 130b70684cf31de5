#include "engine/control/lmi.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/common/check.h"

namespace shc::control {

MatrixXd LmiValues::operator()(const SymVar& v) const {
  MatrixXd M(v.n, v.n);
  int k = v.offset;
  for (int j = 0; j < v.n; ++j) {
    for (int i = 0; i <= j; ++i) {
      M(i, j) = y_(k);
      M(j, i) = y_(k);
      ++k;
    }
  }
  return M;
}

MatrixXd LmiValues::operator()(const FullVar& v) const {
  return Eigen::Map<const MatrixXd>(y_.data() + v.offset, v.rows, v.cols);
}

MatrixXd LmiValues::operator()(const DiagVar& v) const {
  return y_.segment(v.offset, v.n).asDiagonal();
}

double LmiValues::operator()(const ScalarVar& v) const { return y_(v.offset); }

int LmiProblem::Register(const std::string& name, int count) {
  SHC_CHECK(count > 0) << "unknown '" << name << "' must have at least one entry";
  const int offset = num_unknowns_;
  num_unknowns_ += count;
  unknown_names_.reserve(num_unknowns_);
  return offset;
}

SymVar LmiProblem::AddSymmetric(const std::string& name, int n) {
  const int offset = Register(name, n * (n + 1) / 2);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i <= j; ++i)
      unknown_names_.push_back(name + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
  return {offset, n};
}

FullVar LmiProblem::AddFull(const std::string& name, int rows, int cols) {
  const int offset = Register(name, rows * cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i)
      unknown_names_.push_back(name + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
  return {offset, rows, cols};
}

DiagVar LmiProblem::AddDiagonal(const std::string& name, int n) {
  const int offset = Register(name, n);
  for (int i = 0; i < n; ++i) unknown_names_.push_back(name + "(" + std::to_string(i) + ")");
  return {offset, n};
}

ScalarVar LmiProblem::AddScalar(const std::string& name) {
  const int offset = Register(name, 1);
  unknown_names_.push_back(name);
  return {offset};
}

void LmiProblem::AddLmi(const std::string& name, int size, LmiBlockFunction block,
                        double margin) {
  SHC_CHECK(size > 0) << "LMI block '" << name << "' must have size > 0";
  SHC_CHECK(block != nullptr) << "LMI block '" << name << "' has no function";
  SHC_CHECK(std::isfinite(margin) && margin >= 0.0) << "LMI block '" << name
                                                    << "' margin must be >= 0, got " << margin;
  blocks_.push_back({name, size, std::move(block), margin});
}

MatrixXd LmiProblem::EvaluateBlock(int b, const VectorXd& y) const {
  SHC_CHECK(b >= 0 && b < num_blocks()) << "block index " << b << " out of range";
  SHC_CHECK(y.size() == num_unknowns_) << "y has " << y.size() << " entries, expected "
                                       << num_unknowns_;
  const LmiValues values(y);
  MatrixXd F = blocks_[b].function(values);
  SHC_CHECK(F.rows() == blocks_[b].size && F.cols() == blocks_[b].size)
      << "LMI block '" << blocks_[b].name << "' returned " << F.rows() << "x" << F.cols()
      << ", declared " << blocks_[b].size;
  return F;
}

double LmiProblem::EvaluateObjective(const VectorXd& y) const {
  if (!objective_) return 0.0;
  const LmiValues values(y);
  return objective_(values);
}

VectorizedLmi LmiProblem::Vectorize(double drop_tolerance) const {
  const int m = num_unknowns_;
  VectorizedLmi out;
  out.num_unknowns = m;
  out.unknown_names = unknown_names_;
  out.objective = VectorXd::Zero(m);
  VectorXd y = VectorXd::Zero(m);
  out.objective_constant = EvaluateObjective(y);
  for (int i = 0; i < m; ++i) {
    y(i) = 1.0;
    out.objective(i) = EvaluateObjective(y) - out.objective_constant;
    y(i) = 0.0;
  }
  SHC_CHECK(out.objective.allFinite() && std::isfinite(out.objective_constant))
      << "objective is not finite";

  // A fixed, well-spread test point for the affinity check (no random generator needed).
  VectorXd probe(m);
  for (int i = 0; i < m; ++i) probe(i) = std::sin(1.0 + 0.7 * i);

  for (int b = 0; b < num_blocks(); ++b) {
    const Block& block = blocks_[b];
    VectorizedBlock vb;
    vb.name = block.name;
    vb.size = block.size;
    vb.margin = block.margin;
    vb.constant = EvaluateBlock(b, y);
    SHC_CHECK(vb.constant.allFinite()) << "LMI block '" << block.name << "' is not finite";
    double scale = std::max(1.0, vb.constant.cwiseAbs().maxCoeff());
    SHC_CHECK((vb.constant - vb.constant.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale)
        << "LMI block '" << block.name << "' is not symmetric";
    std::vector<MatrixXd> coefficients(m);
    for (int i = 0; i < m; ++i) {
      y(i) = 1.0;
      coefficients[i] = EvaluateBlock(b, y) - vb.constant;
      y(i) = 0.0;
      SHC_CHECK(coefficients[i].allFinite()) << "LMI block '" << block.name
                                             << "' is not finite at unit vector " << i;
      scale = std::max(scale, coefficients[i].cwiseAbs().maxCoeff());
    }
    const double drop = drop_tolerance * scale;
    // Affinity and symmetry check at the probe point.
    MatrixXd reconstructed = vb.constant;
    for (int i = 0; i < m; ++i) reconstructed += probe(i) * coefficients[i];
    const MatrixXd direct = EvaluateBlock(b, probe);
    SHC_CHECK((direct - reconstructed).cwiseAbs().maxCoeff() <= 1e-9 * scale * (1.0 + m))
        << "LMI block '" << block.name << "' is not affine in the unknowns";
    SHC_CHECK((direct - direct.transpose()).cwiseAbs().maxCoeff() <= 1e-10 * scale * (1.0 + m))
        << "LMI block '" << block.name << "' is not symmetric in the unknowns";
    for (int i = 0; i < m; ++i) {
      const MatrixXd& Fi = coefficients[i];
      for (int c = 0; c < block.size; ++c) {
        for (int r = 0; r <= c; ++r) {
          const double v = 0.5 * (Fi(r, c) + Fi(c, r));
          if (std::abs(v) > drop) vb.entries.push_back({i, r, c, v});
        }
      }
    }
    // Exactly symmetric constant (CSDP compares C(i,j) == C(j,i) bitwise).
    vb.constant = (0.5 * (vb.constant + vb.constant.transpose())).eval();
    out.blocks.push_back(std::move(vb));
  }
  return out;
}

}  // namespace shc::control
