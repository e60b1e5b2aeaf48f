// The PX4 types of idl/px4.idl on the wire: their field lists match the IDL, their DDS
// type names are the ones the Micro XRCE-DDS Agent registers, the topic names follow
// PX4's naming and versioning, and the plain CDR bytes sit at the offsets PX4's Micro CDR
// writes them (computed here by hand from the .msg field order and CDR alignment).
// A sample of the wrong size or layout is refused before it is decoded.
#include <gtest/gtest.h>

#include <cstring>

#include "gust/msgs/cdr.hpp"
#include "gust/msgs/cdr_walk.hpp"
#include "gust/msgs/px4_messages.hpp"
#include "gust/px4/px4_topics.hpp"
#include "px4TypeObject.h"
#include "../common/idl_fields.hpp"

namespace gust::px4 {
namespace {

namespace px4m = px4_msgs::msg::dds_;

using gust::testing::expect_fields_match;

TEST(Px4Wire, FieldListsMatchTheIdl) {
  using namespace px4_msgs::msg::dds_;
#define GUST_CHECK_PX4_FIELDS(T) expect_fields_match<T>(GetComplete##T##Object());
  GUST_PX4_MESSAGE_TYPES(GUST_CHECK_PX4_FIELDS)
#undef GUST_CHECK_PX4_FIELDS
}

TEST(Px4Wire, TypeAndTopicNamesAreTheAgents) {
  EXPECT_STREQ(message_type<px4m::VehicleOdometry_>().name, "px4_msgs::msg::dds_::VehicleOdometry_");
  EXPECT_STREQ(message_type<px4m::VehicleStatus_>().name, "px4_msgs::msg::dds_::VehicleStatus_");
  EXPECT_STREQ(message_type<px4m::TrajectorySetpoint_>().name, "px4_msgs::msg::dds_::TrajectorySetpoint_");
  EXPECT_EQ(message_type<px4m::VehicleOdometry_>().default_qos, QosClass::kSensor);
  EXPECT_EQ(msgs::find_px4_message_type("px4_msgs::msg::dds_::EscStatus_"), &message_type<px4m::EscStatus_>());
  const Px4TopicNames t = px4_topic_names();
  EXPECT_EQ(t.vehicle_odometry, "/rt/fmu/out/vehicle_odometry");
  EXPECT_EQ(t.vehicle_status, "/rt/fmu/out/vehicle_status_v1") << "VehicleStatus is MESSAGE_VERSION 1 in v1.16";
  EXPECT_EQ(t.sensor_combined, "/rt/fmu/out/sensor_combined");
  EXPECT_EQ(t.trajectory_setpoint, "/rt/fmu/in/trajectory_setpoint");
  EXPECT_EQ(t.offboard_control_mode, "/rt/fmu/in/offboard_control_mode");
  EXPECT_EQ(t.vehicle_command, "/rt/fmu/in/vehicle_command");
  EXPECT_EQ(px4_topic_names("px4_2").vehicle_odometry, "/rt/px4_2/fmu/out/vehicle_odometry");
  EXPECT_EQ(versioned("vehicle_status", 0), "vehicle_status");
  // Bus::resolve drops the leading '/': the DDS topic is exactly the agent's name.
  struct NoBus final : Bus {
    NoBus() : Bus("uav1") {}
    void timer(TimeNs, std::function<void()>) override {}
    TimeNs now() const override { return 0; }
    std::unique_ptr<ErasedPublisher> advertise_untyped(const TopicSpec&) override { return nullptr; }
    void subscribe_untyped(const TopicSpec&, ErasedHandler) override {}
  } bus;
  EXPECT_EQ(bus.resolve(t.vehicle_odometry), "rt/fmu/out/vehicle_odometry");
}

template <class V>
V read_at(const std::vector<uint8_t>& b, size_t offset) {
  V v;
  std::memcpy(&v, b.data() + 4 + offset, sizeof(V));  // after the 4-byte encapsulation
  return v;
}

TEST(Px4Wire, VehicleOdometryBytesSitWhereMicroCdrPutsThem) {
  px4m::VehicleOdometry_ m;
  m.timestamp(0x1122334455667788ull);
  m.timestamp_sample(42);
  m.pose_frame(1);
  m.position({1.5f, -2.5f, 3.5f});
  m.q({1, 0, 0, 0});
  m.velocity_frame(3);
  m.velocity({0.25f, 0, 0});
  m.angular_velocity({0, 0, 0.75f});
  m.position_variance({0, 0, 0.5f});
  m.velocity_variance({0, 0, 0.125f});
  m.reset_counter(9);
  m.quality(-3);
  std::vector<uint8_t> b;
  ASSERT_TRUE(msgs::serialize_cdr(message_type<px4m::VehicleOdometry_>(), &m, &b));
  ASSERT_GE(b.size(), 4u + 114u);
  EXPECT_EQ(b[0], 0);
  EXPECT_EQ(b[1], 1) << "CDR little endian";
  // u64 @0, u64 @8, u8 @16, float[3] @20 (aligned to 4), float[4] @32, u8 @48,
  // float[3] @52, @64, @76, @88, @100, u8 @112, i8 @113: 114 bytes.
  EXPECT_EQ(read_at<uint64_t>(b, 0), 0x1122334455667788ull);
  EXPECT_EQ(read_at<uint64_t>(b, 8), 42u);
  EXPECT_EQ(read_at<uint8_t>(b, 16), 1);
  EXPECT_EQ(read_at<float>(b, 20), 1.5f);
  EXPECT_EQ(read_at<float>(b, 28), 3.5f);
  EXPECT_EQ(read_at<float>(b, 32), 1.0f);
  EXPECT_EQ(read_at<uint8_t>(b, 48), 3);
  EXPECT_EQ(read_at<float>(b, 52), 0.25f);
  EXPECT_EQ(read_at<float>(b, 72), 0.75f);
  EXPECT_EQ(read_at<float>(b, 84), 0.5f);
  EXPECT_EQ(read_at<float>(b, 108), 0.125f);
  EXPECT_EQ(read_at<uint8_t>(b, 112), 9);
  EXPECT_EQ(read_at<int8_t>(b, 113), -3);
}

TEST(Px4Wire, VehicleCommandAndTrajectorySetpointLayouts) {
  px4m::VehicleCommand_ c;
  c.timestamp(7);
  c.param1(1);
  c.param2(6);
  c.param5(2.5);
  c.param7(3);
  c.command(176);
  c.target_system(1);
  c.source_component(0x0102);
  c.from_external(true);
  std::vector<uint8_t> b;
  ASSERT_TRUE(msgs::serialize_cdr(message_type<px4m::VehicleCommand_>(), &c, &b));
  // u64 @0, 4 floats @8..24, double @24, double @32, float @40, u32 @44, u8 @48, @49,
  // @50, u16 @52 (aligned to 2), u8 @54, bool @55.
  EXPECT_EQ(read_at<float>(b, 12), 6.0f);
  EXPECT_EQ(read_at<double>(b, 24), 2.5);
  EXPECT_EQ(read_at<float>(b, 40), 3.0f);
  EXPECT_EQ(read_at<uint32_t>(b, 44), 176u);
  EXPECT_EQ(read_at<uint8_t>(b, 48), 1);
  EXPECT_EQ(read_at<uint16_t>(b, 52), 0x0102);
  EXPECT_EQ(read_at<uint8_t>(b, 55), 1);

  px4m::TrajectorySetpoint_ s;
  s.position({1, 2, 3});
  s.yaw(0.5f);
  s.yawspeed(-0.25f);
  ASSERT_TRUE(msgs::serialize_cdr(message_type<px4m::TrajectorySetpoint_>(), &s, &b));
  EXPECT_EQ(read_at<float>(b, 8), 1.0f);
  EXPECT_EQ(read_at<float>(b, 56), 0.5f);
  EXPECT_EQ(read_at<float>(b, 60), -0.25f);
  EXPECT_EQ(b.size(), 4u + 64u);
}

TEST(Px4Wire, ASampleOfTheWrongSizeOrLayoutIsRefused) {
  px4m::VehicleOdometry_ m;
  std::vector<uint8_t> b;
  ASSERT_TRUE(msgs::serialize_cdr(message_type<px4m::VehicleOdometry_>(), &m, &b));
  px4m::VehicleOdometry_ out;
  EXPECT_EQ(msgs::decode_problem(message_type<px4m::VehicleOdometry_>(), b, &out), "");
  std::vector<uint8_t> cut(b.begin(), b.begin() + 60);
  EXPECT_NE(msgs::decode_problem(message_type<px4m::VehicleOdometry_>(), cut, &out), "");
  EXPECT_NE(msgs::cdr_layout_problem<px4m::VehicleOdometry_>(cut).find("data ends"), std::string::npos);
  // A VehicleOdometry is not an EscStatus: too short for eight reports.
  px4m::EscStatus_ esc;
  EXPECT_NE(msgs::decode_problem(message_type<px4m::EscStatus_>(), b, &esc), "");
}

}  // namespace
}  // namespace gust::px4
