// Sensor models of the simulator. Each takes the interpolated true state at its sample
// stamp and adds its own noise from its own std::mt19937_64 (seeded by the Simulator from
// the scenario seed): no global RNG, no clock.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <random>
#include <vector>

#include "gust/core/time.hpp"
#include "gust/sim/world.hpp"

namespace gust::sim {

// Defaults: RotorS' ADIS16448-like IMU. Per-sample white-noise sigma = density * sqrt(rate);
// the bias walks by random_walk * sqrt(1 / rate) per sample.
struct ImuParams {
  double rate_hz = 400.0;
  double accel_noise_density = 0.004;        // m/s^2 / sqrt(Hz)
  double gyro_noise_density = 3.394e-4;      // rad/s / sqrt(Hz)
  double accel_bias_random_walk = 0.006;     // m/s^3 / sqrt(Hz)
  double gyro_bias_random_walk = 3.8785e-5;  // rad/s^2 / sqrt(Hz)
  Eigen::Vector3d accel_bias_initial = Eigen::Vector3d::Zero();  // m/s^2, body
  Eigen::Vector3d gyro_bias_initial = Eigen::Vector3d::Zero();   // rad/s, body
};

struct RotorSpeedParams {
  double rate_hz = 100.0;
  double noise_sigma = 1.0;  // rad/s, white, per rotor (ESC telemetry)
};

// Stands in for visual odometry: noisy pose, optionally late.
struct PoseParams {
  double rate_hz = 20.0;
  double position_sigma = 0.01;   // m, per axis
  double attitude_sigma = 0.005;  // rad, per axis of a small rotation (body frame)
  double latency_s = 0.0;         // s, the sample is available this long after capture
};

struct DepthParams {
  bool enabled = true;
  double rate_hz = 15.0;
  DepthCameraModel camera;
  double noise_sigma = 0.01;  // m, white, along the ray
  // Camera mount in the body frame; pitch > 0 tilts the optical axis down.
  Eigen::Vector3d mount_position{0.1, 0.0, 0.0};  // m
  double mount_pitch_deg = 0.0;
};

struct GroundTruthParams {
  double rate_hz = 100.0;
};

struct SensorParams {
  ImuParams imu;
  RotorSpeedParams rotor_speeds;
  PoseParams pose;
  DepthParams depth;
  GroundTruthParams ground_truth;
};

// True state at one instant: for evaluation only (topic ground_truth).
struct GroundTruthSample {
  TimeNs stamp = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // m, world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s, body
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();      // m/s^2, world (gravity included)
  // m/s^2, world: what a model with the nominal mass sees as external force: the field
  // plus the payload mass' equivalent (-(m_p / m) * thrust / M along body z).
  Eigen::Vector3d external_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d commanded_acceleration = Eigen::Vector3d::Zero();  // m/s^2, autopilot a_cmd
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();            // rad/s
  double clearance = 0.0;  // m, body ellipsoid to the nearest obstacle (World::clearance_ellipsoid)
};

struct ImuSample {
  TimeNs stamp = 0;
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // m/s^2, body specific force (+g on z at hover)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // rad/s, body
};

struct RotorSpeedSample {
  TimeNs stamp = 0;
  Eigen::Vector4d speeds = Eigen::Vector4d::Zero();  // rad/s, >= 0, quadrotor.hpp order
};

struct PoseSample {
  TimeNs stamp = 0;      // capture time
  TimeNs available = 0;  // stamp + latency: when it leaves the sensor
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m, world
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  double position_sigma = 0.0;
  double attitude_sigma = 0.0;
};

struct DepthCloud {
  TimeNs stamp = 0;  // capture time
  Eigen::Vector3d sensor_position = Eigen::Vector3d::Zero();               // m, world
  Eigen::Quaterniond sensor_orientation = Eigen::Quaterniond::Identity();  // sensor -> world
  std::vector<Eigen::Vector3f> points;  // m, sensor frame (x forward), returns only
};

// Interpolation between two truth samples (alpha in [0, 1]; slerp for the attitude).
GroundTruthSample interpolate(const GroundTruthSample& a, const GroundTruthSample& b, double alpha);

class ImuModel {
 public:
  ImuModel(const ImuParams& params, uint64_t seed);
  ImuSample sample(const GroundTruthSample& truth);  // advances the bias walk by 1 / rate
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }

 private:
  ImuParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  Eigen::Vector3d accel_bias_, gyro_bias_;
};

class RotorSpeedSensor {
 public:
  RotorSpeedSensor(const RotorSpeedParams& params, uint64_t seed);
  RotorSpeedSample sample(const GroundTruthSample& truth);

 private:
  RotorSpeedParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
};

class PoseSensor {
 public:
  PoseSensor(const PoseParams& params, uint64_t seed);
  PoseSample sample(const GroundTruthSample& truth);

 private:
  PoseParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
};

class DepthSensor {
 public:
  DepthSensor(const DepthParams& params, uint64_t seed);
  DepthCloud capture(const World& world, const GroundTruthSample& truth);

 private:
  DepthParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  std::vector<Eigen::Vector3d> rays_;  // sensor frame, per pixel
  Eigen::Matrix3d mount_rotation_;
  std::vector<float> ranges_;  // scratch
};

}  // namespace gust::sim
