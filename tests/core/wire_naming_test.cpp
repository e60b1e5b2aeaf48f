// The wire naming rules of gust/core/wire_naming.hpp (issue 17): Gust's and ROS 2's.
#include "gust/core/wire_naming.hpp"

#include <gtest/gtest.h>

#include "gust/core/config.hpp"

namespace gust {
namespace {

TEST(WireNaming, GustNamingKeepsTodaysNames) {
  EXPECT_EQ(wire_topic_name("uav1/imu", "gust::msg::Imu", WireNaming::kGust), "uav1/imu");
  EXPECT_EQ(wire_type_name("gust::msg::Imu", WireNaming::kGust), "gust::msg::Imu");
}

TEST(WireNaming, Ros2NamingIsWhatTheRmwLayersPutOnTheWire) {
  EXPECT_EQ(wire_topic_name("uav1/imu", "gust::msg::Imu", WireNaming::kRos2), "rt/uav1/imu");
  EXPECT_EQ(wire_type_name("gust::msg::Imu", WireNaming::kRos2), "gust_msgs::msg::dds_::Imu_");
  EXPECT_EQ(wire_type_name("gust::msg::TrajectorySetpoint", WireNaming::kRos2),
            "gust_msgs::msg::dds_::TrajectorySetpoint_");
  // An absolute Gust topic ("/clock" resolves to "clock") is the ROS topic "/clock".
  EXPECT_EQ(wire_topic_name("clock", "gust::msg::SimEvent", WireNaming::kRos2), "rt/clock");
}

TEST(WireNaming, StandardRos2TypesAreRosTopicsInEitherNaming) {
  for (const WireNaming n : {WireNaming::kGust, WireNaming::kRos2}) {
    EXPECT_EQ(wire_topic_name("camera/points", "sensor_msgs::msg::dds_::PointCloud2_", n), "rt/camera/points");
    EXPECT_EQ(wire_type_name("sensor_msgs::msg::dds_::PointCloud2_", n), "sensor_msgs::msg::dds_::PointCloud2_");
  }
  // PX4's topics are already in ROS 2 form (gust_px4 resolves "/rt/fmu/out/..."): never "rt/rt/".
  for (const WireNaming n : {WireNaming::kGust, WireNaming::kRos2})
    EXPECT_EQ(wire_topic_name("rt/fmu/out/vehicle_odometry", "px4_msgs::msg::dds_::VehicleOdometry_", n),
              "rt/fmu/out/vehicle_odometry");
  EXPECT_TRUE(is_ros2_type_name("nav_msgs::msg::dds_::Odometry_"));
  EXPECT_TRUE(is_ros2_type_name("gust_msgs::msg::dds_::Imu_"));
  EXPECT_FALSE(is_ros2_type_name("gust::msg::Imu"));
  EXPECT_FALSE(is_ros2_type_name("nav_msgs::msg::dds_::Odometry"));     // no trailing '_'
  EXPECT_FALSE(is_ros2_type_name("::msg::dds_::Odometry_"));            // no package
  EXPECT_FALSE(is_ros2_type_name("nav_msgs::msg::dds_::a::Odometry_"));  // nested deeper
}

TEST(WireNaming, NamesSeenOnTheWireMapBackToGustsNames) {
  const auto ros = gust_name_from_wire("rt/uav1/imu", "gust_msgs::msg::dds_::Imu_");
  ASSERT_TRUE(ros);
  EXPECT_EQ(ros->topic, "uav1/imu");
  EXPECT_EQ(ros->type, "gust::msg::Imu");
  EXPECT_EQ(ros->naming, WireNaming::kRos2);
  const auto gust = gust_name_from_wire("uav1/imu", "gust::msg::Imu");
  ASSERT_TRUE(gust);
  EXPECT_EQ(gust->topic, "uav1/imu");
  EXPECT_EQ(gust->type, "gust::msg::Imu");
  EXPECT_EQ(gust->naming, WireNaming::kGust);
  const auto path = gust_name_from_wire("rt/uav1/path", "nav_msgs::msg::dds_::Path_");
  ASSERT_TRUE(path);
  EXPECT_EQ(path->type, "nav_msgs::msg::dds_::Path_");
  // Every Gust type round-trips through both namings.
  for (const char* t : {"gust::msg::Imu", "gust::msg::ReferencePath", "gust::msg::NmpcStatus"})
    for (const WireNaming n : {WireNaming::kGust, WireNaming::kRos2}) {
      const auto back = gust_name_from_wire(wire_topic_name("uav2/x", t, n), wire_type_name(t, n));
      ASSERT_TRUE(back) << t;
      EXPECT_EQ(back->type, t);
      EXPECT_EQ(back->topic, "uav2/x");
      EXPECT_EQ(back->naming, n);
    }
}

TEST(WireNaming, MixedOrForeignNamesAreNotGusts) {
  EXPECT_FALSE(gust_name_from_wire("rt/uav1/imu", "gust::msg::Imu"));
  EXPECT_FALSE(gust_name_from_wire("uav1/imu", "gust_msgs::msg::dds_::Imu_"));
  EXPECT_FALSE(gust_name_from_wire("uav1/path", "nav_msgs::msg::dds_::Path_"));
  EXPECT_FALSE(gust_name_from_wire("rt/", "gust_msgs::msg::dds_::Imu_"));
  EXPECT_FALSE(gust_name_from_wire("ros_discovery_info", "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo"));
}

TEST(WireNaming, ParsingNamesTheBadValueAndWhatIsAllowed) {
  EXPECT_EQ(parse_wire_naming("gust"), WireNaming::kGust);
  EXPECT_EQ(parse_wire_naming("ros2"), WireNaming::kRos2);
  EXPECT_STREQ(to_string(WireNaming::kRos2), "ros2");
  try {
    parse_wire_naming("ros", "--wire");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--wire 'ros'"), std::string::npos) << what;
    EXPECT_NE(what.find("allowed gust"), std::string::npos) << what;
    EXPECT_NE(what.find("ros2"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace gust
