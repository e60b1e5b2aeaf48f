// Ros2BridgeComponent on a LockstepBus: every mapped message field by field, frames and
// stamps included (a known pose arrives as the right pose, stamps exact to the ns), and
// every kind of bad input dropped and counted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "gust/core/lockstep_bus.hpp"
#include "gust/ros2_bridge/ros2_bridge_component.hpp"
#include "gust/ros2_bridge/ros_time.hpp"

namespace gust::ros2_bridge {
namespace {

constexpr TimeNs kStamp = 1'766'050'000'123'456'789;  // a wall-clock stamp, odd nanoseconds
constexpr double kPi = 3.14159265358979323846;

std_msgs::msg::dds_::Header_ header(TimeNs t, const std::string& frame) {
  std_msgs::msg::dds_::Header_ h;
  const auto r = to_ros_time(t);
  h.stamp().sec(r->sec);
  h.stamp().nanosec(r->nanosec);
  h.frame_id(frame);
  return h;
}

void set_quaternion(geometry_msgs::msg::dds_::Quaternion_* m, const Eigen::Quaterniond& q) {
  m->x(q.x());
  m->y(q.y());
  m->z(q.z());
  m->w(q.w());
}

nav_msgs::msg::dds_::Odometry_ odometry(TimeNs t, const Eigen::Vector3d& p, double yaw) {
  nav_msgs::msg::dds_::Odometry_ o;
  o.header(header(t, "map"));
  o.child_frame_id("base_link");
  o.pose().pose().position().x(p.x());
  o.pose().pose().position().y(p.y());
  o.pose().pose().position().z(p.z());
  set_quaternion(&o.pose().pose().orientation(), from_yaw(yaw));
  return o;
}

TimeNs stamp_of(const std_msgs::msg::dds_::Header_& h) { return *from_ros_time({h.stamp().sec(), h.stamp().nanosec()}); }

struct Ros2Bridge : ::testing::Test {
  LockstepBus bus{"uav1", kStamp - kNsPerSec};
  Ros2BridgeConfig config;
  std::unique_ptr<Ros2BridgeComponent> bridge;
  std::vector<msg::PoseMeasurement> poses;
  std::vector<msg::Imu> imus;
  std::vector<msg::Goal> goals;
  std::vector<msg::PointCloud> clouds;
  std::vector<nav_msgs::msg::dds_::Path_> paths;
  std::vector<visualization_msgs::msg::dds_::MarkerArray_> markers;

