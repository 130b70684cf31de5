#pragma once
// Test helpers: matrix comparison that prints both operands on failure.

#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace shc::test {

enum class Tolerance { kAbsolute, kRelative };

/// Passes when max |a − b| ≤ tol (absolute) or ≤ tol · max(1, max |b|) (relative).
template <class A, class B>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                           double tol, Tolerance kind = Tolerance::kAbsolute) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size " << a.rows() << "x" << a.cols() << " vs " << b.rows()
                                         << "x" << b.cols();
  }
  const double err = (a.derived().template cast<double>() - b.derived().template cast<double>()).cwiseAbs().maxCoeff();
  const double scale = kind == Tolerance::kRelative ? std::max(1.0, b.derived().cwiseAbs().maxCoeff()) : 1.0;
  if (err <= tol * scale) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "max difference " << err << " > " << tol * scale << "\nfirst:\n" << a << "\nsecond:\n" << b;
  return ::testing::AssertionFailure() << s.str();
}

/// Path of a file in the source tree.
inline std::string SourcePath(const std::string& relative) { return std::string(SHC_SOURCE_DIR) + "/" + relative; }

}  // namespace shc::test
