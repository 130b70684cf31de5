#pragma once
/// @file
/// A feasible path as a polyline of nodes L0 ... Ln (seed §5.2, Fig. 3), parametrised by arc
/// length s in [0, Length()]: p(s) = L_k + (s - s_k) (L_{k+1} - L_k) / |L_{k+1} - L_k| on
/// segment k, s_k the cumulative length at node k.
///
/// Thread-safety: an immutable value after construction.

#include <vector>

#include "engine/common/eigen_types.h"

namespace shc::planning {

class Polyline {
 public:
  /// At least two nodes; consecutive nodes must differ. @throws std::logic_error otherwise.
  explicit Polyline(std::vector<Vector3d> nodes);

  const std::vector<Vector3d>& nodes() const { return nodes_; }
  int num_segments() const { return static_cast<int>(nodes_.size()) - 1; }
  double Length() const { return cumulative_.back(); }
  /// Arc length at node k.
  double NodeParameter(int k) const { return cumulative_[k]; }
  /// Segment containing s (the later one at a node, the last one at the end).
  int SegmentAt(double s) const;
  /// p(s), s clamped to [0, Length()].
  Vector3d PointAt(double s) const;
  /// Unit tangent of segment k.
  Vector3d Tangent(int segment) const;
  /// Arc length of the closest point of the path to `point`.
  double Project(const Vector3d& point) const;
  const Vector3d& goal() const { return nodes_.back(); }

 private:
  std::vector<Vector3d> nodes_;
  std::vector<double> cumulative_;
};

}  // namespace shc::planning
