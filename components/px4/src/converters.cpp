#include "gust/px4/converters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gust/core/validate.hpp"
#include "gust/px4/frames.hpp"
#include "gust/px4/px4_topics.hpp"

namespace gust::px4 {

namespace {

using validate::num;

template <size_t N>
bool all_finite(const std::array<float, N>& a) {
  return std::all_of(a.begin(), a.end(), [](float v) { return std::isfinite(v); });
}
template <size_t N>
bool all_nan(const std::array<float, N>& a) {
  return std::all_of(a.begin(), a.end(), [](float v) { return std::isnan(v); });
}
Eigen::Vector3d vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }
std::array<float, 3> arr(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// "" if every variance is NaN (unknown) or all are finite and >= 0.
std::string check_variance(const char* name, const std::array<float, 3>& v) {
  if (all_nan(v)) return "";
  for (float x : v)
    if (!std::isfinite(x) || x < 0) return std::string(name) + ": " + num(x) + " must be >= 0 (or all NaN)";
  return "";
}

double sigma_of(const std::array<float, 3>& v, double fallback) {
  if (all_nan(v)) return fallback;
  return std::sqrt(static_cast<double>(*std::max_element(v.begin(), v.end())));
}

}  // namespace

std::string ConverterOptions::validate() const {
  using namespace gust::validate;
  if (!pos(default_position_sigma)) return "default_position_sigma = " + num(default_position_sigma) + ": must be > 0";
  if (!pos(default_attitude_sigma)) return "default_attitude_sigma = " + num(default_attitude_sigma) + ": must be > 0";
  if (esc_of_rotor.empty() || esc_of_rotor.size() > 8)
    return "esc_of_rotor: " + std::to_string(esc_of_rotor.size()) + " entries, must be 1..8";
  for (size_t i = 0; i < esc_of_rotor.size(); ++i) {
    if (esc_of_rotor[i] < 0 || esc_of_rotor[i] > 7)
      return "esc_of_rotor[" + std::to_string(i) + "] = " + std::to_string(esc_of_rotor[i]) + ": must be in [0, 7]";
    for (size_t j = 0; j < i; ++j)
      if (esc_of_rotor[j] == esc_of_rotor[i])
        return "esc_of_rotor[" + std::to_string(i) + "] = " + std::to_string(esc_of_rotor[i]) +
               ": must differ from every other entry";
  }
  if (!pos(max_rotor_speed)) return "max_rotor_speed = " + num(max_rotor_speed) + ": must be > 0";
  if (!pos(max_specific_force)) return "max_specific_force = " + num(max_specific_force) + ": must be > 0";
  return "";
}

std::string check_odometry(const px4m::VehicleOdometry_& m, const ConverterOptions& o) {
  if (m.pose_frame() != kPoseFrameNed)
    return "pose_frame = " + std::to_string(m.pose_frame()) +
           (m.pose_frame() == kPoseFrameFrd ? " (FRD, arbitrary heading)" : "") + ": must be 1 (NED)";
  if (!all_finite(m.position())) return "position: not finite (PX4 marks an invalid position NaN)";
  for (float p : m.position())
    if (std::abs(p) > o.limits.max_abs_position)
      return "position: " + num(p) + " m beyond " + num(o.limits.max_abs_position) + " m";
  if (!all_finite(m.q())) return "q: not finite (PX4 marks an invalid attitude NaN)";
  const double n = std::sqrt(double(m.q()[0]) * m.q()[0] + double(m.q()[1]) * m.q()[1] +
                             double(m.q()[2]) * m.q()[2] + double(m.q()[3]) * m.q()[3]);
  if (std::abs(n - 1.0) > o.limits.quaternion_tolerance)
    return "q: |q| = " + num(n) + ", must be 1 +- " + num(o.limits.quaternion_tolerance);
  if (!all_nan(m.angular_velocity())) {
    if (!all_finite(m.angular_velocity())) return "angular_velocity: partly NaN";
    for (float w : m.angular_velocity())
      if (std::abs(w) > o.limits.max_body_rate)
        return "angular_velocity: " + num(w) + " rad/s beyond " + num(o.limits.max_body_rate);
  }
  for (const auto& [name, v] : {std::pair<const char*, const std::array<float, 3>&>{"position_variance",
                                                                                    m.position_variance()},
                                {"orientation_variance", m.orientation_variance()}})
    if (auto e = check_variance(name, v); !e.empty()) return e;
  return "";
}

msg::PoseMeasurement to_pose_measurement(const px4m::VehicleOdometry_& m, TimeNs stamp, uint32_t seq,
                                         const ConverterOptions& o) {
  msg::PoseMeasurement p;
  p.header(msgs::make_header(stamp, seq, "world"));
  p.position(msgs::to_msg(ned_to_enu(vec(m.position()))));
  const Eigen::Quaterniond q_ned_frd(m.q()[0], m.q()[1], m.q()[2], m.q()[3]);
  p.orientation(msgs::to_msg(ned_frd_to_enu_flu(q_ned_frd.normalized())));
  p.position_sigma(sigma_of(m.position_variance(), o.default_position_sigma));
  p.attitude_sigma(sigma_of(m.orientation_variance(), o.default_attitude_sigma));
  return p;
}

std::string check_sensor_combined(const px4m::SensorCombined_& m, const ConverterOptions& o) {
  if (!all_finite(m.gyro_rad())) return "gyro_rad: not finite";
  for (float w : m.gyro_rad())
    if (std::abs(w) > o.limits.max_body_rate)
      return "gyro_rad: " + num(w) + " rad/s beyond " + num(o.limits.max_body_rate);
  if (m.accelerometer_timestamp_relative() == kRelativeTimestampInvalid)
    return "accelerometer_timestamp_relative: invalid (0x7fffffff)";
  if (!all_finite(m.accelerometer_m_s2())) return "accelerometer_m_s2: not finite";
  for (float a : m.accelerometer_m_s2())
    if (std::abs(a) > o.max_specific_force)
      return "accelerometer_m_s2: " + num(a) + " m/s^2 beyond " + num(o.max_specific_force);
  return "";
}

msg::Imu to_imu(const px4m::SensorCombined_& m, TimeNs stamp, uint32_t seq) {
  msg::Imu i;
  i.header(msgs::make_header(stamp, seq, "body"));
  i.linear_acceleration(msgs::to_msg(frd_to_flu(vec(m.accelerometer_m_s2()))));
  i.angular_velocity(msgs::to_msg(frd_to_flu(vec(m.gyro_rad()))));
  return i;
}

std::string check_esc_status(const px4m::EscStatus_& m, const ConverterOptions& o) {
  if (m.esc_count() != o.esc_of_rotor.size())
    return "esc_count = " + std::to_string(m.esc_count()) + ": must be " + std::to_string(o.esc_of_rotor.size());
  for (size_t r = 0; r < o.esc_of_rotor.size(); ++r) {
    const int e = o.esc_of_rotor[r];
    if (!(m.esc_online_flags() & (1u << e))) return "esc[" + std::to_string(e) + "]: offline (esc_online_flags)";
    const double w = std::abs(m.esc()[e].esc_rpm()) * 2.0 * M_PI / 60.0;
    if (w > o.max_rotor_speed)
      return "esc[" + std::to_string(e) + "].esc_rpm = " + std::to_string(m.esc()[e].esc_rpm()) + ": beyond " +
             num(o.max_rotor_speed) + " rad/s";
  }
  return "";
}

msg::RotorSpeeds to_rotor_speeds(const px4m::EscStatus_& m, TimeNs stamp, uint32_t seq, const ConverterOptions& o) {
  msg::RotorSpeeds r;
  r.header(msgs::make_header(stamp, seq, "body"));
  for (int e : o.esc_of_rotor) r.speeds().push_back(std::abs(m.esc()[e].esc_rpm()) * 2.0 * M_PI / 60.0);
  return r;
}

std::string check_setpoint(const msg::TrajectorySetpoint& m) {
  const auto finite = [](const msg::Vector3& v) {
    return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
  };
  if (!finite(m.position())) return "position: not finite";
  if (!finite(m.velocity())) return "velocity: not finite";
  if (!finite(m.acceleration())) return "acceleration: not finite";
  if (!std::isfinite(m.yaw())) return "yaw: not finite";
  if (!std::isfinite(m.yaw_rate())) return "yaw_rate: not finite";
  return "";
}

px4m::TrajectorySetpoint_ to_px4_setpoint(const msg::TrajectorySetpoint& m, uint64_t px4_us) {
  px4m::TrajectorySetpoint_ s;
  s.timestamp(px4_us);
  s.position(arr(enu_to_ned(msgs::to_eigen(m.position()))));
  s.velocity(arr(enu_to_ned(msgs::to_eigen(m.velocity()))));
  s.acceleration(arr(enu_to_ned(msgs::to_eigen(m.acceleration()))));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.jerk({nan, nan, nan});
  s.yaw(static_cast<float>(yaw_enu_to_ned(m.yaw())));
  s.yawspeed(static_cast<float>(yaw_rate_enu_to_ned(m.yaw_rate())));
  return s;
}

px4m::OffboardControlMode_ make_heartbeat(uint64_t px4_us) {
  px4m::OffboardControlMode_ h;
  h.timestamp(px4_us);
  h.position(true);
  return h;
}

px4m::VehicleCommand_ make_vehicle_command(const OffboardCommand& c, uint64_t px4_us, const CommandTarget& t) {
  px4m::VehicleCommand_ v;
  v.timestamp(px4_us);
  v.command(c.command);
  v.param1(c.param1);
  v.param2(c.param2);
  v.param3(c.param3);
  v.target_system(t.target_system);
  v.target_component(t.target_component);
  v.source_system(t.source_system);
  v.source_component(t.source_component);
  v.from_external(true);
  return v;
}

}  // namespace gust::px4
