// Px4Component: the gust_px4 process, Gust's interface to a PX4 flight controller over
// uXRCE-DDS (the Micro XRCE-DDS Agent puts PX4's uORB topics on DDS; this component is
// an ordinary DDS participant on the same domain, no ROS).
//
// PX4 side (absolute topic names, no Gust vehicle namespace; rt/<px4_namespace>/fmu/...
// with `px4_namespace`; types px4_msgs::msg::dds_::<Name>_ of PX4 v1.16, idl/px4.idl;
// QosClass::kSensor, which matches PX4's best-effort writers and readers):
//   in   rt/fmu/out/vehicle_odometry  (100 Hz)   -> pose_measurement (at most pose_rate_hz)
//        rt/fmu/out/sensor_combined   (IMU rate) -> imu
//        rt/fmu/out/esc_status        (optional) -> rotor_speeds (when PX4 streams it)
//        rt/fmu/out/vehicle_status_v1 (5 Hz)     -> the offboard state machine
//        rt/fmu/out/vehicle_command_ack          -> counted (rejections)
//   out  rt/fmu/in/offboard_control_mode  heartbeat at offboard.heartbeat_rate_hz (10 Hz)
//                                         while the state machine streams
//        rt/fmu/in/trajectory_setpoint    each accepted NMPC setpoint, NED, at once
//        rt/fmu/in/vehicle_command        DO_SET_MODE offboard / ARM, at command_retry_s
// Gust side (vehicle namespace):
//   in   trajectory_setpoint (exclusive ownership: the strongest live writer, the NMPC);
//        only source_id == accepted_source ("nmpc") and finite fields are forwarded.
//   out  pose_measurement, imu, rotor_speeds (ENU world / FLU body, stamps on the bus
//        clock), offboard_status (latched: every transition and status_rate_hz).
// Frames: gust/px4/frames.hpp. Stamps: PX4's us-since-boot mapped by Px4Clock (the offset
// learned from the data, gust/px4/px4_clock.hpp); the NMPC setpoint goes out stamped
// with PX4's time of now.
// Offboard handshake and failsafe (gust/px4/offboard_state_machine.hpp): heartbeat before
// and during offboard; with engage = auto it asks for offboard then arms. If the NMPC
// stops (no setpoint for setpoint_timeout_s) it asks PX4 for Hold at once (the vehicle
// brakes) and the heartbeat STOPS, so PX4's own offboard-loss failsafe (COM_OF_LOSS_T,
// COM_OBL_RC_ACT) takes the vehicle even if the Hold is refused: Gust never flies a
// vehicle it cannot command. A vehicle_status that leaves offboard puts the state
// in PX4_HOLD (reported, logged); Gust then never asks for offboard again by itself.
// Checks (converters.hpp): NaN / non-unit quaternion / non-NED odometry, bad IMU and ESC
// samples, stamps the clock refuses (0, > max_jump_s off) are dropped and counted by
// stream (offboard_status counters, a warning at most once a second); a sample of the
// wrong size or layout never reaches a handler (DdsBus refuses it, cdr_walk.hpp).
// Time budget: every handler is O(1) and allocation-light; the added latency (PX4 in ->
// Gust out, Gust in -> PX4 out) is measured by gust_bench_px4 (bench/px4).
#pragma once

#include <string>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/px4/converters.hpp"
#include "gust/px4/offboard_state_machine.hpp"
#include "gust/px4/px4_clock.hpp"
#include "gust/px4/px4_topics.hpp"

namespace gust::px4 {

struct Px4ComponentConfig {
  std::string px4_namespace;           // `px4_namespace`, "" -> rt/fmu/...
  std::string accepted_source = "nmpc";  // `accepted_source`: the setpoint source_id forwarded
  double pose_rate_hz = 50.0;          // `pose_rate_hz`, (0, 1000]: at most this many poses out
  double status_rate_hz = 2.0;         // `status_rate_hz`, [0.1, 50]
  OffboardOptions offboard;            // `offboard: {engage, px4_timeout_s, ...}`
  Px4ClockOptions clock;               // `clock: {max_jump_s, relearn_after, drift_ppm}`
  ConverterOptions convert;            // `convert: {default_position_sigma, ..., esc_of_rotor}`
  CommandTarget target;                // `target: {system, component}`

  static Px4ComponentConfig load(const ConfigNode& root);
};

struct Px4Counters {
  uint64_t odometry_in = 0, odometry_rejected = 0, poses_out = 0;
  uint64_t imu_in = 0, imu_rejected = 0;
  uint64_t esc_in = 0, esc_rejected = 0;
  uint64_t status_in = 0, acks_in = 0;
  uint64_t setpoints_in = 0, setpoints_out = 0, setpoints_rejected = 0;
  uint64_t heartbeats_out = 0, commands_out = 0;
};

class Px4Component {
 public:
  // Throws std::invalid_argument naming the field when the config is invalid.
  Px4Component(Bus& bus, const Px4ComponentConfig& config);

  const Px4Counters& counters() const { return counters_; }
  const OffboardStateMachine& state_machine() const { return machine_; }
  const Px4Clock& clock() const { return clock_; }
  const Px4TopicNames& topics() const { return topics_; }

 private:
  void on_odometry(const px4m::VehicleOdometry_& m);
  void on_sensor_combined(const px4m::SensorCombined_& m);
  void on_esc_status(const px4m::EscStatus_& m);
  void on_vehicle_status(const px4m::VehicleStatus_& m);
  void on_command_ack(const px4m::VehicleCommandAck_& m);
  void on_setpoint(const msg::TrajectorySetpoint& m);
  void on_timer();
  void run_machine(TimeNs now);
  void publish_status(TimeNs now);
  void reject(const char* stream, const std::string& why, uint64_t* counter, TimeNs now);

  Bus& bus_;
  Px4ComponentConfig config_;
  Px4TopicNames topics_;
  OffboardStateMachine machine_;
  Px4Clock clock_;
  Px4Counters counters_;
  RateLimiter warn_limiter_{kNsPerSec};
  TimeNs last_pose_out_ = 0;  // stamp of the last pose out
  bool pose_out_once_ = false;
  TimeNs last_status_out_ = 0;
  uint32_t seq_pose_ = 0, seq_imu_ = 0, seq_rotor_ = 0, seq_status_ = 0;
  Publisher<msg::PoseMeasurement> pose_pub_;
  Publisher<msg::Imu> imu_pub_;
  Publisher<msg::RotorSpeeds> rotor_pub_;
  Publisher<msg::OffboardStatus> status_pub_;
  Publisher<px4m::TrajectorySetpoint_> px4_setpoint_pub_;
  Publisher<px4m::OffboardControlMode_> heartbeat_pub_;
  Publisher<px4m::VehicleCommand_> command_pub_;
};

}  // namespace gust::px4
