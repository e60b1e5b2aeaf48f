#include "gust/sim/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gust::sim {

const char* to_string(AutopilotMode m) {
  switch (m) {
    case AutopilotMode::kHoldStart: return "hold_start";
    case AutopilotMode::kTracking: return "tracking";
    case AutopilotMode::kHold: return "hold";
    case AutopilotMode::kLanding: return "landing";
    case AutopilotMode::kLanded: return "landed";
  }
  return "unknown";
}

Autopilot::Autopilot(const AutopilotParams& params, const VehicleParams& vehicle,
                     const Eigen::Vector3d& start_position, double start_yaw)
    : params_(params), vehicle_(vehicle) {
  auto pos3 = [](const Eigen::Vector3d& v) { return (v.array() > 0).all(); };
  if (!pos3(params.kp) || !pos3(params.kv) || !pos3(params.k_attitude) || !pos3(params.k_rate))
    throw std::invalid_argument("Autopilot: gains must be > 0");
  if (!(params.max_tilt_deg > 0 && params.max_tilt_deg <= 80))
    throw std::invalid_argument("Autopilot: max_tilt_deg must be in (0, 80]");
  if (!(params.max_body_rate > 0) || !(params.observer_time_constant_s > 0) ||
      !(params.observer_limit > 0) || !(params.max_extrapolation_s > 0) || !(params.land_speed_mps > 0))
    throw std::invalid_argument(
        "Autopilot: rate limit, observer time constant/limit, max_extrapolation_s and land speed must be > 0");
  allocation_inv_ = allocation_matrix(vehicle).inverse();
  inertia_ = vehicle.inertia_kgm2.asDiagonal();
  start_.position = start_position;
  start_.yaw = start_yaw;
}

void Autopilot::accept(const Setpoint& sp, TimeNs /*receive_time*/) {
  if (mode_ == AutopilotMode::kLanded) return;  // a landed vehicle stays down: the flight is over
  last_ = sp;
  mode_ = AutopilotMode::kTracking;
}

void Autopilot::hold(TimeNs t) {
  if (mode_ == AutopilotMode::kLanded) return;
  hold_ = reference(t);
  hold_.velocity.setZero();
  hold_.acceleration.setZero();
  hold_.yaw_rate = 0.0;
  mode_ = AutopilotMode::kHold;
}

void Autopilot::land(TimeNs t) {
  if (mode_ == AutopilotMode::kLanded || mode_ == AutopilotMode::kLanding) return;
  if (mode_ != AutopilotMode::kHold) hold(t);
  land_start_ = t;
  mode_ = AutopilotMode::kLanding;
}

void Autopilot::set_landed() { mode_ = AutopilotMode::kLanded; }

Reference Autopilot::reference(TimeNs t) const {
  switch (mode_) {
    case AutopilotMode::kHoldStart:
      return start_;
    case AutopilotMode::kTracking: {
      const double dt = std::clamp(to_sec(t - last_.stamp), 0.0, params_.max_extrapolation_s);
      Reference r;
      r.position = last_.position + last_.velocity * dt + 0.5 * last_.acceleration * dt * dt;
      r.velocity = last_.velocity + last_.acceleration * dt;
      r.acceleration = last_.acceleration;
      r.yaw = wrap_angle(last_.yaw + last_.yaw_rate * dt);
      r.yaw_rate = last_.yaw_rate;
      return r;
    }
    case AutopilotMode::kLanding: {
      Reference r = hold_;
      r.position.z() -= params_.land_speed_mps * std::max(0.0, to_sec(t - land_start_));
      r.velocity.z() = -params_.land_speed_mps;
      return r;
    }
    case AutopilotMode::kHold:
    case AutopilotMode::kLanded:
      break;
  }
  return hold_;
}

Eigen::Vector3d Autopilot::model_accel(const QuadrotorState& x) const {
  const Eigen::Matrix3d R = x.q.toRotationMatrix();
  const double thrust = vehicle_.thrust_coefficient * x.rotor_speeds.squaredNorm();
  Eigen::Vector3d vb = R.transpose() * x.v;
  vb.z() = 0.0;
  return R.col(2) * (thrust / vehicle_.mass_kg) - kGravity * Eigen::Vector3d::UnitZ() -
         vehicle_.drag_coefficient * (R * vb);
}

