#include "engine/planning/path.h"

#include <algorithm>
#include <limits>

#include "engine/common/check.h"

namespace shc::planning {

Polyline::Polyline(std::vector<Vector3d> nodes) : nodes_(std::move(nodes)) {
  SHC_CHECK(nodes_.size() >= 2) << "a path needs at least two nodes, got " << nodes_.size();
  cumulative_.push_back(0.0);
  for (std::size_t k = 1; k < nodes_.size(); ++k) {
    SHC_CHECK(nodes_[k].allFinite()) << "path node " << k << " is not finite";
    const double length = (nodes_[k] - nodes_[k - 1]).norm();
    SHC_CHECK(length > 0.0) << "path nodes " << k - 1 << " and " << k << " coincide";
    cumulative_.push_back(cumulative_.back() + length);
  }
}

int Polyline::SegmentAt(double s) const {
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const int k = static_cast<int>(it - cumulative_.begin()) - 1;
  return std::clamp(k, 0, num_segments() - 1);
}

Vector3d Polyline::PointAt(double s) const {
  s = std::clamp(s, 0.0, Length());
  const int k = SegmentAt(s);
  const double t = (s - cumulative_[k]) / (cumulative_[k + 1] - cumulative_[k]);
  return nodes_[k] + t * (nodes_[k + 1] - nodes_[k]);
}

Vector3d Polyline::Tangent(int segment) const {
  SHC_CHECK(segment >= 0 && segment < num_segments()) << "segment out of range";
  return (nodes_[segment + 1] - nodes_[segment]).normalized();
}

double Polyline::Project(const Vector3d& point) const {
  double best_s = 0.0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < num_segments(); ++k) {
    const Vector3d d = nodes_[k + 1] - nodes_[k];
    const double t = std::clamp((point - nodes_[k]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (nodes_[k] + t * d - point).squaredNorm();
    if (dist < best_d) {
      best_d = dist;
      best_s = cumulative_[k] + t * (cumulative_[k + 1] - cumulative_[k]);
    }
  }
  return best_s;
}

}  // namespace shc::planning
