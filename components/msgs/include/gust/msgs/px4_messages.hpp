// PX4's uXRCE-DDS message types (idl/px4.idl, PX4 v1.16.0): their field lists for the
// generic tools (YAML echo / publish, the CDR bounds walk of every DdsBus reader) and
// their bus descriptors, so a component subscribes rt/fmu/out/... like any Gust topic.
// Every PX4 topic is QosClass::kSensor (best effort, volatile): PX4's client writes best
// effort + transient local and reads best effort + volatile, both of which match it.
#pragma once

#include "gust/core/bus.hpp"
#include "gust/msgs/reflect.hpp"
#include "px4.h"

// Every PX4 struct of idl/px4.idl.
#define GUST_PX4_MESSAGE_TYPES(X)                                                                 \
  X(VehicleOdometry_) X(SensorCombined_) X(VehicleStatus_) X(EscReport_) X(EscStatus_)             \
  X(TrajectorySetpoint_) X(OffboardControlMode_) X(VehicleCommand_) X(VehicleCommandAck_)

namespace gust {

#define GUST_DECLARE_PX4_MESSAGE_TYPE(T) \
  template <>                            \
  const MessageType& message_type<px4_msgs::msg::dds_::T>();
GUST_PX4_MESSAGE_TYPES(GUST_DECLARE_PX4_MESSAGE_TYPE)
#undef GUST_DECLARE_PX4_MESSAGE_TYPE

namespace msgs {

// nullptr when the name is not one of PX4's types above.
const MessageType* find_px4_message_type(const std::string& dds_type_name);

namespace px4m = px4_msgs::msg::dds_;
GUST_REFLECT(px4m::VehicleOdometry_, GUST_FIELD(timestamp), GUST_FIELD(timestamp_sample), GUST_FIELD(pose_frame),
             GUST_FIELD(position), GUST_FIELD(q), GUST_FIELD(velocity_frame), GUST_FIELD(velocity),
             GUST_FIELD(angular_velocity), GUST_FIELD(position_variance), GUST_FIELD(orientation_variance),
             GUST_FIELD(velocity_variance), GUST_FIELD(reset_counter), GUST_FIELD(quality));
GUST_REFLECT(px4m::SensorCombined_, GUST_FIELD(timestamp), GUST_FIELD(gyro_rad), GUST_FIELD(gyro_integral_dt),
             GUST_FIELD(accelerometer_timestamp_relative), GUST_FIELD(accelerometer_m_s2),
             GUST_FIELD(accelerometer_integral_dt), GUST_FIELD(accelerometer_clipping), GUST_FIELD(gyro_clipping),
             GUST_FIELD(accel_calibration_count), GUST_FIELD(gyro_calibration_count));
GUST_REFLECT(px4m::VehicleStatus_, GUST_FIELD(timestamp), GUST_FIELD(armed_time), GUST_FIELD(takeoff_time),
             GUST_FIELD(arming_state), GUST_FIELD(latest_arming_reason), GUST_FIELD(latest_disarming_reason),
             GUST_FIELD(nav_state_timestamp), GUST_FIELD(nav_state_user_intention), GUST_FIELD(nav_state),
             GUST_FIELD(executor_in_charge), GUST_FIELD(valid_nav_states_mask), GUST_FIELD(can_set_nav_states_mask),
             GUST_FIELD(failure_detector_status), GUST_FIELD(hil_state), GUST_FIELD(vehicle_type),
             GUST_FIELD(failsafe), GUST_FIELD(failsafe_and_user_took_over), GUST_FIELD(failsafe_defer_state),
             GUST_FIELD(gcs_connection_lost), GUST_FIELD(gcs_connection_lost_counter),
             GUST_FIELD(high_latency_data_link_lost), GUST_FIELD(is_vtol), GUST_FIELD(is_vtol_tailsitter),
             GUST_FIELD(in_transition_mode), GUST_FIELD(in_transition_to_fw), GUST_FIELD(system_type),
             GUST_FIELD(system_id), GUST_FIELD(component_id), GUST_FIELD(safety_button_available),
             GUST_FIELD(safety_off), GUST_FIELD(power_input_valid), GUST_FIELD(usb_connected),
             GUST_FIELD(open_drone_id_system_present), GUST_FIELD(open_drone_id_system_healthy),
             GUST_FIELD(parachute_system_present), GUST_FIELD(parachute_system_healthy),
             GUST_FIELD(rc_calibration_in_progress), GUST_FIELD(calibration_enabled),
             GUST_FIELD(pre_flight_checks_pass));
GUST_REFLECT(px4m::EscReport_, GUST_FIELD(timestamp), GUST_FIELD(esc_errorcount), GUST_FIELD(esc_rpm),
             GUST_FIELD(esc_voltage), GUST_FIELD(esc_current), GUST_FIELD(esc_temperature), GUST_FIELD(esc_address),
             GUST_FIELD(esc_cmdcount), GUST_FIELD(esc_state), GUST_FIELD(actuator_function), GUST_FIELD(failures),
             GUST_FIELD(esc_power));
GUST_REFLECT(px4m::EscStatus_, GUST_FIELD(timestamp), GUST_FIELD(counter), GUST_FIELD(esc_count),
             GUST_FIELD(esc_connectiontype), GUST_FIELD(esc_online_flags), GUST_FIELD(esc_armed_flags),
             GUST_FIELD(esc));
GUST_REFLECT(px4m::TrajectorySetpoint_, GUST_FIELD(timestamp), GUST_FIELD(position), GUST_FIELD(velocity),
             GUST_FIELD(acceleration), GUST_FIELD(jerk), GUST_FIELD(yaw), GUST_FIELD(yawspeed));
GUST_REFLECT(px4m::OffboardControlMode_, GUST_FIELD(timestamp), GUST_FIELD(position), GUST_FIELD(velocity),
             GUST_FIELD(acceleration), GUST_FIELD(attitude), GUST_FIELD(body_rate), GUST_FIELD(thrust_and_torque),
             GUST_FIELD(direct_actuator));
GUST_REFLECT(px4m::VehicleCommand_, GUST_FIELD(timestamp), GUST_FIELD(param1), GUST_FIELD(param2),
             GUST_FIELD(param3), GUST_FIELD(param4), GUST_FIELD(param5), GUST_FIELD(param6), GUST_FIELD(param7),
             GUST_FIELD(command), GUST_FIELD(target_system), GUST_FIELD(target_component), GUST_FIELD(source_system),
             GUST_FIELD(source_component), GUST_FIELD(confirmation), GUST_FIELD(from_external));
GUST_REFLECT(px4m::VehicleCommandAck_, GUST_FIELD(timestamp), GUST_FIELD(command), GUST_FIELD(result),
             GUST_FIELD(result_param1), GUST_FIELD(result_param2), GUST_FIELD(target_system),
             GUST_FIELD(target_component), GUST_FIELD(from_external));

}  // namespace msgs
}  // namespace gust
