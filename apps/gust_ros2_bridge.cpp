// gust_ros2_bridge: standard ROS 2 messages on the wire <-> Gust's topics, with no ROS
// (docs/ros2.md): sensor_msgs/PointCloud2, sensor_msgs/Imu, nav_msgs/Odometry and
// geometry_msgs/PoseStamped in (depth_points, imu, pose_measurement, goal); reference_path as
// nav_msgs/Path and corridor + nmpc_prediction as visualization_msgs/MarkerArray out, for
// rviz2 and Foxglove. Topics, frames and extrinsics: config/ros2_bridge.yaml.
#include "gust/core/app.hpp"
#include "gust/ros2_bridge/ros2_bridge_component.hpp"

namespace {
void log_stream(const char* name, const gust::ros2_bridge::StreamCounters& s) {
  spdlog::info("ros2_bridge: {}: {} received, {} forwarded, {} dropped{}{}", name, s.received, s.forwarded, s.dropped,
               s.last_problem.empty() ? "" : " (last: ", s.last_problem.empty() ? "" : s.last_problem + ")");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_ros2_bridge: ROS 2 sensor, odometry and goal messages in, path and markers out (no ROS)",
               "gust_ros2_bridge"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_ros2_bridge", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::ros2_bridge::Ros2BridgeConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_ros2_bridge"));
    gust::ros2_bridge::Ros2BridgeComponent bridge(bus, config);
    spdlog::info("ros2_bridge: ROS 2 in: cloud '{}', imu '{}', odometry '{}', goal '{}'; out: path '{}', markers "
                 "'{}'; world '{}', body '{}'; Gust topics in the {} naming",
                 config.point_cloud_topic, config.imu_topic, config.odometry_topic, config.goal_topic,
                 config.path_topic, config.markers_topic, config.world_frame_id, config.body_frame_id,
                 gust::to_string(bus.options().wire));
    bus.spin(&stop);
    const auto& c = bridge.counters();
    log_stream("point clouds", c.clouds);
    log_stream("imu", c.imu);
    log_stream("odometry", c.odometry);
    log_stream("goals", c.goals);
    log_stream("paths", c.paths);
    log_stream("markers", c.markers);
    spdlog::info("ros2_bridge: {} cloud points skipped (non-finite or no return)", c.cloud_points_skipped);
    return 0;
  });
}
