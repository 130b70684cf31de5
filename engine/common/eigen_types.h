#pragma once
/// @file
/// Fixed-size Eigen aliases used throughout the numerical modules (no heap in the loop).

#include <Eigen/Core>

namespace shc {

template <int N>
using Vector = Eigen::Matrix<double, N, 1>;
template <int R, int C>
using Matrix = Eigen::Matrix<double, R, C>;

using Vector3d = Eigen::Vector3d;
using Vector4d = Eigen::Vector4d;
using Matrix3d = Eigen::Matrix3d;
using VectorXd = Eigen::VectorXd;
using MatrixXd = Eigen::MatrixXd;

/// A named contiguous slice {start, size} of a state vector (PX4 ekf2 style).
struct Slice {
  int start;
  int size;
  constexpr int end() const { return start + size; }
};

}  // namespace shc
