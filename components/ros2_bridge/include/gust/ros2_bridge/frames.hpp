// Frames between ROS 2 (REP 103 / REP 105) and Gust, for gust_ros2_bridge. No tf: every
// transform the bridge needs is fixed configuration (config/ros2_bridge.yaml) or the latest
// vehicle pose.
//   world  Gust's world is ENU with z up, as a ROS 2 "map" / "odom" frame: positions and
//          orientations cross unchanged; the ROS frame_id is configured (world_frame_id).
//   body   Gust's body frame is FLU (x forward, y left, z up), as ROS 2's base_link.
//   camera ROS 2 depth drivers publish points in an optical frame (z forward, x right,
//          y down); Gust's depth_points are in a sensor frame looking along +x (x forward,
//          y left, z up). optical_to_sensor() is that rotation.
// Quaternions: Gust's are w-x-y-z in its IDL, ROS 2's x-y-z-w; Eigen's hold both (the
// component fills the fields by name, never by position).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <deque>
#include <optional>

#include "gust/core/time.hpp"

namespace gust::ros2_bridge {

// p_parent = rotation * p_child + translation.
struct RigidTransform {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  // (this * child): child's frame expressed in this transform's parent.
  RigidTransform operator*(const RigidTransform& child) const {
    return {rotation * child.translation + translation, (rotation * child.rotation).normalized()};
  }
};

// Rotation from the optical frame (z forward, x right, y down) to a forward-looking sensor
// frame (x forward, y left, z up): x_s = z_o, y_s = -x_o, z_s = -y_o.
Eigen::Matrix3d optical_to_sensor();

// Heading of a body -> world rotation: the yaw of its x axis about world z.
double yaw_of(const Eigen::Quaterniond& q);
Eigen::Quaterniond from_yaw(double yaw);

// 1-sigma of a 3x3 block of a row-major 6x6 covariance (geometry_msgs' 36 values; first = 0
// for position, 3 for rotation): sqrt of the largest diagonal entry. nullopt when the block's
// diagonal is all zero or has a negative entry (drivers use both for "unknown").
std::optional<double> sigma_of_block(const std::array<double, 36>& covariance, int first);

// Recent poses of the body in the world, to pose a depth cloud at its capture time.
class PoseHistory {
 public:
  explicit PoseHistory(TimeNs span = 2 * kNsPerSec) : span_(span) {}
  // Poses older than the newest by more than `span` are forgotten. A pose not newer than
  // the newest one is ignored (false).
  bool add(TimeNs stamp, const RigidTransform& world_from_body);
  // The pose at `stamp`: interpolated between the two poses around it (linear position,
  // slerp rotation) when they are at most max_gap apart; the newest one when stamp is at most
  // max_gap after it; nullopt otherwise (older than the history, a gap, or too new).
  std::optional<RigidTransform> at(TimeNs stamp, TimeNs max_gap) const;
  bool empty() const { return poses_.empty(); }

 private:
  TimeNs span_;
  std::deque<std::pair<TimeNs, RigidTransform>> poses_;
};

}  // namespace gust::ros2_bridge
