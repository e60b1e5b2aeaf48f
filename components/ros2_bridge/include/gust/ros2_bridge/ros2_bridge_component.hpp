// Ros2BridgeComponent: the gust_ros2_bridge process. Standard ROS 2 messages in and out
// (ros2_messages.hpp; their topics are always ROS 2 topics, "rt/<name>" on the wire), Gust's
// topics on the other side (in whichever wire naming the process runs, --wire). Frames
// (frames.hpp) and stamps (ros_time.hpp) are converted here and nowhere else.
//
// In (ROS 2 -> Gust), every sample checked first: a stamp with nanosec >= 1e9, a frame_id
// other than the configured one, a non-finite value or a zero quaternion is dropped and
// counted (counters(), with the last reason, warned at most once a second):
//   sensor_msgs/PointCloud2 (topics.point_cloud, frame camera.frame_id) -> depth_points
//     (msg::PointCloud): the layout is checked by xyz_layout (point_cloud2.hpp: a wrong
//     layout or size is dropped), x y z are read in either byte order, points with a
//     non-finite coordinate or at the origin (no return) are skipped and counted, and the
//     rest rotated from the optical frame into Gust's forward-looking sensor frame
//     (camera.optical). The sensor pose Gust's depth_points carry is
//       world_from_body(cloud stamp) * body_from_sensor (camera.position/orientation_in_body),
//     world_from_body interpolated in the recent vehicle poses: the ROS odometry input's
//     (camera.pose_source ros_odometry) or Gust's fused `odometry` (gust_odometry). A cloud
//     with no pose within camera.max_pose_gap_s of its stamp is dropped and counted. No tf.
//     width/height are kept when no point was skipped, else 0 (unorganised).
//   sensor_msgs/Imu (topics.imu, frame imu.frame_id) -> imu: angular velocity and linear
//     acceleration (a specific force, as ROS 2 drivers report it) rotated into the body frame
//     by imu.orientation_in_body. Orientation and covariances are not used.
//   nav_msgs/Odometry (topics.odometry, frame world_frame_id, child body_frame_id) ->
//     pose_measurement: pose as is (ENU world, FLU body), position_sigma / attitude_sigma
//     the sqrt of the largest diagonal entry of the pose covariance's position / rotation
//     block, or odometry.default_* when the block is all zero or negative (unknown).
//   geometry_msgs/PoseStamped (topics.goal, frame world_frame_id) -> goal: position, yaw of
//     the orientation (used when goal.use_yaw), tolerance goal.tolerance, ids counting up
//     from goal.first_id; the stamp is the ROS stamp (the bus time when it is 0).
// Out (Gust -> ROS 2), frame_id world_frame_id, stamps exact to the ns:
//   reference_path -> nav_msgs/Path (topics.path): one PoseStamped per sample, stamped
//     with the sample's time, oriented by its yaw. A path with a non-finite sample or a
//     stamp ROS 2 cannot carry is dropped and counted.
//   corridor + nmpc_prediction -> visualization_msgs/MarkerArray (topics.markers), on each
//     of them: a DELETEALL, then namespace "gust/corridor" (one LINE_LIST of its edges per
//     polytope, clipped to markers.polytope_clip_half_extent around its seed), "gust/safe_
//     ellipsoids" (one SPHERE per prediction stage, scaled and rotated to the stage's safe
//     ellipsoid) and "gust/prediction" (a LINE_STRIP through the stage positions). A
//     polytope or ellipsoid that cannot be drawn (non-finite, not positive semi-definite)
//     is left out and counted in markers.dropped.
// Handlers never throw.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "gust/core/bus.hpp"
#include "gust/core/log.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/ros2_bridge/bridge_config.hpp"
#include "gust/ros2_bridge/frames.hpp"
#include "gust/ros2_bridge/ros2_messages.hpp"

namespace gust::ros2_bridge {

struct StreamCounters {
  uint64_t received = 0;
  uint64_t forwarded = 0;
  uint64_t dropped = 0;
  std::string last_problem;  // why the last one was dropped
};

struct Ros2BridgeCounters {
  StreamCounters clouds, imu, odometry, goals;  // ROS 2 -> Gust
  StreamCounters gust_odometry;                 // Gust odometry poses for clouds (pose_source gust_odometry)
  StreamCounters paths, markers;                // Gust -> ROS 2 (markers: corridors + predictions received)
  uint64_t cloud_points_skipped = 0;            // non-finite or no-return points left out of forwarded clouds
};

class Ros2BridgeComponent {
 public:
  Ros2BridgeComponent(Bus& bus, const Ros2BridgeConfig& config);

  const Ros2BridgeCounters& counters() const { return counters_; }

 private:
  void on_cloud(const sensor_msgs::msg::dds_::PointCloud2_& m);
  void on_imu(const sensor_msgs::msg::dds_::Imu_& m);
  void on_odometry(const nav_msgs::msg::dds_::Odometry_& m);
  void on_goal(const geometry_msgs::msg::dds_::PoseStamped_& m);
  void on_gust_odometry(const msg::Odometry& m);
  void on_path(const msg::ReferencePath& m);
  void on_corridor(const msg::Corridor& m);
  void on_prediction(const msg::NmpcPrediction& m);
  void publish_markers(TimeNs stamp);
  // Counts the drop and warns (rate-limited); always false, for `return drop(...)`.
  bool drop(StreamCounters* s, const char* stream, const std::string& why);
  // The ROS header's stamp in ns, or the reason it is refused (frame or stamp).
  std::optional<TimeNs> checked_stamp(const std_msgs::msg::dds_::Header_& h, const std::string& frame,
                                      std::string* problem) const;
  bool ros_header(TimeNs stamp, std_msgs::msg::dds_::Header_* h) const;

  Bus& bus_;
  Ros2BridgeConfig config_;
  RigidTransform body_from_sensor_;
  Eigen::Matrix3f cloud_to_sensor_;
  PoseHistory poses_;

  Publisher<msg::PointCloud> cloud_pub_;
  Publisher<msg::Imu> imu_pub_;
  Publisher<msg::PoseMeasurement> pose_pub_;
  Publisher<msg::Goal> goal_pub_;
  Publisher<nav_msgs::msg::dds_::Path_> path_pub_;
  Publisher<visualization_msgs::msg::dds_::MarkerArray_> markers_pub_;

  std::optional<msg::Corridor> corridor_;
  std::optional<msg::NmpcPrediction> prediction_;
  uint32_t next_goal_id_;
  uint32_t cloud_seq_ = 0, imu_seq_ = 0, pose_seq_ = 0, goal_seq_ = 0;
  Ros2BridgeCounters counters_;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::ros2_bridge
