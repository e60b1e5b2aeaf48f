#include "gust/ros2_bridge/frames.hpp"

#include <cmath>

namespace gust::ros2_bridge {

Eigen::Matrix3d optical_to_sensor() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return r;
}

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q.normalized() * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

Eigen::Quaterniond from_yaw(double yaw) { return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())); }

std::optional<double> sigma_of_block(const std::array<double, 36>& c, int first) {
  double largest = 0;
  for (int i = first; i < first + 3; ++i) {
    const double v = c[static_cast<size_t>(i * 6 + i)];
    if (!(v >= 0)) return std::nullopt;
    largest = std::max(largest, v);
  }
  if (largest == 0) return std::nullopt;
  return std::sqrt(largest);
}

bool PoseHistory::add(TimeNs stamp, const RigidTransform& pose) {
  if (!poses_.empty() && stamp <= poses_.back().first) return false;
  poses_.emplace_back(stamp, pose);
  while (poses_.size() > 2 && poses_.back().first - poses_.front().first > span_) poses_.pop_front();
  return true;
}

std::optional<RigidTransform> PoseHistory::at(TimeNs stamp, TimeNs max_gap) const {
  if (poses_.empty()) return std::nullopt;
  const auto& newest = poses_.back();
  if (stamp >= newest.first) {
    if (stamp - newest.first > max_gap) return std::nullopt;
    return newest.second;
  }
  for (size_t i = poses_.size() - 1; i > 0; --i) {
    const auto& [t1, p1] = poses_[i];
    const auto& [t0, p0] = poses_[i - 1];
    if (stamp < t0) continue;
    if (t1 - t0 > max_gap) return std::nullopt;
    const double s = static_cast<double>(stamp - t0) / static_cast<double>(t1 - t0);
    return RigidTransform{p0.translation + s * (p1.translation - p0.translation), p0.rotation.slerp(s, p1.rotation)};
  }
  return std::nullopt;
}

}  // namespace gust::ros2_bridge
