// Runs SlidingWindowEstimator on the simulator (gust_sim_lib) in one process: a figure-8
// reference flown by the simulator's autopilot, piecewise-constant world-frame force
// steps, noisy sensors, optional pose dropouts, and the truth for evaluation. Shared by
// the tests and the bench (target gust_force_estimator_sim; no DDS).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <utility>
#include <vector>

#include "gust/force_estimator/sliding_window_estimator.hpp"
#include "gust/sim/autopilot.hpp"
#include "gust/sim/scenario.hpp"

namespace gust::force_estimator {

// Lemniscate of Gerono around `center`: (hx sin(phi), hy sin(2 phi)), phase rate ramped
// linearly from 0 over ramp_s after start_s, then constant so the mean speed is `speed`;
// yaw = yaw_amplitude sin(2 pi t / yaw_period_s) (not along the path: the attitude varies
// independently of the velocity, which separates the accelerometer bias from the force).
struct Figure8 {
  Eigen::Vector3d center{0.0, 0.0, 1.5};  // m, world
  double half_x = 2.0;                    // m
  double half_y = 1.0;                    // m
  double speed = 1.0;                     // m/s, mean over a lap
  double ramp_s = 2.0;                    // s
  double start_s = 1.0;                   // s
  double yaw_amplitude = 1.0;             // rad
  double yaw_period_s = 9.0;              // s
};
sim::Setpoint figure8_setpoint(const Figure8& f, TimeNs t);

// From t_s on, the world-frame external force (mass-normalised) is `force`.
struct ForceStep {
  double t_s = 0.0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
};

struct SimRunOptions {
  uint64_t seed = 7;
  double duration_s = 30.0;
  Figure8 path;
  std::vector<ForceStep> steps;
  Eigen::Vector3d accel_bias{0.05, -0.03, 0.08};  // m/s^2, body, constant (no random walk)
  double imu_accel_sigma = 0.05;       // m/s^2 per sample at 400 Hz
  double thrust_sigma = 0.2;           // m/s^2 per rotor-speed sample, at hover
  double pose_position_sigma = 0.01;   // m
  double pose_attitude_sigma = 0.5 * M_PI / 180.0;  // rad
  double pose_latency_s = 0.0;
  std::vector<std::pair<double, double>> pose_dropouts;  // [from, to) s: no poses delivered
  // The estimator's k_f relative to the simulator's (1.05: 5 % too high).
  double thrust_coefficient_scale = 1.0;
};

// The scenario the run flies (exposed for tests that check it).
sim::Scenario make_scenario(const SimRunOptions& o);
// An estimator configuration whose noise and vehicle model match the scenario.
EstimatorConfig matched_config(const SimRunOptions& o);

struct KeyframeRecord {
  ForceEstimate estimate;
  Eigen::Vector3d true_force = Eigen::Vector3d::Zero();     // world, at the keyframe stamp
  Eigen::Vector3d true_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d true_velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond true_orientation = Eigen::Quaterniond::Identity();
  double true_thrust = 0.0;  // m/s^2, sum k_f w^2 / m with the true k_f and rotor speeds
};

struct SimRunResult {
  std::vector<KeyframeRecord> keyframes;
  std::vector<SolveSummary> summaries;
  DropCounters drops;
  int64_t resets = 0;
  Eigen::Vector3d true_accel_bias = Eigen::Vector3d::Zero();
  double odometry_position_rmse_m = 0.0;  // at IMU rate, after the first valid estimate
  int odometry_samples = 0;
};

// config: the estimator's; nullptr -> matched_config(o).
SimRunResult run_on_sim(const SimRunOptions& o, const EstimatorConfig* config = nullptr);

struct ForceMetrics {
  Eigen::Vector3d rmse_per_axis = Eigen::Vector3d::Zero();  // valid keyframes, t >= eval_start_s,
                                                            // excluding exclude_s after steps
  std::vector<double> settle_ms;  // per step: to within settle_tol on every axis, for good
  double settle_ms_max = 0.0;
  double bias_error_max = 0.0;    // max |b_a error| over axes, t >= bias_eval_start_s
  double position_rmse_m = 0.0;   // keyframe positions, valid keyframes
  double nees_mean = 0.0;         // mean of |err / sigma|^2 / 3 over the RMSE keyframes
  double within_3sigma = 0.0;     // fraction of RMSE keyframe axes with |err| <= 3 sigma
  double solve_ms_median = 0.0, solve_ms_max = 0.0;
  int samples = 0;
};
ForceMetrics evaluate(const SimRunResult& r, const std::vector<ForceStep>& steps,
                      double eval_start_s = 3.0, double exclude_s = 0.3, double settle_tol = 0.2,
                      double bias_eval_start_s = 5.0);

}  // namespace gust::force_estimator
