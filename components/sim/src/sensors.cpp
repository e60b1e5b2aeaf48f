#include "gust/sim/sensors.hpp"

#include <cmath>

#include "gust/core/math.hpp"

namespace gust::sim {

GroundTruthSample interpolate(const GroundTruthSample& a, const GroundTruthSample& b, double alpha) {
  GroundTruthSample s;
  auto lerp = [alpha](const auto& x, const auto& y) { return (x + alpha * (y - x)).eval(); };
  s.stamp = a.stamp + static_cast<TimeNs>(std::llround(alpha * static_cast<double>(b.stamp - a.stamp)));
  s.position = lerp(a.position, b.position);
  s.velocity = lerp(a.velocity, b.velocity);
  s.orientation = a.orientation.slerp(alpha, b.orientation);
  s.angular_velocity = lerp(a.angular_velocity, b.angular_velocity);
  s.acceleration = lerp(a.acceleration, b.acceleration);
  s.external_force = lerp(a.external_force, b.external_force);
  s.commanded_acceleration = lerp(a.commanded_acceleration, b.commanded_acceleration);
  s.rotor_speeds = lerp(a.rotor_speeds, b.rotor_speeds);
  s.clearance = a.clearance + alpha * (b.clearance - a.clearance);
  return s;
}

ImuModel::ImuModel(const ImuParams& params, uint64_t seed)
    : params_(params),
      rng_(seed),
      accel_bias_(params.accel_bias_initial),
      gyro_bias_(params.gyro_bias_initial) {}

ImuSample ImuModel::sample(const GroundTruthSample& truth) {
  const double dt = 1.0 / params_.rate_hz;
  const double sa = params_.accel_noise_density * std::sqrt(params_.rate_hz);
  const double sg = params_.gyro_noise_density * std::sqrt(params_.rate_hz);
  const double wa = params_.accel_bias_random_walk * std::sqrt(dt);
  const double wg = params_.gyro_bias_random_walk * std::sqrt(dt);
  auto noise = [this](double sigma) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = sigma * n_(rng_);
    return v;
  };
  accel_bias_ += noise(wa);
  gyro_bias_ += noise(wg);
  ImuSample s;
  s.stamp = truth.stamp;
  const Eigen::Matrix3d R = truth.orientation.toRotationMatrix();
  s.accel = R.transpose() * (truth.acceleration + kGravity * Eigen::Vector3d::UnitZ()) +
            accel_bias_ + noise(sa);
  s.gyro = truth.angular_velocity + gyro_bias_ + noise(sg);
  return s;
}

RotorSpeedSensor::RotorSpeedSensor(const RotorSpeedParams& params, uint64_t seed)
    : params_(params), rng_(seed) {}

RotorSpeedSample RotorSpeedSensor::sample(const GroundTruthSample& truth) {
  RotorSpeedSample s;
  s.stamp = truth.stamp;
  for (int i = 0; i < 4; ++i)
    s.speeds[i] = std::max(0.0, truth.rotor_speeds[i] + params_.noise_sigma * n_(rng_));
  return s;
}

PoseSensor::PoseSensor(const PoseParams& params, uint64_t seed) : params_(params), rng_(seed) {}

PoseSample PoseSensor::sample(const GroundTruthSample& truth) {
  PoseSample s;
  s.stamp = truth.stamp;
  s.available = truth.stamp + from_sec(params_.latency_s);
  Eigen::Vector3d dp, dth;
  for (int i = 0; i < 3; ++i) dp[i] = params_.position_sigma * n_(rng_);
  for (int i = 0; i < 3; ++i) dth[i] = params_.attitude_sigma * n_(rng_);
  s.position = truth.position + dp;
  const double ang = dth.norm();
  const Eigen::Quaterniond dq =
      ang > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(ang, dth / ang)) : Eigen::Quaterniond::Identity();
  s.orientation = (truth.orientation * dq).normalized();
  s.position_sigma = params_.position_sigma;
  s.attitude_sigma = params_.attitude_sigma;
  return s;
}

DepthSensor::DepthSensor(const DepthParams& params, uint64_t seed)
    : params_(params), rng_(seed), mount_rotation_(rot_y(params.mount_pitch_deg * M_PI / 180.0)) {
  const DepthCameraModel& c = params_.camera;
  rays_.reserve(static_cast<size_t>(c.width) * c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) rays_.push_back(c.ray(u, v));
}

DepthCloud DepthSensor::capture(const World& world, const GroundTruthSample& truth) {
  const Eigen::Matrix3d R = truth.orientation.toRotationMatrix();
  DepthCloud cloud;
  cloud.stamp = truth.stamp;
  cloud.sensor_position = truth.position + R * params_.mount_position;
  const Eigen::Matrix3d R_ws = R * mount_rotation_;
  cloud.sensor_orientation = Eigen::Quaterniond(R_ws).normalized();
  world.render_ranges(params_.camera, cloud.sensor_position, R_ws, &ranges_);
  const double lo = params_.camera.range_min, hi = params_.camera.range_max;
  cloud.points.reserve(ranges_.size());
  for (size_t i = 0; i < ranges_.size(); ++i) {
    if (!std::isfinite(ranges_[i])) continue;
    const double r = ranges_[i] + params_.noise_sigma * n_(rng_);
    if (r < lo || r > hi) continue;
    cloud.points.push_back((rays_[i] * r).cast<float>());
  }
  return cloud;
}

}  // namespace gust::sim
