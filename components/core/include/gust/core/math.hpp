// Rotation conventions of the whole stack (see docs/architecture.md):
// world frame z up, gravity along -z; R = Rz(yaw) * Ry(pitch) * Rx(roll) maps body to
// world; quaternions are w-x-y-z and Hamilton; Euler angles are [roll, pitch, yaw].
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace gust {

constexpr double kGravity = 9.81;  // m/s^2, the value of REFERENCE.md's models

inline Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
inline Eigen::Matrix3d rot_y(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
inline Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// R = Rz(yaw) Ry(pitch) Rx(roll), euler = [roll, pitch, yaw].
inline Eigen::Matrix3d euler_to_rotation(const Eigen::Vector3d& euler) {
  return rot_z(euler.z()) * rot_y(euler.y()) * rot_x(euler.x());
}

// Inverse of euler_to_rotation; pitch in [-pi/2, pi/2]. At pitch = +-pi/2 (gimbal lock)
// roll is set to 0 and yaw takes the whole rotation about z.
inline Eigen::Vector3d rotation_to_euler(const Eigen::Matrix3d& r) {
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  if (std::abs(sp) > 1.0 - 1e-12) {
    return {0.0, pitch, std::atan2(-r(0, 1), r(1, 1))};
  }
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

inline Eigen::Quaterniond euler_to_quaternion(const Eigen::Vector3d& euler) {
  return Eigen::Quaterniond(euler_to_rotation(euler));
}
inline Eigen::Vector3d quaternion_to_euler(const Eigen::Quaterniond& q) {
  return rotation_to_euler(q.normalized().toRotationMatrix());
}

inline double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

// Wrap an angle to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0) a += 2.0 * M_PI;
  return a - M_PI;
}

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

}  // namespace gust
