// gust/px4/converters.hpp: PX4 samples into Gust's frames and back, and the bad input
// that must be refused (NaN, invalid frames and flags, wrong sizes).
#include "gust/px4/converters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gust/px4/frames.hpp"
#include "gust/px4/px4_topics.hpp"

namespace gust::px4 {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

px4m::VehicleOdometry_ good_odometry() {
  px4m::VehicleOdometry_ m;
  m.timestamp(10'000'000);
  m.timestamp_sample(9'998'000);
  m.pose_frame(kPoseFrameNed);
  m.position({5, 1, -2});  // 5 m north, 1 m east, 2 m up
  // Facing east: yaw +90 deg about NED down.
  m.q({static_cast<float>(M_SQRT1_2), 0, 0, static_cast<float>(M_SQRT1_2)});
  m.velocity_frame(kVelocityFrameNed);
  m.velocity({1, 0, 0});
  m.angular_velocity({0, 0, 0.5f});
  m.position_variance({0.0004f, 0.0009f, 0.0001f});
  m.orientation_variance({kNan, kNan, kNan});
  m.velocity_variance({0.01f, 0.01f, 0.01f});
  return m;
}

TEST(Px4Converters, OdometryBecomesAnEnuPoseMeasurement) {
  const ConverterOptions o;
  const auto m = good_odometry();
  ASSERT_EQ(check_odometry(m, o), "");
  const msg::PoseMeasurement p = to_pose_measurement(m, 123, 7, o);
  EXPECT_EQ(p.header().stamp_ns(), 123);
  EXPECT_EQ(p.header().seq(), 7u);
  EXPECT_EQ(p.header().frame_id(), "world");
  EXPECT_TRUE(msgs::to_eigen(p.position()).isApprox(Eigen::Vector3d(1, 5, 2), 1e-6));
  // Facing east in ENU is yaw 0: the identity attitude.
  EXPECT_TRUE(msgs::to_eigen(p.orientation()).isApprox(Eigen::Quaterniond::Identity(), 1e-6) ||
              msgs::to_eigen(p.orientation()).coeffs().isApprox(-Eigen::Quaterniond::Identity().coeffs(), 1e-6));
  EXPECT_NEAR(p.position_sigma(), 0.03, 1e-6) << "sqrt of the largest variance";
  EXPECT_DOUBLE_EQ(p.attitude_sigma(), o.default_attitude_sigma) << "NaN variance: the default";
}

TEST(Px4Converters, BadOdometryIsRefusedNamingTheField) {
  const ConverterOptions o;
  auto m = good_odometry();
  m.position({kNan, 1, 2});
  EXPECT_EQ(check_odometry(m, o), "position: not finite (PX4 marks an invalid position NaN)");
  m = good_odometry();
  m.q({kNan, 0, 0, 0});
  EXPECT_EQ(check_odometry(m, o), "q: not finite (PX4 marks an invalid attitude NaN)");
  m = good_odometry();
  m.q({1.3f, 0, 0, 0});
  EXPECT_EQ(check_odometry(m, o), "q: |q| = 1.3, must be 1 +- 0.01");
  m = good_odometry();
  m.pose_frame(kPoseFrameFrd);
  EXPECT_EQ(check_odometry(m, o), "pose_frame = 2 (FRD, arbitrary heading): must be 1 (NED)");
  m.pose_frame(0);
  EXPECT_EQ(check_odometry(m, o), "pose_frame = 0: must be 1 (NED)");
  m = good_odometry();
  m.position_variance({-1, 0, 0});
  EXPECT_EQ(check_odometry(m, o), "position_variance: -1 must be >= 0 (or all NaN)");
  m = good_odometry();
  m.angular_velocity({0, kNan, 0});
  EXPECT_EQ(check_odometry(m, o), "angular_velocity: partly NaN");
  m = good_odometry();
  m.position({1e5f, 0, 0});
  EXPECT_EQ(check_odometry(m, o), "position: 100000 m beyond 10000 m");
}

TEST(Px4Converters, SensorCombinedBecomesAFluImu) {
  const ConverterOptions o;
  px4m::SensorCombined_ s;
  s.timestamp(1000);
  s.gyro_rad({0.1f, 0.2f, 0.3f});
  s.accelerometer_m_s2({0.5f, 0.25f, -9.81f});
  ASSERT_EQ(check_sensor_combined(s, o), "");
  const msg::Imu imu = to_imu(s, 55, 1);
  EXPECT_TRUE(msgs::to_eigen(imu.angular_velocity()).isApprox(Eigen::Vector3d(0.1, -0.2, -0.3), 1e-6));
  EXPECT_TRUE(msgs::to_eigen(imu.linear_acceleration()).isApprox(Eigen::Vector3d(0.5, -0.25, 9.81), 1e-6))
      << "Gust's IMU reads +g on body z at hover";
  s.accelerometer_timestamp_relative(kRelativeTimestampInvalid);
  EXPECT_EQ(check_sensor_combined(s, o), "accelerometer_timestamp_relative: invalid (0x7fffffff)");
  s.accelerometer_timestamp_relative(0);
  s.gyro_rad({kNan, 0, 0});
  EXPECT_EQ(check_sensor_combined(s, o), "gyro_rad: not finite");
  s.gyro_rad({0, 0, 0});
  s.accelerometer_m_s2({0, 0, 500});
  EXPECT_EQ(check_sensor_combined(s, o), "accelerometer_m_s2: 500 m/s^2 beyond 160");
}

TEST(Px4Converters, EscStatusBecomesRotorSpeedsInGustsOrder) {
  ConverterOptions o;
  o.esc_of_rotor = {2, 0, 1, 3};
  px4m::EscStatus_ e;
  e.esc_count(4);
  e.esc_online_flags(0x0f);
  for (int i = 0; i < 4; ++i) e.esc()[i].esc_rpm(1000 * (i + 1));
  e.esc()[1].esc_rpm(-2000);  // reverse rotation reports negative rpm
  ASSERT_EQ(check_esc_status(e, o), "");
  const msg::RotorSpeeds r = to_rotor_speeds(e, 9, 0, o);
  ASSERT_EQ(r.speeds().size(), 4u);
  const double k = 2 * M_PI / 60;
  EXPECT_NEAR(r.speeds()[0], 3000 * k, 1e-9);
  EXPECT_NEAR(r.speeds()[1], 1000 * k, 1e-9);
  EXPECT_NEAR(r.speeds()[2], 2000 * k, 1e-9);
  EXPECT_NEAR(r.speeds()[3], 4000 * k, 1e-9);
  e.esc_count(6);
  EXPECT_EQ(check_esc_status(e, o), "esc_count = 6: must be 4");
  e.esc_count(4);
  e.esc_online_flags(0x0b);
  EXPECT_EQ(check_esc_status(e, o), "esc[2]: offline (esc_online_flags)");
  e.esc_online_flags(0x0f);
  e.esc()[3].esc_rpm(100000);
  EXPECT_EQ(check_esc_status(e, o), "esc[3].esc_rpm = 100000: beyond 5000 rad/s");
  o.esc_of_rotor = {0, 0, 1, 2};
  EXPECT_EQ(o.validate(), "esc_of_rotor[1] = 0: must differ from every other entry");
}

TEST(Px4Converters, AGustSetpointGoesOutInNed) {
  msg::TrajectorySetpoint sp;
  sp.position(msgs::to_msg(Eigen::Vector3d(1, 5, 2)));
  sp.velocity(msgs::to_msg(Eigen::Vector3d(0.5, 0, 0.1)));
  sp.acceleration(msgs::to_msg(Eigen::Vector3d(0, 0.2, 0)));
  sp.yaw(0.0);  // facing east
  sp.yaw_rate(0.3);
  ASSERT_EQ(check_setpoint(sp), "");
  const auto s = to_px4_setpoint(sp, 42);
  EXPECT_EQ(s.timestamp(), 42u);
  EXPECT_EQ(s.position(), (std::array<float, 3>{5, 1, -2}));
  EXPECT_EQ(s.velocity(), (std::array<float, 3>{0, 0.5f, -0.1f}));
  EXPECT_EQ(s.acceleration(), (std::array<float, 3>{0.2f, 0, 0}));
  EXPECT_TRUE(std::isnan(s.jerk()[0]));
  EXPECT_NEAR(s.yaw(), M_PI_2, 1e-6) << "east is NED yaw +90 deg";
  EXPECT_NEAR(s.yawspeed(), -0.3, 1e-6);
  sp.yaw(std::nan(""));
  EXPECT_EQ(check_setpoint(sp), "yaw: not finite");
  const auto hb = make_heartbeat(7);
  EXPECT_TRUE(hb.position());
  EXPECT_FALSE(hb.velocity() || hb.acceleration() || hb.attitude() || hb.body_rate() || hb.thrust_and_torque() ||
               hb.direct_actuator());
  const auto cmd = make_vehicle_command({kCmdDoSetMode, 1, 6}, 8, CommandTarget{});
  EXPECT_EQ(cmd.command(), 176u);
  EXPECT_EQ(cmd.param2(), 6.0f);
  EXPECT_EQ(cmd.target_system(), 1);
  EXPECT_TRUE(cmd.from_external());
}

}  // namespace
}  // namespace gust::px4