  void start() {
    bridge = std::make_unique<Ros2BridgeComponent>(bus, config);
    bus.subscribe<msg::PoseMeasurement>("pose_measurement", [this](const msg::PoseMeasurement& m) { poses.push_back(m); });
    bus.subscribe<msg::Imu>("imu", [this](const msg::Imu& m) { imus.push_back(m); });
    bus.subscribe<msg::Goal>("goal", [this](const msg::Goal& m) { goals.push_back(m); });
    bus.subscribe<msg::PointCloud>("depth_points", [this](const msg::PointCloud& m) { clouds.push_back(m); });
    bus.subscribe<nav_msgs::msg::dds_::Path_>("/gust/reference_path",
                                              [this](const nav_msgs::msg::dds_::Path_& m) { paths.push_back(m); });
    bus.subscribe<visualization_msgs::msg::dds_::MarkerArray_>(
        "/gust/markers", [this](const visualization_msgs::msg::dds_::MarkerArray_& m) { markers.push_back(m); });
  }
  template <class T>
  void send(const std::string& topic, const T& m) {
    auto pub = bus.advertise<T>(topic);
    pub.publish(m);
    bus.run_for(kNsPerMs);
  }
};

TEST_F(Ros2Bridge, OdometryArrivesAsTheSamePoseMeasurement) {
  start();
  nav_msgs::msg::dds_::Odometry_ o = odometry(kStamp, {1.5, -2.25, 3.0}, 0.0);
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  set_quaternion(&o.pose().pose().orientation(), q);
  o.pose().covariance()[0] = 0.0004;  // x: 0.02 m
  o.pose().covariance()[7] = 0.0009;  // y: 0.03 m (the largest)
  o.pose().covariance()[14] = 0.0001;
  o.pose().covariance()[21] = 0.0025;  // roll: 0.05 rad
  send("/vio/odometry", o);
  ASSERT_EQ(poses.size(), 1u);
  const msg::PoseMeasurement& p = poses[0];
  EXPECT_EQ(p.header().stamp_ns(), kStamp);
  EXPECT_EQ(p.header().frame_id(), "world");
  EXPECT_EQ(p.position().x(), 1.5);
  EXPECT_EQ(p.position().y(), -2.25);
  EXPECT_EQ(p.position().z(), 3.0);
  EXPECT_NEAR(p.orientation().w(), q.w(), 1e-15);
  EXPECT_NEAR(p.orientation().x(), q.x(), 1e-15);
  EXPECT_NEAR(p.orientation().y(), q.y(), 1e-15);
  EXPECT_NEAR(p.orientation().z(), q.z(), 1e-15);
  EXPECT_NEAR(p.position_sigma(), 0.03, 1e-12);
  EXPECT_NEAR(p.attitude_sigma(), 0.05, 1e-12);
  // Unknown covariance (all zero): the configured sigmas.
  send("/vio/odometry", odometry(kStamp + 1, {0, 0, 0}, 0.0));
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[1].position_sigma(), config.default_position_sigma);
  EXPECT_EQ(poses[1].attitude_sigma(), config.default_attitude_sigma);
  EXPECT_EQ(poses[1].header().seq(), 1u);
  EXPECT_EQ(bridge->counters().odometry.forwarded, 2u);
}

TEST_F(Ros2Bridge, BadOdometryIsDroppedAndCountedWithTheReason) {
  start();
  auto o = odometry(kStamp, {1, 2, 3}, 0.0);
  o.header().frame_id("odom");
  send("/vio/odometry", o);
  EXPECT_EQ(bridge->counters().odometry.last_problem, "frame_id 'odom', expected 'map'");
  o = odometry(kStamp, {1, 2, 3}, 0.0);
  o.child_frame_id("camera");
  send("/vio/odometry", o);
  EXPECT_EQ(bridge->counters().odometry.last_problem, "child_frame_id 'camera', expected 'base_link'");
  o = odometry(kStamp, {std::nan(""), 2, 3}, 0.0);
  send("/vio/odometry", o);
  EXPECT_EQ(bridge->counters().odometry.last_problem, "non-finite position");
  o = odometry(kStamp, {1, 2, 3}, 0.0);
  set_quaternion(&o.pose().pose().orientation(), Eigen::Quaterniond(0, 0, 0, 0));
  send("/vio/odometry", o);
  EXPECT_EQ(bridge->counters().odometry.last_problem, "orientation is not a unit quaternion");
  o = odometry(kStamp, {1, 2, 3}, 0.0);
  o.pose().covariance()[3] = std::numeric_limits<double>::infinity();
  send("/vio/odometry", o);
  EXPECT_EQ(bridge->counters().odometry.last_problem, "non-finite pose covariance");
  o = odometry(kStamp, {1, 2, 3}, 0.0);
  o.header().stamp().nanosec(1'000'000'000u);
  send("/vio/odometry", o);
  EXPECT_EQ(bridge->counters().odometry.last_problem, "stamp nanosec 1000000000 is not below 1e9");
  EXPECT_EQ(bridge->counters().odometry.received, 6u);
  EXPECT_EQ(bridge->counters().odometry.dropped, 6u);
  EXPECT_TRUE(poses.empty());
}

TEST_F(Ros2Bridge, ImuArrivesRotatedIntoTheBodyFrame) {
  // An IMU mounted yawed +90 deg: its x axis is the body's y axis.
  config.imu_frame_id = "imu_link";
  config.imu_orientation_in_body = from_yaw(kPi / 2);
  start();
  sensor_msgs::msg::dds_::Imu_ m;
  m.header(header(kStamp, "imu_link"));
  m.linear_acceleration().x(1.0);
  m.linear_acceleration().y(0.0);
  m.linear_acceleration().z(9.81);
  m.angular_velocity().x(0.0);
  m.angular_velocity().y(0.5);
  m.angular_velocity().z(-0.25);
  send("/imu", m);
  ASSERT_EQ(imus.size(), 1u);
  const msg::Imu& i = imus[0];
  EXPECT_EQ(i.header().stamp_ns(), kStamp);
  EXPECT_EQ(i.header().frame_id(), "body");
  EXPECT_NEAR(i.linear_acceleration().x(), 0.0, 1e-12);
  EXPECT_NEAR(i.linear_acceleration().y(), 1.0, 1e-12);
  EXPECT_NEAR(i.linear_acceleration().z(), 9.81, 1e-12);
  EXPECT_NEAR(i.angular_velocity().x(), -0.5, 1e-12);
  EXPECT_NEAR(i.angular_velocity().y(), 0.0, 1e-12);
  EXPECT_NEAR(i.angular_velocity().z(), -0.25, 1e-12);
  m.angular_velocity().x(std::nan(""));
  send("/imu", m);
  m = sensor_msgs::msg::dds_::Imu_();
  m.header(header(kStamp, "base_link"));
  send("/imu", m);
  EXPECT_EQ(imus.size(), 1u);
  EXPECT_EQ(bridge->counters().imu.dropped, 2u);
  EXPECT_EQ(bridge->counters().imu.last_problem, "frame_id 'base_link', expected 'imu_link'");
}

TEST_F(Ros2Bridge, PoseStampedArrivesAsAGoal) {
  config.goal_tolerance = 0.4;
  config.first_goal_id = 7;
  start();
  geometry_msgs::msg::dds_::PoseStamped_ g;
  g.header(header(kStamp, "map"));
  g.pose().position().x(18.0);
  g.pose().position().y(-0.5);
  g.pose().position().z(1.2);
  set_quaternion(&g.pose().orientation(), from_yaw(-2.0));
  send("/goal_pose", g);
  send("/goal_pose", g);
  ASSERT_EQ(goals.size(), 2u);
  EXPECT_EQ(goals[0].id(), 7u);
  EXPECT_EQ(goals[1].id(), 8u);
  EXPECT_EQ(goals[0].header().stamp_ns(), kStamp);
  EXPECT_EQ(goals[0].header().frame_id(), "world");
  EXPECT_EQ(goals[0].x(), 18.0);
  EXPECT_EQ(goals[0].y(), -0.5);
  EXPECT_EQ(goals[0].z(), 1.2);
  EXPECT_NEAR(goals[0].yaw(), -2.0, 1e-12);
  EXPECT_TRUE(goals[0].use_yaw());
  EXPECT_EQ(goals[0].tolerance(), 0.4);
  g.header().frame_id("odom");
  send("/goal_pose", g);
  EXPECT_EQ(goals.size(), 2u);
  EXPECT_EQ(bridge->counters().goals.dropped, 1u);
}

// A RealSense-style cloud in the optical frame: x y z float32 at 0 4 8, point_step 16.
sensor_msgs::msg::dds_::PointCloud2_ cloud(TimeNs t, const std::vector<Eigen::Vector3f>& points) {
  sensor_msgs::msg::dds_::PointCloud2_ c;
  c.header(header(t, "camera_depth_optical_frame"));
  c.height(1);
  c.width(static_cast<uint32_t>(points.size()));
  for (const auto& [name, offset] : std::vector<std::pair<std::string, uint32_t>>{{"x", 0}, {"y", 4}, {"z", 8}, {"rgb", 12}}) {
    sensor_msgs::msg::dds_::PointField_ f;
    f.name(name);
    f.offset(offset);
    f.datatype(7);
    f.count(1);
    c.fields().push_back(f);
  }
  c.is_bigendian(false);
  c.point_step(16);
  c.row_step(16 * c.width());
  c.data().assign(c.row_step(), 0);
  for (size_t i = 0; i < points.size(); ++i) std::memcpy(c.data().data() + 16 * i, points[i].data(), 12);
  c.is_dense(true);
  return c;
}

TEST_F(Ros2Bridge, ADepthCloudArrivesWithItsSensorPoseAndItsPointsInTheSensorFrame) {
  start();
  // The vehicle at (1, 2, 3) yawed +90 deg at the cloud's capture time (between two poses).
  send("/vio/odometry", odometry(kStamp - 50 * kNsPerMs, {1, 1.5, 3}, kPi / 2));
  send("/vio/odometry", odometry(kStamp + 50 * kNsPerMs, {1, 2.5, 3}, kPi / 2));
  // A point 2 m straight ahead of the camera, one 1 m to its right (optical: x right).
  send("/camera/depth/color/points", cloud(kStamp, {{0, 0, 2}, {1, 0, 2}}));
  ASSERT_EQ(clouds.size(), 1u) << bridge->counters().clouds.last_problem;
  const msg::PointCloud& c = clouds[0];
  EXPECT_EQ(c.header().stamp_ns(), kStamp);
  EXPECT_EQ(c.header().frame_id(), "sensor");
  EXPECT_EQ(c.width(), 2u);
  EXPECT_EQ(c.height(), 1u);
  // Camera 0.1 m ahead of the body origin: ahead is world +y at yaw 90 deg.
  EXPECT_NEAR(c.sensor_position().x(), 1.0, 1e-9);
  EXPECT_NEAR(c.sensor_position().y(), 2.1, 1e-9);
  EXPECT_NEAR(c.sensor_position().z(), 3.0, 1e-9);
  const Eigen::Quaterniond r = msgs::to_eigen(c.sensor_orientation());
  EXPECT_NEAR(yaw_of(r), kPi / 2, 1e-9);
  ASSERT_EQ(c.points().size(), 6u);
  EXPECT_FLOAT_EQ(c.points()[0], 2.0f);  // ahead: sensor +x
  EXPECT_FLOAT_EQ(c.points()[1], 0.0f);
  EXPECT_FLOAT_EQ(c.points()[2], 0.0f);
  EXPECT_FLOAT_EQ(c.points()[4], -1.0f);  // right: sensor -y
  // In the world, as mapping computes it: ahead is +y, right is +x at yaw 90 deg.
  const Eigen::Vector3d world = msgs::to_eigen(c.sensor_position()) +
                                r * Eigen::Vector3d(c.points()[3], c.points()[4], c.points()[5]);
  EXPECT_TRUE(world.isApprox(Eigen::Vector3d(2.0, 4.1, 3.0), 1e-6)) << world.transpose();
}

TEST_F(Ros2Bridge, CloudsWithAWrongLayoutOrNoPoseAreDroppedAndCounted) {
  start();
  send("/camera/depth/color/points", cloud(kStamp, {{0, 0, 2}}));
  EXPECT_EQ(bridge->counters().clouds.last_problem, "no vehicle pose yet");
  send("/vio/odometry", odometry(kStamp, {0, 0, 1}, 0.0));
  send("/camera/depth/color/points", cloud(kStamp + 500 * kNsPerMs, {{0, 0, 2}}));
  EXPECT_EQ(bridge->counters().clouds.last_problem, "no vehicle pose within camera.max_pose_gap_s of the cloud stamp");
  auto bad = cloud(kStamp, {{0, 0, 2}});
  bad.data().pop_back();
  send("/camera/depth/color/points", bad);
  EXPECT_EQ(bridge->counters().clouds.last_problem, "data has 15 bytes, row_step 16 * height 1 = 16");
  bad = cloud(kStamp, {{0, 0, 2}});
  bad.point_step(8);
  bad.row_step(8);
  bad.data().resize(8);
  send("/camera/depth/color/points", bad);
  EXPECT_EQ(bridge->counters().clouds.last_problem, "field 'z' at offset 8 + 4 bytes is outside point_step 8");
  bad = cloud(kStamp, {{0, 0, 2}});
  bad.header().frame_id("camera_link");
  send("/camera/depth/color/points", bad);
  EXPECT_EQ(bridge->counters().clouds.dropped, 5u);
  EXPECT_TRUE(clouds.empty());
  // NaN points of an organised cloud are skipped: the rest arrives, unorganised.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  send("/camera/depth/color/points", cloud(kStamp, {{nan, nan, nan}, {0, 0, 3}}));
  ASSERT_EQ(clouds.size(), 1u);
  EXPECT_EQ(clouds[0].points().size(), 3u);
  EXPECT_EQ(clouds[0].width(), 0u);
  EXPECT_EQ(bridge->counters().cloud_points_skipped, 1u);
}

TEST_F(Ros2Bridge, CloudsCanBePosedByGustsOwnOdometry) {
  config.cloud_pose_source = CloudPoseSource::kGustOdometry;
  config.camera_optical = false;
  config.camera_position_in_body = Eigen::Vector3d::Zero();
  start();
  msg::Odometry o;
  o.header(msgs::make_header(kStamp, 0, "world"));
  o.position(msgs::to_msg(Eigen::Vector3d(4, 5, 6)));
  o.orientation(msgs::to_msg(Eigen::Quaterniond::Identity()));
  o.status(msg::ESTIMATE_OK);
  send("odometry", o);
  send("/camera/depth/color/points", cloud(kStamp, {{1, 2, 3}}));
  ASSERT_EQ(clouds.size(), 1u) << bridge->counters().clouds.last_problem;
  EXPECT_EQ(clouds[0].sensor_position().x(), 4.0);
  EXPECT_EQ(clouds[0].points()[1], 2.0f);  // not optical: as given
}

TEST_F(Ros2Bridge, TheReferencePathArrivesAsANavPathStampedToTheNanosecond) {
  start();
  msg::ReferencePath rp;
  rp.header(msgs::make_header(kStamp, 3, "world"));
  for (int k = 0; k < 3; ++k) {
    msg::PathSample s;
    s.t_ns(kStamp + k * 100 * kNsPerMs + 7);
    s.position(msgs::to_msg(Eigen::Vector3d(k, -k, 1.2)));
    s.yaw(0.5 * k);
    rp.samples().push_back(s);
  }
  send("reference_path", rp);
  ASSERT_EQ(paths.size(), 1u);
  const auto& p = paths[0];
  EXPECT_EQ(p.header().frame_id(), "map");
  EXPECT_EQ(stamp_of(p.header()), kStamp);
  EXPECT_EQ(p.header().stamp().sec(), 1'766'050'000);
  EXPECT_EQ(p.header().stamp().nanosec(), 123'456'789u);
  ASSERT_EQ(p.poses().size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& pose = p.poses()[static_cast<size_t>(k)];
    EXPECT_EQ(stamp_of(pose.header()), kStamp + k * 100 * kNsPerMs + 7);
    EXPECT_EQ(pose.header().frame_id(), "map");
    EXPECT_EQ(pose.pose().position().x(), k);
    EXPECT_EQ(pose.pose().position().y(), -k);
    EXPECT_EQ(pose.pose().position().z(), 1.2);
    const auto& q = pose.pose().orientation();
    EXPECT_NEAR(yaw_of(Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z())), 0.5 * k, 1e-12);
  }
  rp.samples()[1].yaw(std::nan(""));
  send("reference_path", rp);
  EXPECT_EQ(paths.size(), 1u);
  EXPECT_EQ(bridge->counters().paths.last_problem, "non-finite sample position or yaw");
}

msg::Polytope cube_polytope(const Eigen::Vector3d& center, double half) {
  msg::Polytope p;
  for (int k = 0; k < 3; ++k)
    for (const double sign : {1.0, -1.0}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[k] = sign;
      msg::Halfspace h;
      h.normal(msgs::to_msg(n));
      h.offset(sign * center[k] + half);
      p.halfspaces().push_back(h);
    }
  p.seed_start(msgs::to_msg(center));
  p.seed_end(msgs::to_msg(center));
  return p;
}

TEST_F(Ros2Bridge, CorridorAndPredictionArriveAsMarkers) {
  start();
  msg::Corridor c;
  c.header(msgs::make_header(kStamp, 0, "world"));
  c.polytopes().push_back(cube_polytope({0, 0, 1}, 1.0));
  c.polytopes().push_back(cube_polytope({1.5, 0, 1}, 1.0));
  msg::Polytope broken = cube_polytope({3, 0, 1}, 1.0);
  broken.halfspaces()[0].offset(std::nan(""));
  c.polytopes().push_back(broken);
  send("corridor", c);
  ASSERT_EQ(markers.size(), 1u);
  const auto& first = markers[0].markers();
  ASSERT_EQ(first.size(), 3u);  // DELETEALL + 2 drawable polytopes
  EXPECT_EQ(first[0].action(), kMarkerDeleteAll);
  EXPECT_EQ(first[1].ns(), "gust/corridor");
  EXPECT_EQ(first[1].type(), kMarkerLineList);
  EXPECT_EQ(first[1].id(), 0);
  EXPECT_EQ(first[2].id(), 1);
  EXPECT_EQ(first[1].header().frame_id(), "map");
  EXPECT_EQ(stamp_of(first[1].header()), kStamp);
  EXPECT_EQ(first[1].points().size(), 24u);  // a cube's 12 edges
  EXPECT_EQ(first[1].scale().x(), config.line_width);
  for (const auto& p : first[1].points()) {
    EXPECT_NEAR(std::abs(p.x()), 1.0, 1e-9);
    EXPECT_NEAR(std::abs(p.z() - 1.0), 1.0, 1e-9);
  }
  EXPECT_EQ(bridge->counters().markers.dropped, 1u);

  msg::NmpcPrediction pred;
  pred.header(msgs::make_header(kStamp + 5, 0, "world"));
  msg::NmpcStage s0, s1;
  s0.position(msgs::to_msg(Eigen::Vector3d(0, 0, 1)));
  s0.safe_ellipsoid({0.04, 0, 0, 0.09, 0, 0.16});  // radii 0.2 0.3 0.4
  s1.position(msgs::to_msg(Eigen::Vector3d(0.5, 0, 1)));
  s1.safe_ellipsoid({0.04, 0, 0, 0.04, 0, 0.04});
  pred.stages({s0, s1});
  send("nmpc_prediction", pred);
  ASSERT_EQ(markers.size(), 2u);
  const auto& second = markers[1].markers();
  ASSERT_EQ(second.size(), 1u + 2u + 2u + 1u);  // DELETEALL, corridor, 2 ellipsoids, the line
  EXPECT_EQ(stamp_of(second[0].header()), kStamp + 5);
  const auto& e0 = second[3];
  EXPECT_EQ(e0.ns(), "gust/safe_ellipsoids");
  EXPECT_EQ(e0.type(), kMarkerSphere);
  EXPECT_NEAR(e0.scale().x(), 0.4, 1e-9);  // 2 * sqrt of the ascending eigenvalues
  EXPECT_NEAR(e0.scale().y(), 0.6, 1e-9);
  EXPECT_NEAR(e0.scale().z(), 0.8, 1e-9);
  EXPECT_EQ(e0.pose().position().z(), 1.0);
  const auto& line = second[5];
  EXPECT_EQ(line.ns(), "gust/prediction");
  EXPECT_EQ(line.type(), kMarkerLineStrip);
  ASSERT_EQ(line.points().size(), 2u);
  EXPECT_EQ(line.points()[1].x(), 0.5);
}

}  // namespace
}  // namespace gust::ros2_bridge
