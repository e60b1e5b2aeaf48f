// Configuration of SlidingWindowEstimator: a plain struct with documented defaults, loaded
// strictly from YAML (config/force_estimator.yaml, node `estimator`) by
// EstimatorConfig::load. Noise is given as per-sample sigmas at the nominal sensor rate
// (what a data sheet or the simulator's scenario states); the estimator converts them to
// densities with that rate. Defaults: the simulator's hummingbird and its default sensors.
#pragma once

#include <optional>
#include <string>

#include "gust/core/validate.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::force_estimator {

using ConfigIssue = gust::ConfigIssue;  // gust/core/validate.hpp

struct EstimatorConfig {
  // --- vehicle (`vehicle.*`)
  double mass_kg = 0.745;                   // nominal mass m; forces are per this mass
  double thrust_coefficient = 8.54858e-6;   // k_f, N / (rad/s)^2: T = sum k_f w_i^2 / m
  double drag_coefficient = 0.33;           // k_d, 1/s: body-frame rotor drag -k_d (vx, vy, 0)

  // --- IMU (`imu.*`)
  double imu_rate_hz = 400.0;                // nominal rate, converts sigmas to densities
  double accel_noise_sigma = 0.08;           // m/s^2, per sample
  double gyro_noise_sigma = 6.8e-3;          // rad/s, per sample
  double accel_bias_random_walk = 6e-3;      // m/s^3/sqrt(Hz)
  double gyro_bias_random_walk = 4e-5;       // rad/s^2/sqrt(Hz)

  // --- thrust from rotor speeds (`thrust.*`)
  double rotor_rate_hz = 100.0;              // nominal rate of rotor_speeds
  double thrust_noise_sigma = 0.2;           // m/s^2 per sample, collective, along body z
  // m/s^2 per sample, body x/y: unmodelled thrust tilt and rotor effects. Keeps the
  // dynamics factor from trusting the thrust direction more than the model deserves.
  double thrust_lateral_noise_sigma = 0.05;

  // --- pose measurements (`pose.*`)
  double pose_position_sigma = 0.01;   // m, used when a measurement carries no valid sigma
  double pose_attitude_sigma = 0.01;   // rad, idem
  // s: without a pose for this long (measured on IMU time after the newest keyframe) the
  // window goes on with pose-less keyframes (IMU + dynamics only, status kDegraded). Must
  // exceed the pose latency plus one keyframe period.
  double pose_timeout_s = 0.15;

  // --- window (`window.*`)
  int window_size = 10;                    // keyframes solved together, in [3, 50]
  double keyframe_period_s = 0.05;         // s, pose-less keyframes in degraded mode
  double min_keyframe_interval_s = 0.02;   // s, a closer pose is dropped (too_close)

  // --- external force model (`force.*`)
  double force_random_walk = 0.2;   // m/s^2/sqrt(s): F_j - F_i ~ N(0, q^2 dt)
  // Huber threshold on the whitened random-walk residual (0: quadratic). Robust (L1 for
  // large changes): a step goes through within a keyframe or two while the thrust noise
  // stays smoothed; a quadratic walk would trade one for the other.
  double force_huber = 1.0;

  // --- initialisation prior on the first keyframe (`init.*`); p, q come from the pose
  double init_position_sigma = 1.0;      // m
  double init_attitude_sigma = 0.2;      // rad
  double init_velocity_sigma = 1.0;      // m/s, v0 = 0
  double init_accel_bias_sigma = 0.2;    // m/s^2, b_a0 = 0
  double init_gyro_bias_sigma = 0.02;    // rad/s, b_g0 = 0
  double init_force_sigma = 3.0;         // m/s^2, F0 = 0

  // --- solver (`solver.*`)
  int max_iterations = 8;
  double max_solve_time_s = 0.02;        // s, Ceres wall-time cap per solve
  std::string trust_region = "dogleg";   // dogleg | levenberg_marquardt
  // Re-preintegrate an interval when its start bias moved this far from the linearisation
  // point (the first-order bias correction is then no longer accurate).
  double repropagate_accel_bias = 0.1;   // m/s^2
  double repropagate_gyro_bias = 0.01;   // rad/s

  // --- validity of the published force (`validity.*`)
  int valid_min_keyframes = 10;          // keyframes since (re)initialisation
  double valid_max_force_sigma = 0.5;    // m/s^2, every axis

  // --- input handling (`input.*`)
  double max_imu_gap_s = 0.05;       // s, a longer IMU gap inside an interval resets the window
  double max_rotor_gap_s = 0.05;     // s, no dynamics factor over a longer rotor gap
  double max_rotor_wait_s = 0.03;    // s of IMU time a keyframe waits for rotor speeds
  double buffer_s = 2.0;             // s, raw samples kept before the window start

  // First field that breaks its rule (single-field and cross-field), or nullopt.
  std::optional<ConfigIssue> validate() const;
  // Reads the keys above (all optional) from `node`; throws gust::ConfigError naming the
  // file, key, value and rule on a bad value or failed validate(). Unknown keys are
  // rejected by the caller's finish().
  static EstimatorConfig load(const ConfigNode& node);
};

}  // namespace gust::force_estimator
