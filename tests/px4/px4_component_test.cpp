// Px4Component on a LockstepBus with the PX4-like peer (px4_peer.hpp) flying gust_sim's
// vehicle on PX4's topics, and a stand-in NMPC holding the start: the handshake to
// offboard, sensors into Gust's frames, the heartbeat stopping when the NMPC does and
// PX4 falling back, a pilot taking over, and bad PX4 samples dropped and counted.
#include "gust/px4/px4_component.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "gust/core/lockstep_bus.hpp"
#include "gust/sim/scenario.hpp"
#include "px4_peer.hpp"

namespace gust::px4 {
namespace {

using testing::Px4Peer;

struct Flight {
  LockstepBus bus{"uav1", 1'700'000'000 * kNsPerSec};
  sim::Scenario scenario = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/hover.yaml", std::nullopt);
  Px4Peer peer;
  Px4Component px4{bus, Px4ComponentConfig{}};
  Publisher<msg::TrajectorySetpoint> nmpc = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint",
                                                                                    AdvertiseOptions{{}, 100});
  bool nmpc_on = true;
  Eigen::Vector3d hold_at = scenario.start_position + Eigen::Vector3d(0.5, 0.0, 0.3);  // move a little
  std::vector<msg::PoseMeasurement> poses;
  std::vector<msg::Imu> imus;
  std::vector<msg::RotorSpeeds> rotors;
  std::vector<msg::OffboardStatus> statuses;
  uint64_t heartbeats = 0;

