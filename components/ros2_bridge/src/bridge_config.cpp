#include "gust/ros2_bridge/bridge_config.hpp"

#include <cctype>
#include <cmath>
#include <vector>

#include "gust/core/validate.hpp"

namespace gust::ros2_bridge {

std::string ros_topic_problem(const std::string& name) {
  if (name.empty()) return {};
  if (name.front() != '/') return "must be absolute (start with '/'), or \"\" for off";
  if (name.size() == 1) return "names no topic";
  size_t token_start = 1;
  for (size_t i = 1; i <= name.size(); ++i) {
    if (i < name.size() && name[i] != '/') {
      const unsigned char c = static_cast<unsigned char>(name[i]);
      if (!std::isalnum(c) && c != '_') return std::string("has '") + name[i] + "': only letters, digits, '_' and '/'";
      if (i == token_start && std::isdigit(c)) return "has a part starting with a digit";
      continue;
    }
    if (i == token_start) return "has an empty part ('//' or a trailing '/')";
    token_start = i + 1;
  }
  return {};
}

namespace {

std::string topic(const ConfigNode& node, const std::string& key, const std::string& fallback) {
  const std::string value = node.get<std::string>(key, fallback);
  const std::string problem = ros_topic_problem(value);
  if (!problem.empty()) node.fail(key, "'" + value + "' " + problem);
  return value;
}

std::string frame(const ConfigNode& node, const std::string& key, const std::string& fallback) {
  const std::string value = node.get<std::string>(key, fallback);
  if (value.empty()) node.fail(key, "must name a frame (empty)");
  return value;
}

// [w, x, y, z], unit length within 1e-6.
Eigen::Quaterniond quaternion(const ConfigNode& node, const std::string& key, const Eigen::Quaterniond& fallback) {
  const std::vector<double> v =
      node.get<std::vector<double>>(key, {fallback.w(), fallback.x(), fallback.y(), fallback.z()});
  if (v.size() != 4) node.fail(key, "must be [w, x, y, z] (4 numbers), got " + std::to_string(v.size()));
  const Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
  if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-6)
    node.fail(key, "norm " + validate::num(q.norm()) + " must be 1 (a unit quaternion [w, x, y, z])");
  return q;
}

}  // namespace

Ros2BridgeConfig Ros2BridgeConfig::load(const ConfigNode& root) {
  Ros2BridgeConfig c;
  c.world_frame_id = frame(root, "world_frame_id", c.world_frame_id);
  c.body_frame_id = frame(root, "body_frame_id", c.body_frame_id);

  const ConfigNode topics = root.child("topics");
  c.point_cloud_topic = topic(topics, "point_cloud", c.point_cloud_topic);
  c.imu_topic = topic(topics, "imu", c.imu_topic);
  c.odometry_topic = topic(topics, "odometry", c.odometry_topic);
  c.goal_topic = topic(topics, "goal", c.goal_topic);
  c.path_topic = topic(topics, "path", c.path_topic);
  c.markers_topic = topic(topics, "markers", c.markers_topic);

  const ConfigNode camera = root.child("camera");
  c.camera_frame_id = frame(camera, "frame_id", c.camera_frame_id);
  c.camera_optical = camera.get<bool>("optical", c.camera_optical);
  c.camera_position_in_body = camera.get<Eigen::Vector3d>("position_in_body", c.camera_position_in_body);
  if (!c.camera_position_in_body.allFinite() || c.camera_position_in_body.norm() > 10)
    camera.fail("position_in_body", "must be finite and within 10 m of the body origin");
  c.camera_orientation_in_body = quaternion(camera, "orientation_in_body", c.camera_orientation_in_body);
  const std::string source = camera.get<std::string>("pose_source", "ros_odometry", one_of({"ros_odometry", "gust_odometry"}));
  c.cloud_pose_source = source == "gust_odometry" ? CloudPoseSource::kGustOdometry : CloudPoseSource::kRosOdometry;
  const double gap = camera.get<double>("max_pose_gap_s", to_sec(c.max_pose_gap));
  if (!validate::in_open_lo(gap, 0.0, 1.0)) camera.fail("max_pose_gap_s", validate::num(gap) + " must be in (0, 1] s");
  c.max_pose_gap = from_sec(gap);
  if (source == "ros_odometry" && !c.point_cloud_topic.empty() && c.odometry_topic.empty())
    camera.fail("pose_source", "ros_odometry needs topics.odometry (it is off); use gust_odometry");

  const ConfigNode imu = root.child("imu");
  c.imu_frame_id = frame(imu, "frame_id", c.imu_frame_id);
  c.imu_orientation_in_body = quaternion(imu, "orientation_in_body", c.imu_orientation_in_body);

  const ConfigNode odometry = root.child("odometry");
  c.default_position_sigma = odometry.get<double>("default_position_sigma", c.default_position_sigma);
  if (!validate::in_open_lo(c.default_position_sigma, 0.0, 10.0))
    odometry.fail("default_position_sigma", validate::num(c.default_position_sigma) + " must be in (0, 10] m");
  c.default_attitude_sigma = odometry.get<double>("default_attitude_sigma", c.default_attitude_sigma);
  if (!validate::in_open_lo(c.default_attitude_sigma, 0.0, 3.2))
    odometry.fail("default_attitude_sigma", validate::num(c.default_attitude_sigma) + " must be in (0, 3.2] rad");

  const ConfigNode goal = root.child("goal");
  c.goal_use_yaw = goal.get<bool>("use_yaw", c.goal_use_yaw);
  c.goal_tolerance = goal.get<double>("tolerance", c.goal_tolerance);
  if (!validate::in(c.goal_tolerance, 0.0, 10.0))
    goal.fail("tolerance", validate::num(c.goal_tolerance) + " must be in [0, 10] m");
  c.first_goal_id = goal.get<uint32_t>("first_id", c.first_goal_id);

  const ConfigNode markers = root.child("markers");
  c.line_width = markers.get<double>("line_width", c.line_width);
  if (!validate::in_open_lo(c.line_width, 0.0, 1.0))
    markers.fail("line_width", validate::num(c.line_width) + " must be in (0, 1] m");
  c.polytope_clip_half_extent = markers.get<double>("polytope_clip_half_extent", c.polytope_clip_half_extent);
  if (!validate::in_open_lo(c.polytope_clip_half_extent, 0.0, 500.0))
    markers.fail("polytope_clip_half_extent",
                 validate::num(c.polytope_clip_half_extent) + " must be in (0, 500] m");
  return c;
}

}  // namespace gust::ros2_bridge
