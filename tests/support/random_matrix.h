#pragma once
/// @file
/// Seeded random matrices for tests: entries i.i.d. standard normal from a RandomStream, filled
/// column by column (the order the control tests' seeds were chosen with).

#include "engine/common/eigen_types.h"
#include "engine/common/random.h"

namespace shc::test {

/// A rows x cols matrix of N(0, 1) draws of `rng`, column-major.
inline MatrixXd RandomMatrix(RandomStream& rng, int rows, int cols) {
  MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) M(i, j) = rng.Normal();
  return M;
}

}  // namespace shc::test