  explicit Flight(const testing::Px4PeerOptions& peer_options = {}) : peer(bus, scenario, peer_options) {
    bus.subscribe<msg::PoseMeasurement>("pose_measurement", [this](const msg::PoseMeasurement& m) { poses.push_back(m); });
    bus.subscribe<msg::Imu>("imu", [this](const msg::Imu& m) { imus.push_back(m); });
    bus.subscribe<msg::RotorSpeeds>("rotor_speeds", [this](const msg::RotorSpeeds& m) { rotors.push_back(m); });
    bus.subscribe<msg::OffboardStatus>("offboard_status",
                                       [this](const msg::OffboardStatus& m) { statuses.push_back(m); });
    bus.subscribe<px4m::OffboardControlMode_>(px4_topic_names().offboard_control_mode,
                                              [this](const px4m::OffboardControlMode_&) { ++heartbeats; });
    bus.timer(10 * kNsPerMs, [this] {
      if (!nmpc_on) return;
      msg::TrajectorySetpoint sp;
      sp.header(msgs::make_header(bus.now(), 0, "world"));
      sp.position(msgs::to_msg(hold_at));
      sp.yaw(0.0);
      sp.source_id("nmpc");
      nmpc.publish(sp);
    });
  }
};

TEST(Px4Component, HandshakesIntoOffboardAndFliesTheSetpointsThroughPx4) {
  Flight f;
  f.bus.run_for(4 * kNsPerSec);
  EXPECT_EQ(f.px4.state_machine().state(), OffboardState::kOffboard) << f.px4.state_machine().reason();
  EXPECT_EQ(f.peer.nav_state(), kNavStateOffboard);
  EXPECT_TRUE(f.peer.armed());
  EXPECT_EQ(f.peer.counters().mode_accepted, 1u);
  EXPECT_EQ(f.peer.counters().mode_rejected, 0u);
  EXPECT_GT(f.peer.counters().setpoints_flown, 200u);
  EXPECT_NEAR(static_cast<double>(f.heartbeats), 40, 3) << "10 Hz from the first setpoint";
  // The vehicle went where Gust said, in Gust's frame.
  EXPECT_LT((f.peer.simulator().truth().position - f.hold_at).norm(), 0.05);
  // Sensors arrive in ENU / FLU, stamped on the bus clock at their capture time.
  ASSERT_FALSE(f.poses.empty());
  const auto& p = f.poses.back();
  EXPECT_LT((msgs::to_eigen(p.position()) - f.peer.simulator().truth().position).norm(), 0.1);
  EXPECT_LT(f.bus.now() - p.header().stamp_ns(), 200 * kNsPerMs);
  EXPECT_GE(f.bus.now() - p.header().stamp_ns(), 0);
  EXPECT_NEAR(static_cast<double>(f.poses.size()), 80, 3) << "the pose sensor's 20 Hz";
  ASSERT_GT(f.imus.size(), 1500u);
  EXPECT_NEAR(f.imus.back().linear_acceleration().z(), 9.81, 0.5) << "+g on body z at hover";
  ASSERT_FALSE(f.rotors.empty());
  ASSERT_EQ(f.rotors.back().speeds().size(), 4u);
  EXPECT_NEAR(f.rotors.back().speeds()[0], f.peer.simulator().state().rotor_speeds[0], 5.0) << "RPM resolution";
  // The state machine's path is on offboard_status.
  std::vector<msg::OffboardState> path;
  for (const auto& s : f.statuses)
    if (path.empty() || path.back() != s.state()) path.push_back(s.state());
  EXPECT_EQ(path, (std::vector<msg::OffboardState>{msg::OFFBOARD_WAITING_FOR_PX4, msg::OFFBOARD_WAITING_FOR_SETPOINTS,
                                                   msg::OFFBOARD_STREAMING_HEARTBEAT,
                                                   msg::OFFBOARD_REQUESTING_OFFBOARD, msg::OFFBOARD_ARMING,
                                                   msg::OFFBOARD_ACTIVE}));
  EXPECT_GT(f.px4.clock().offset(), 0);
}

TEST(Px4Component, WhenTheNmpcStopsPx4IsAskedToHoldAtOnce) {
  Flight f;
  f.bus.run_for(4 * kNsPerSec);
  ASSERT_EQ(f.px4.state_machine().state(), OffboardState::kOffboard);
  f.hold_at += Eigen::Vector3d(1.0, 0.0, 0.0);  // moving when the NMPC dies
  f.bus.run_for(300 * kNsPerMs);
  f.nmpc_on = false;
  f.bus.run_for(400 * kNsPerMs);
  EXPECT_EQ(f.px4.state_machine().state(), OffboardState::kGustFailed);
  EXPECT_FALSE(f.statuses.back().heartbeat());
  EXPECT_EQ(f.peer.nav_state(), kNavStateAutoLoiter) << "Hold within setpoint_timeout_s, not COM_OF_LOSS_T later";
  EXPECT_EQ(f.peer.counters().hold_accepted, 1u);
  f.bus.run_for(3 * kNsPerSec);
  EXPECT_EQ(f.peer.counters().offboard_losses, 0u);
  EXPECT_EQ(f.peer.counters().hold_accepted, 1u) << "no Hold requests once PX4 left offboard";
  EXPECT_LT(f.peer.simulator().truth().velocity.norm(), 0.05) << "the vehicle braked and holds";
}

TEST(Px4Component, WhenPx4RefusesTheHoldTheStoppedHeartbeatIsTheBackstop) {
  testing::Px4PeerOptions refusing;
  refusing.accept_hold = false;
  Flight f(refusing);
  f.bus.run_for(4 * kNsPerSec);
  ASSERT_EQ(f.px4.state_machine().state(), OffboardState::kOffboard);
  f.nmpc_on = false;
  f.bus.run_for(500 * kNsPerMs);
  EXPECT_EQ(f.px4.state_machine().state(), OffboardState::kGustFailed);
  EXPECT_EQ(f.statuses.back().state(), msg::OFFBOARD_GUST_FAILED);
  EXPECT_FALSE(f.statuses.back().heartbeat());
  const uint64_t beats = f.heartbeats;
  EXPECT_EQ(f.peer.nav_state(), kNavStateOffboard) << "PX4 waits COM_OF_LOSS_T (1 s)";
  EXPECT_GE(f.px4.state_machine().commands_rejected(), 1u) << "the refused Hold was acknowledged as such";
  f.bus.run_for(1500 * kNsPerMs);
  EXPECT_EQ(f.heartbeats, beats);
  EXPECT_EQ(f.peer.nav_state(), kNavStateAutoLoiter) << "PX4's own failsafe holds";
  EXPECT_EQ(f.peer.counters().offboard_losses, 1u);
  const Eigen::Vector3d at = f.peer.simulator().truth().position;
  f.nmpc_on = true;  // a restarted NMPC does not take the vehicle back by itself
  f.bus.run_for(3 * kNsPerSec);
  EXPECT_EQ(f.peer.nav_state(), kNavStateAutoLoiter);
  EXPECT_EQ(f.heartbeats, beats);
  EXPECT_LT((f.peer.simulator().truth().position - at).norm(), 0.1) << "the vehicle held";
}

TEST(Px4Component, APilotLeavingOffboardIsReportedAsAHold) {
  Flight f;
  f.bus.run_for(4 * kNsPerSec);
  ASSERT_EQ(f.px4.state_machine().state(), OffboardState::kOffboard);
  const uint64_t commands = f.px4.counters().commands_out;
  f.peer.pilot_switch(kNavStateAutoLoiter);
  f.bus.run_for(2 * kNsPerSec);
  EXPECT_EQ(f.statuses.back().state(), msg::OFFBOARD_PX4_HOLD);
  EXPECT_EQ(f.statuses.back().px4_nav_state(), kNavStateAutoLoiter);
  EXPECT_NE(f.statuses.back().reason().find("PX4 left offboard (nav_state 4)"), std::string::npos)
      << f.statuses.back().reason();
  EXPECT_EQ(f.px4.counters().commands_out, commands) << "Gust never asks for offboard again";
  f.peer.pilot_switch(kNavStateOffboard);
  f.bus.run_for(1 * kNsPerSec);
  EXPECT_EQ(f.px4.state_machine().state(), OffboardState::kOffboard);
}

TEST(Px4Component, BadPx4SamplesAreDroppedAndCounted) {
  Flight f;
  f.bus.run_for(1 * kNsPerSec);
  const auto names = px4_topic_names();
  auto odo = f.bus.advertise<px4m::VehicleOdometry_>(names.vehicle_odometry);
  auto imu = f.bus.advertise<px4m::SensorCombined_>(names.sensor_combined);
  auto esc = f.bus.advertise<px4m::EscStatus_>(names.esc_status);
  const size_t poses = f.poses.size();
  const uint64_t us = f.peer.px4_us(f.bus.now());
  px4m::VehicleOdometry_ m;
  m.timestamp(us);
  m.timestamp_sample(us);
  m.pose_frame(kPoseFrameNed);
  m.q({1, 0, 0, 0});
  m.position({std::numeric_limits<float>::quiet_NaN(), 0, 0});
  odo.publish(m);                       // NaN position
  m.position({0, 0, -1});
  m.pose_frame(kPoseFrameFrd);
  odo.publish(m);                       // FRD frame
  m.pose_frame(7);
  odo.publish(m);                       // an invalid flag
  m.pose_frame(kPoseFrameNed);
  m.q({0.5f, 0, 0, 0});
  odo.publish(m);                       // not a unit quaternion
  m.q({1, 0, 0, 0});
  m.timestamp(us - 5'000'000);
  m.timestamp_sample(us - 5'000'000);
  odo.publish(m);                       // 5 s stale
  px4m::SensorCombined_ s;
  s.timestamp(us);
  s.accelerometer_timestamp_relative(kRelativeTimestampInvalid);
  imu.publish(s);
  px4m::EscStatus_ e;
  e.timestamp(us);
  e.esc_count(6);
  e.esc_online_flags(0x3f);
  esc.publish(e);                       // six ESCs for a quadrotor
  f.bus.run_for(10 * kNsPerMs);
  const auto& c = f.px4.counters();
  EXPECT_EQ(c.odometry_rejected, 5u);
  EXPECT_EQ(c.imu_rejected, 1u);
  EXPECT_EQ(c.esc_rejected, 1u);
  EXPECT_EQ(f.poses.size(), poses) << "none of them became a pose";
  f.bus.run_for(1 * kNsPerSec);
  EXPECT_EQ(f.statuses.back().odometry_rejected(), 5u);
  EXPECT_GT(f.poses.size(), poses) << "the good stream goes on";
}

TEST(Px4Component, Px4RefusesOffboardWithoutAHeartbeat) {
  LockstepBus bus{"uav1", 1'700'000'000 * kNsPerSec};
  const auto scenario = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/hover.yaml", std::nullopt);
  Px4Peer peer(bus, scenario);
  auto cmd = bus.advertise<px4m::VehicleCommand_>(px4_topic_names().vehicle_command);
  std::vector<uint8_t> results;
  bus.subscribe<px4m::VehicleCommandAck_>(px4_topic_names().vehicle_command_ack,
                                          [&](const px4m::VehicleCommandAck_& a) { results.push_back(a.result()); });
  bus.run_for(100 * kNsPerMs);
  cmd.publish(make_vehicle_command({kCmdDoSetMode, 1, 6}, 0, CommandTarget{}));
  bus.run_for(100 * kNsPerMs);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0], kResultTemporarilyRejected);
  EXPECT_EQ(peer.nav_state(), kNavStateAutoLoiter);
  EXPECT_EQ(peer.counters().mode_rejected, 1u);
}

TEST(Px4Component, ConfigIsStrictAndNamesTheField) {
  auto root = ConfigNode::load_file(GUST_SOURCE_DIR "/config/px4.yaml");
  const auto c = Px4ComponentConfig::load(root);
  root.finish();
  EXPECT_EQ(c.offboard.heartbeat_rate_hz, 10.0);
  EXPECT_EQ(c.convert.esc_of_rotor, (std::vector<int>{0, 1, 2, 3}));
  auto bad = ConfigNode::load_string("offboard: {heartbeat_rate_hz: 1}", "<inline>");
  try {
    Px4ComponentConfig::load(bad);
    FAIL() << "accepted 1 Hz";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("offboard.heartbeat_rate_hz"), std::string::npos) << e.what();
  }
  auto unknown = ConfigNode::load_string("offbaord: {}", "<inline>");
  Px4ComponentConfig::load(unknown);
  EXPECT_THROW(unknown.finish(), ConfigError);
  auto esc = ConfigNode::load_string("convert: {esc_of_rotor: [0, 1, 1, 3]}", "<inline>");
  EXPECT_THROW(Px4ComponentConfig::load(esc), ConfigError);
}

}  // namespace
}  // namespace gust::px4