Eigen::Vector4d Autopilot::mix(double thrust, const Eigen::Vector3d& torque) const {
  const double kf = vehicle_.thrust_coefficient;
  const double f_min = kf * vehicle_.rotor_speed_min * vehicle_.rotor_speed_min;
  const double f_max = kf * vehicle_.rotor_speed_max * vehicle_.rotor_speed_max;
  Eigen::Vector4d f = (allocation_inv_ * Eigen::Vector4d(thrust, 0, 0, 0)).cwiseMax(f_min).cwiseMin(f_max);
  // Largest share s in [0, 1] of a torque's rotor forces that keeps all rotors in range:
  // roll/pitch first, yaw with what is left.
  auto add_scaled = [&](const Eigen::Vector4d& df) {
    double s = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (df[i] > 1e-12) s = std::min(s, (f_max - f[i]) / df[i]);
      if (df[i] < -1e-12) s = std::min(s, (f_min - f[i]) / df[i]);
    }
    f += std::max(s, 0.0) * df;
  };
  add_scaled(allocation_inv_ * Eigen::Vector4d(0, torque.x(), torque.y(), 0));
  add_scaled(allocation_inv_ * Eigen::Vector4d(0, 0, 0, torque.z()));
  Eigen::Vector4d w;
  for (int i = 0; i < 4; ++i)
    w[i] = std::clamp(std::sqrt(std::max(f[i], 0.0) / kf), vehicle_.rotor_speed_min,
                      vehicle_.rotor_speed_max);
  return w;
}

AutopilotOutput Autopilot::update(const QuadrotorState& x, TimeNs t, double dt) {
  AutopilotOutput out;
  out.mode = mode_;
  out.reference = reference(t);
  const double m = vehicle_.mass_kg;
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  if (out.mode == AutopilotMode::kLanded) {
    out.rotor_speed_cmd.setConstant(vehicle_.rotor_speed_min);
    out.accel_cmd = -kGravity * ez;
    out.attitude_des = x.q;
    return out;
  }
  const Eigen::Matrix3d R = x.q.toRotationMatrix();

  if (params_.observer) {
    const Eigen::Vector3d a_model = model_accel(x);
    if (obs_init_ && dt > 0) {
      const Eigen::Vector3d a_meas = (x.v - prev_v_) / dt;
      const Eigen::Vector3d residual = a_meas - 0.5 * (a_model + prev_model_accel_);
      const double k = dt / (params_.observer_time_constant_s + dt);
      disturbance_ += k * (residual - disturbance_);
      disturbance_ = disturbance_.cwiseMax(-params_.observer_limit).cwiseMin(params_.observer_limit);
    }
    obs_init_ = true;
    prev_v_ = x.v;
    prev_model_accel_ = a_model;
  }
  out.disturbance = disturbance_;

  const Reference& ref = out.reference;
  Eigen::Vector3d a_des = ref.acceleration + params_.kp.cwiseProduct(ref.position - x.p) +
                          params_.kv.cwiseProduct(ref.velocity - x.v);
  if (params_.drag_compensation) {
    Eigen::Vector3d vb = R.transpose() * x.v;
    vb.z() = 0.0;
    a_des += vehicle_.drag_coefficient * (R * vb);
  }
  if (params_.observer) a_des -= disturbance_;

  Eigen::Vector3d f = m * (a_des + kGravity * ez);
  f.z() = std::max(f.z(), 0.1 * m * kGravity);  // never command a free fall
  const double max_xy = f.z() * std::tan(params_.max_tilt_deg * M_PI / 180.0);
  const double fxy = f.head<2>().norm();
  if (fxy > max_xy) f.head<2>() *= max_xy / fxy;

  const Eigen::Vector3d z_des = f.normalized();
  const double thrust = std::max(f.dot(R.col(2)), 0.0);
  const Eigen::Vector3d x_c(std::cos(ref.yaw), std::sin(ref.yaw), 0.0);
  const Eigen::Vector3d y_des = z_des.cross(x_c).normalized();
  const Eigen::Vector3d x_des = y_des.cross(z_des);
  Eigen::Matrix3d R_des;
  R_des << x_des, y_des, z_des;
  out.attitude_des = Eigen::Quaterniond(R_des);
  out.thrust_cmd_n = thrust;
  out.accel_cmd = z_des * (thrust / m) - kGravity * ez;

  Eigen::Quaterniond q_e = x.q.conjugate() * out.attitude_des;
  if (q_e.w() < 0) q_e.coeffs() *= -1.0;
  Eigen::Vector3d rate_cmd = params_.k_attitude.cwiseProduct(2.0 * q_e.vec()) +
                             R.transpose() * (ref.yaw_rate * ez);
  rate_cmd = rate_cmd.cwiseMax(-params_.max_body_rate).cwiseMin(params_.max_body_rate);
  out.rate_cmd = rate_cmd;

  const Eigen::Vector3d alpha = params_.k_rate.cwiseProduct(rate_cmd - x.omega);
  const Eigen::Vector3d torque = inertia_ * alpha + x.omega.cross(inertia_ * x.omega);
  out.rotor_speed_cmd = mix(thrust, torque);
  return out;
}

}  // namespace gust::sim
