// PX4's frames <-> Gust's, in one place. PX4 (uORB, uXRCE-DDS): world NED (x north, y
// east, z down), body FRD (x forward, y right, z down). Gust: world ENU (x east, y north,
// z up; gravity along -z), body FLU (x forward, y left, z up), quaternions body -> world
// (Hamilton, w x y z). Yaw: PX4 from north, clockwise seen from above; Gust from east,
// counter-clockwise (yaw 0 north in NED is yaw pi/2 in ENU).
// Every map is its own inverse (a swap or a sign flip), so round trips are exact.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace gust::px4 {

// World vectors (position, velocity, acceleration): NED <-> ENU swaps x/y and flips z.
inline Eigen::Vector3d ned_to_enu(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }
inline Eigen::Vector3d enu_to_ned(const Eigen::Vector3d& v) { return {v.y(), v.x(), -v.z()}; }

// Body vectors (rates, specific force): FRD <-> FLU flips y and z.
inline Eigen::Vector3d frd_to_flu(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }
inline Eigen::Vector3d flu_to_frd(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }

// The fixed rotations: ENU <- NED (x<->y, z flipped: a rotation by pi about (1,1,0)/sqrt2)
// and FRD <- FLU (pi about x). Both are their own inverses.
inline const Eigen::Quaterniond& q_enu_from_ned() {
  static const Eigen::Quaterniond q(0.0, M_SQRT1_2, M_SQRT1_2, 0.0);
  return q;
}
inline const Eigen::Quaterniond& q_frd_from_flu() {
  static const Eigen::Quaterniond q(0.0, 1.0, 0.0, 0.0);
  return q;
}

// Attitude body FRD -> world NED  <->  body FLU -> world ENU:
// R_enu_flu = R_enu_ned * R_ned_frd * R_frd_flu.
inline Eigen::Quaterniond ned_frd_to_enu_flu(const Eigen::Quaterniond& q_ned_frd) {
  return (q_enu_from_ned() * q_ned_frd * q_frd_from_flu()).normalized();
}
inline Eigen::Quaterniond enu_flu_to_ned_frd(const Eigen::Quaterniond& q_enu_flu) {
  return (q_enu_from_ned() * q_enu_flu * q_frd_from_flu()).normalized();
}

// Wrapped into (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}
// Heading: yaw_enu = pi/2 - yaw_ned; rates flip sign.
inline double yaw_ned_to_enu(double yaw_ned) { return wrap_angle(M_PI_2 - yaw_ned); }
inline double yaw_enu_to_ned(double yaw_enu) { return wrap_angle(M_PI_2 - yaw_enu); }
inline double yaw_rate_ned_to_enu(double rate) { return -rate; }
inline double yaw_rate_enu_to_ned(double rate) { return -rate; }

}  // namespace gust::px4
