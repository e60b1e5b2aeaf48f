// PX4's uXRCE-DDS topic names and the constants Gust uses, for PX4 v1.16 (idl/px4.idl).
//
// Names: PX4's client creates rt/fmu/out/<topic> (PX4 writes) and rt/fmu/in/<topic> (PX4
// reads), or rt/<namespace>/fmu/... with a client namespace (UXRCE_DDS_NS / -n), with no
// Gust vehicle namespace. Message versioning (PX4 >= 1.16): a message whose definition
// has MESSAGE_VERSION = N > 0 is published as <topic>_v<N>; version 0 has no suffix.
#pragma once

#include <cstdint>
#include <string>

namespace gust::px4 {

// MESSAGE_VERSION of each message in PX4 v1.16.0 (0: unversioned or version 0).
inline constexpr uint32_t kVehicleOdometryVersion = 0;
inline constexpr uint32_t kVehicleStatusVersion = 1;
inline constexpr uint32_t kTrajectorySetpointVersion = 0;
inline constexpr uint32_t kVehicleCommandVersion = 0;
inline constexpr uint32_t kVehicleCommandAckVersion = 0;

// "vehicle_status", 1 -> "vehicle_status_v1"; version 0 -> unchanged.
inline std::string versioned(const std::string& topic, uint32_t version) {
  return version == 0 ? topic : topic + "_v" + std::to_string(version);
}

// The absolute DDS topic name (for Bus::advertise / subscribe, which take a leading '/'
// as "no vehicle namespace"): "/rt/fmu/out/vehicle_odometry", or with namespace "px4_1"
// "/rt/px4_1/fmu/out/vehicle_odometry".
inline std::string px4_topic(const std::string& px4_namespace, const char* direction, const std::string& name) {
  return "/rt/" + (px4_namespace.empty() ? std::string() : px4_namespace + "/") + "fmu/" + direction + "/" + name;
}

// The topics of the minimum set, as {name, version}.
struct Px4TopicNames {
  std::string vehicle_odometry, sensor_combined, vehicle_status, esc_status, vehicle_command_ack;  // out
  std::string trajectory_setpoint, offboard_control_mode, vehicle_command;                           // in
};
inline Px4TopicNames px4_topic_names(const std::string& px4_namespace = "") {
  const auto out = [&](const std::string& n) { return px4_topic(px4_namespace, "out", n); };
  const auto in = [&](const std::string& n) { return px4_topic(px4_namespace, "in", n); };
  return {out(versioned("vehicle_odometry", kVehicleOdometryVersion)),
          out("sensor_combined"),
          out(versioned("vehicle_status", kVehicleStatusVersion)),
          out("esc_status"),
          out(versioned("vehicle_command_ack", kVehicleCommandAckVersion)),
          in(versioned("trajectory_setpoint", kTrajectorySetpointVersion)),
          in("offboard_control_mode"),
          in(versioned("vehicle_command", kVehicleCommandVersion))};
}

// VehicleOdometry frames.
inline constexpr uint8_t kPoseFrameNed = 1;
inline constexpr uint8_t kPoseFrameFrd = 2;
inline constexpr uint8_t kVelocityFrameNed = 1;
inline constexpr uint8_t kVelocityFrameBodyFrd = 3;
// SensorCombined: accelerometer_timestamp_relative meaning "accel invalid".
inline constexpr int32_t kRelativeTimestampInvalid = 2147483647;
// VehicleStatus.
inline constexpr uint8_t kArmingStateDisarmed = 1;
inline constexpr uint8_t kArmingStateArmed = 2;
inline constexpr uint8_t kNavStateAutoLoiter = 4;
inline constexpr uint8_t kNavStateOffboard = 14;
inline constexpr uint8_t kNavStateAutoLand = 18;
// VehicleCommand: MAVLink command ids and parameters.
inline constexpr uint32_t kCmdDoSetMode = 176;         // param1 = 1 (custom mode), param2 = main mode
inline constexpr uint32_t kCmdComponentArmDisarm = 400;  // param1 = 1 arm, 0 disarm
inline constexpr float kModeFlagCustomModeEnabled = 1.0f;
inline constexpr float kPx4CustomMainModeOffboard = 6.0f;
inline constexpr float kPx4CustomMainModeAuto = 4.0f;      // with param3 = sub mode
inline constexpr float kPx4CustomSubModeAutoLoiter = 3.0f;  // AUTO + LOITER: PX4's Hold
// VehicleCommandAck results.
inline constexpr uint8_t kResultAccepted = 0;
inline constexpr uint8_t kResultTemporarilyRejected = 1;
inline constexpr uint8_t kResultDenied = 2;
inline constexpr uint8_t kResultInProgress = 5;

}  // namespace gust::px4
