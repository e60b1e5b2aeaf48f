// gust_ros2_bridge's configuration (config/ros2_bridge.yaml documents every key), loaded
// strictly: unknown keys are rejected, every value is checked with a message naming the
// key, the value and the rule.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "gust/core/config.hpp"
#include "gust/core/time.hpp"

namespace gust::ros2_bridge {

// Where a depth cloud's sensor pose comes from: the bridge's own ROS odometry input
// (the VIO that feeds pose_measurement), or Gust's fused `odometry` (gust_force_estimator).
enum class CloudPoseSource { kRosOdometry, kGustOdometry };

struct Ros2BridgeConfig {
  // Frames (frames.hpp). Gust's world and body frames under their ROS 2 names: outputs carry
  // them, inputs must (a sample in another frame is dropped and counted).
  std::string world_frame_id = "map";
  std::string body_frame_id = "base_link";

  // ROS 2 topic names (absolute, "/a/b"; "" turns that input or output off).
  std::string point_cloud_topic = "/camera/depth/color/points";  // sensor_msgs/PointCloud2 in
  std::string imu_topic = "/imu";                                // sensor_msgs/Imu in
  std::string odometry_topic = "/vio/odometry";                  // nav_msgs/Odometry in
  std::string goal_topic = "/goal_pose";                         // geometry_msgs/PoseStamped in
  std::string path_topic = "/gust/reference_path";               // nav_msgs/Path out
  std::string markers_topic = "/gust/markers";                   // visualization_msgs/MarkerArray out

  // Depth camera (key `camera`).
  std::string camera_frame_id = "camera_depth_optical_frame";  // the clouds' frame_id
  bool camera_optical = true;  // points in an optical frame (z forward, x right, y down); false: x forward
  // The camera's forward-looking sensor frame (x forward) in the body frame.
  Eigen::Vector3d camera_position_in_body = Eigen::Vector3d(0.1, 0, 0);                  // m
  Eigen::Quaterniond camera_orientation_in_body = Eigen::Quaterniond::Identity();        // [w, x, y, z]
  CloudPoseSource cloud_pose_source = CloudPoseSource::kRosOdometry;
  TimeNs max_pose_gap = 100 * kNsPerMs;  // s in YAML: how far a cloud stamp may be from the poses around it

  // IMU (key `imu`): its frame_id and its axes in the body frame (rotation only: the lever
  // arm's centripetal term is not modelled).
  std::string imu_frame_id = "base_link";
  Eigen::Quaterniond imu_orientation_in_body = Eigen::Quaterniond::Identity();

  // VIO odometry (key `odometry`): sigmas used when its covariance says "unknown".
  double default_position_sigma = 0.02;  // m
  double default_attitude_sigma = 0.02;  // rad

  // Goals (key `goal`).
  bool goal_use_yaw = true;
  double goal_tolerance = 0.0;  // m, 0: the planner's default
  uint32_t first_goal_id = 1;   // ids of forwarded goals count up from here

  // Markers (key `markers`).
  double line_width = 0.03;             // m, polytope edges and the prediction line
  double polytope_clip_half_extent = 25.0;  // m, a box around each polytope's seed bounds what is drawn

  static Ros2BridgeConfig load(const ConfigNode& root);
};

// Empty when `name` is "" or an absolute ROS 2 topic name ("/" then tokens of letters,
// digits and '_', not starting with a digit, separated by single '/'); else why not.
std::string ros_topic_problem(const std::string& name);

}  // namespace gust::ros2_bridge
