#include "gust/sim/quadrotor.hpp"

#include <cmath>
#include <stdexcept>

namespace gust::sim {

Eigen::Vector3d rotor_position(const VehicleParams& params, int i) {
  const double a = M_PI / 4.0 + M_PI / 2.0 * i;  // 45, 135, 225, 315 deg
  return {params.arm_length_m * std::cos(a), params.arm_length_m * std::sin(a), 0.0};
}

int rotor_direction(int i) { return (i % 2 == 0) ? 1 : -1; }

Eigen::Matrix4d allocation_matrix(const VehicleParams& params) {
  Eigen::Matrix4d a;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d r = rotor_position(params, i);
    // r x (0, 0, f) = (r_y f, -r_x f, 0); reaction torque -dir * k_m/k_f * f about z.
    a.col(i) << 1.0, r.y(), -r.x(), -rotor_direction(i) * params.moment_constant_m;
  }
  return a;
}

Quadrotor::Quadrotor(const VehicleParams& params, double payload_mass_kg)
    : params_(params), total_mass_(params.mass_kg + payload_mass_kg) {
  if (!(params.mass_kg > 0) || payload_mass_kg < 0)
    throw std::invalid_argument("Quadrotor: mass must be > 0 and payload >= 0");
  if (!((params.inertia_kgm2.array() > 0).all()))
    throw std::invalid_argument("Quadrotor: inertia must be > 0");
  allocation_ = allocation_matrix(params);
  inertia_ = params.inertia_kgm2.asDiagonal();
  inertia_inv_ = params.inertia_kgm2.cwiseInverse().asDiagonal();
}

double Quadrotor::thrust(const Eigen::Vector4d& w) const {
  return params_.thrust_coefficient * w.squaredNorm();
}

Eigen::Vector3d Quadrotor::acceleration(const QuadrotorState& x,
                                        const Eigen::Vector3d& f_ext) const {
  const Eigen::Matrix3d R = x.q.toRotationMatrix();
  const Eigen::Vector3d v_body = R.transpose() * x.v;
  const Eigen::Vector3d drag_body(-params_.drag_coefficient * v_body.x(),
                                  -params_.drag_coefficient * v_body.y(), 0.0);
  return R.col(2) * (thrust(x.rotor_speeds) / total_mass_) - kGravity * Eigen::Vector3d::UnitZ() +
         R * drag_body + f_ext;
}

Quadrotor::Vec17 Quadrotor::pack(const QuadrotorState& x) const {
  Vec17 s;
  s << x.p, x.v, x.q.w(), x.q.x(), x.q.y(), x.q.z(), x.omega, x.rotor_speeds;
  return s;
}

QuadrotorState Quadrotor::unpack(const Vec17& s) const {
  QuadrotorState x;
  x.p = s.segment<3>(0);
  x.v = s.segment<3>(3);
  x.q = Eigen::Quaterniond(s(6), s(7), s(8), s(9)).normalized();
  x.omega = s.segment<3>(10);
  x.rotor_speeds = s.segment<4>(13);
  return x;
}

Quadrotor::Vec17 Quadrotor::derivative(const Vec17& s, const Eigen::Vector4d& cmd,
                                       const Eigen::Vector3d& f_ext) const {
  QuadrotorState x;
  x.p = s.segment<3>(0);
  x.v = s.segment<3>(3);
  // Intermediate RK stages are not unit; normalise for the rotation only.
  const Eigen::Quaterniond q_raw(s(6), s(7), s(8), s(9));
  x.q = q_raw.normalized();
  x.omega = s.segment<3>(10);
  x.rotor_speeds = s.segment<4>(13);

  const Eigen::Vector4d f = params_.thrust_coefficient * x.rotor_speeds.cwiseAbs2();
  const Eigen::Vector4d wrench = allocation_ * f;
  const Eigen::Vector3d tau = wrench.tail<3>();

  Vec17 d;
  d.segment<3>(0) = x.v;
  d.segment<3>(3) = acceleration(x, f_ext);
  const Eigen::Quaterniond w(0.0, x.omega.x(), x.omega.y(), x.omega.z());
  const Eigen::Quaterniond qd = q_raw * w;
  d.segment<4>(6) << 0.5 * qd.w(), 0.5 * qd.x(), 0.5 * qd.y(), 0.5 * qd.z();
  d.segment<3>(10) = inertia_inv_ * (tau - x.omega.cross(inertia_ * x.omega));
  for (int i = 0; i < 4; ++i) {
    const double e = cmd[i] - x.rotor_speeds[i];
    const double tc = e >= 0 ? params_.motor_time_constant_up_s : params_.motor_time_constant_down_s;
    d(13 + i) = e / tc;
  }
  return d;
}

}  // namespace gust::sim
