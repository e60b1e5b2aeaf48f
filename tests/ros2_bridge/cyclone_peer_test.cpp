// ROS 2 on the wire with a DDS vendor that is not Gust's (domain 122, tests/README.md):
// a Cyclone DDS peer (cyclone_peer.c, types from idlc) publishes a VIO's nav_msgs/Odometry
// and a depth camera's sensor_msgs/PointCloud2, which gust_ros2_bridge (a real process on
// --wire ros2) turns into pose_measurement and depth_points that this Gust process (a DdsBus
// on --wire ros2) receives with the right values; and the peer reads Gust's
// reference_path twice: as gust_msgs/ReferencePath straight from this process, and as the
// bridge's nav_msgs/Path.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "../common/child_process.hpp"
#include "../common/dds_spin.hpp"
#include "gust/core/dds_bus.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/ros2_bridge/frames.hpp"

namespace gust {
namespace {

using testing::ChildProcess;
using testing::spin_for;

constexpr TimeNs kPeerStamp = 1'766'050'000'123'456'789;  // cyclone_peer.c's first stamp
constexpr TimeNs kPathStamp = 1'766'050'001'000'000'007;

// The numbers in "<key>=(a b c ...)" of the peer's line that starts with `line`.
std::vector<double> numbers(const std::string& out, const std::string& line, const std::string& key) {
  // The line that starts with it (the peer prints "path" and "gust_path" lines in either order).
  size_t l = out.rfind(line + " ", 0) == 0 ? 0 : out.find("\n" + line + " ");
  if (l == std::string::npos) return {};
  if (l > 0) ++l;
  const size_t k = out.find(" " + key + "=(", l);
  if (k == std::string::npos || k > out.find('\n', l)) return {};
  std::istringstream in(out.substr(k + key.size() + 3, out.find(')', k) - k - key.size() - 3));
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

TEST(CyclonePeer, ReadsGustsRos2TopicsAndFeedsGustThroughTheBridge) {
  const std::string profile = GUST_SOURCE_DIR "/config/dds/local.xml";
  ChildProcess bridge({GUST_ROS2_BRIDGE, "--domain", "122", "--dds-profile", profile, "--wire", "ros2"},
                      "cyclone_bridge.log");
  DdsBusOptions o;
  o.domain_id = 122;
  o.profile_file = profile;
  o.wire = WireNaming::kRos2;
  DdsBus bus(o);
  std::vector<msg::PoseMeasurement> poses;
  std::vector<msg::PointCloud> clouds;
  bus.subscribe<msg::PoseMeasurement>("pose_measurement", [&](const msg::PoseMeasurement& m) { poses.push_back(m); });
  bus.subscribe<msg::PointCloud>("depth_points", [&](const msg::PointCloud& m) { clouds.push_back(m); });
  auto path_pub = bus.advertise<msg::ReferencePath>("reference_path");
  msg::ReferencePath path;
  path.header(msgs::make_header(kPathStamp, 0, "world"));
  path.path_id(5);
  path.goal_id(2);
  path.reaches_goal(true);
  path.dt(0.1);
  path.nominal_force(msgs::to_msg(Eigen::Vector3d(0.125, 0.25, -0.5)));
  for (int k = 0; k < 3; ++k) {
    msg::PathSample s;
    s.t_ns(kPathStamp + k * 100 * kNsPerMs);
    s.position(msgs::to_msg(Eigen::Vector3d(k + 0.5, -k - 0.25, 1.25)));
    s.yaw(0.5 * k);
    path.samples().push_back(s);
  }
  path_pub.publish(path);  // latched: the bridge and the peer get it whenever they join

  ChildProcess peer({GUST_CYCLONE_PEER, "122", "40"}, "cyclone_peer.log");
  ASSERT_TRUE(spin_for(bus, 40.0, [&] { return !poses.empty() && !clouds.empty(); }))
      << "poses " << poses.size() << ", clouds " << clouds.size() << "\npeer:\n"
      << peer.output() << "\nbridge:\n"
      << bridge.output();

  // The VIO's odometry, field by field: a pose at (1.5, -2.25, 3) yawed +90 deg.
  const msg::PoseMeasurement& p = poses.back();
  EXPECT_EQ((p.header().stamp_ns() - kPeerStamp) % (50 * kNsPerMs), 0) << p.header().stamp_ns();
  EXPECT_GE(p.header().stamp_ns(), kPeerStamp);
  EXPECT_EQ(p.header().frame_id(), "world");
  EXPECT_EQ(p.position().x(), 1.5);
  EXPECT_EQ(p.position().y(), -2.25);
  EXPECT_EQ(p.position().z(), 3.0);
  EXPECT_NEAR(ros2_bridge::yaw_of(msgs::to_eigen(p.orientation())), M_PI / 2, 1e-12);
  EXPECT_EQ(p.position_sigma(), 0.02);  // zero covariance: the default

  // The depth camera's cloud: posed by that odometry, points in Gust's sensor frame.
  const msg::PointCloud& c = clouds.back();
  EXPECT_EQ((c.header().stamp_ns() - kPeerStamp) % (50 * kNsPerMs), 0);
  EXPECT_EQ(c.width(), 2u);
  EXPECT_NEAR(c.sensor_position().x(), 1.5, 1e-12);
  EXPECT_NEAR(c.sensor_position().y(), -2.15, 1e-12);  // the camera 0.1 m ahead, ahead = +y
  EXPECT_NEAR(c.sensor_position().z(), 3.0, 1e-12);
  ASSERT_EQ(c.points().size(), 6u);
  EXPECT_EQ(c.points()[0], 2.0f);   // (0, 0, 2) optical: 2 m ahead
  EXPECT_EQ(c.points()[4], -1.0f);  // (1, 0, 2) optical: 1 m to the right

  // The peer read both paths.
  ASSERT_EQ(peer.wait(45.0), 0) << peer.output() << "\nbridge:\n" << bridge.output();
  const std::string out = peer.output();
  EXPECT_NE(out.find("gust_path path_id=5 goal_id=2 reaches_goal=1 dt=0.10000000000000001 samples=3 frame=world "
                     "stamp_ns=1766050001000000007"),
            std::string::npos)
      << out;
  EXPECT_EQ(numbers(out, "gust_path", "last"), (std::vector<double>{2.5, -2.25, 1.25})) << out;
  EXPECT_NE(out.find("last_t_ns=1766050001200000007 last_yaw=1 "), std::string::npos) << out;
  EXPECT_EQ(numbers(out, "gust_path", "nominal_force"), (std::vector<double>{0.125, 0.25, -0.5})) << out;
  EXPECT_NE(out.find("path frame=map stamp=1766050001.000000007 poses=3"), std::string::npos) << out;
  EXPECT_EQ(numbers(out, "path", "first"), (std::vector<double>{0.5, -0.25, 1.25})) << out;
  EXPECT_NE(out.find("first_stamp=1766050001.000000007"), std::string::npos) << out;
  EXPECT_EQ(numbers(out, "path", "last"), (std::vector<double>{2.5, -2.25, 1.25})) << out;
  const auto q = numbers(out, "path", "last_q");
  ASSERT_EQ(q.size(), 4u) << out;
  EXPECT_NEAR(ros2_bridge::yaw_of(Eigen::Quaterniond(q[3], q[0], q[1], q[2])), 1.0, 1e-12);
}

}  // namespace
}  // namespace gust
