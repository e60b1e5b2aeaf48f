// PX4 messages <-> Gust messages: plausibility checks and conversions (frames.hpp), on
// message types only (no bus, no clock: stamps are mapped by the caller's Px4Clock).
// Each check returns "" when the sample is usable, else a reason naming the field and
// the rule; the caller drops the sample and counts it.
#pragma once

#include <string>
#include <vector>

#include "gust/msgs/messages.hpp"
#include "gust/msgs/px4_messages.hpp"
#include "gust/msgs/validate.hpp"
#include "gust/px4/offboard_state_machine.hpp"

namespace gust::px4 {

namespace px4m = px4_msgs::msg::dds_;

struct ConverterOptions {
  double default_position_sigma = 0.05;  // m, when PX4's position_variance is NaN
  double default_attitude_sigma = 0.02;  // rad, when orientation_variance is NaN
  // ESC index (esc_status.esc[i]) of each Gust rotor, in Gust's mixer order
  // (gust/sim/quadrotor.hpp). Its size is the rotor count esc_status must report.
  std::vector<int> esc_of_rotor{0, 1, 2, 3};
  double max_rotor_speed = 5000.0;  // rad/s, beyond it an ESC report is corrupt
  double max_specific_force = 160.0;  // m/s^2 (16 g), beyond it an IMU sample is corrupt
  msgs::StateLimits limits;
  std::string validate() const;  // "" or "field = value: must be rule"
};

// VehicleOdometry: pose_frame NED (FRD has an arbitrary heading: refused), finite
// position within limits, q finite and unit (+- limits.quaternion_tolerance),
// variances NaN (unknown: the defaults) or >= 0, angular_velocity NaN or within limits.
std::string check_odometry(const px4m::VehicleOdometry_& m, const ConverterOptions& o);
// ENU / FLU pose; sigma = sqrt of the largest variance (or the default).
msg::PoseMeasurement to_pose_measurement(const px4m::VehicleOdometry_& m, TimeNs stamp, uint32_t seq,
                                         const ConverterOptions& o);

// SensorCombined: finite gyro within limits, finite accel within max_specific_force,
// accelerometer_timestamp_relative valid.
std::string check_sensor_combined(const px4m::SensorCombined_& m, const ConverterOptions& o);
msg::Imu to_imu(const px4m::SensorCombined_& m, TimeNs stamp, uint32_t seq);

// EscStatus: esc_count = the rotor count, every mapped ESC online, |rpm| within
// max_rotor_speed.
std::string check_esc_status(const px4m::EscStatus_& m, const ConverterOptions& o);
msg::RotorSpeeds to_rotor_speeds(const px4m::EscStatus_& m, TimeNs stamp, uint32_t seq, const ConverterOptions& o);

// Gust's trajectory_setpoint: finite position, velocity, acceleration, yaw, yaw_rate.
std::string check_setpoint(const msg::TrajectorySetpoint& m);
// NED, yaw from north; jerk NaN (not controlled). timestamp: PX4 us (Px4Clock).
px4m::TrajectorySetpoint_ to_px4_setpoint(const msg::TrajectorySetpoint& m, uint64_t px4_us);
// The heartbeat: position control (PX4 uses the setpoint's finite velocity and
// acceleration as feed-forward).
px4m::OffboardControlMode_ make_heartbeat(uint64_t px4_us);

struct CommandTarget {
  uint8_t target_system = 1, target_component = 1, source_system = 1;
  uint16_t source_component = 1;
};
px4m::VehicleCommand_ make_vehicle_command(const OffboardCommand& c, uint64_t px4_us, const CommandTarget& t);

}  // namespace gust::px4
