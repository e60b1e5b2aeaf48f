// SO(3) helpers for the estimator: exponential / logarithm maps and their Jacobians.
// Right Jacobian Jr(phi): Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d). Left: Jl(phi) = Jr(-phi).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "gust/core/math.hpp"

namespace gust::force_estimator {

inline Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-10) return Eigen::Matrix3d::Identity() + skew(phi);
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

inline Eigen::Quaterniond quat_exp(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-10) {
    return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, phi / a));
}

// Log of a rotation given as a unit quaternion; the angle is taken in [0, pi].
inline Eigen::Vector3d quat_log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in;
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d u = q.vec();
  const double s = u.norm();
  if (s < 1e-10) return 2.0 * u / std::max(q.w(), 1e-300);
  return u * (2.0 * std::atan2(s, q.w()) / s);
}

inline Eigen::Vector3d so3_log(const Eigen::Matrix3d& r) { return quat_log(Eigen::Quaterniond(r)); }

inline Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  const Eigen::Matrix3d k = skew(phi);
  if (a < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(a)) / (a * a) * k +
         (a - std::sin(a)) / (a * a * a) * k * k;
}

inline Eigen::Matrix3d so3_right_jacobian_inv(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  const Eigen::Matrix3d k = skew(phi);
  if (a < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * k + k * k / 12.0;
  return Eigen::Matrix3d::Identity() + 0.5 * k +
         (1.0 / (a * a) - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a))) * k * k;
}

inline Eigen::Matrix3d so3_left_jacobian_inv(const Eigen::Vector3d& phi) {
  return so3_right_jacobian_inv(-phi);
}

}  // namespace gust::force_estimator
