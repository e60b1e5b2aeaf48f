#include "gust/force_estimator/estimator_config.hpp"

#include <cmath>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::force_estimator {

namespace {
using validate::num;
using validate::issue;
using validate::pos;
using validate::nonneg;
}  // namespace

std::optional<ConfigIssue> EstimatorConfig::validate() const {
  struct Positive {
    const char* key;
    double value;
  };
  const Positive positives[] = {
      {"vehicle.mass_kg", mass_kg},
      {"vehicle.thrust_coefficient", thrust_coefficient},
      {"imu.rate_hz", imu_rate_hz},
      {"imu.accel_noise_sigma", accel_noise_sigma},
      {"imu.gyro_noise_sigma", gyro_noise_sigma},
      {"imu.accel_bias_random_walk", accel_bias_random_walk},
      {"imu.gyro_bias_random_walk", gyro_bias_random_walk},
      {"thrust.rate_hz", rotor_rate_hz},
      {"thrust.noise_sigma", thrust_noise_sigma},
      {"thrust.lateral_noise_sigma", thrust_lateral_noise_sigma},
      {"pose.position_sigma", pose_position_sigma},
      {"pose.attitude_sigma", pose_attitude_sigma},
      {"window.keyframe_period_s", keyframe_period_s},
      {"window.min_keyframe_interval_s", min_keyframe_interval_s},
      {"force.random_walk", force_random_walk},
      {"init.position_sigma", init_position_sigma},
      {"init.attitude_sigma", init_attitude_sigma},
      {"init.velocity_sigma", init_velocity_sigma},
      {"init.accel_bias_sigma", init_accel_bias_sigma},
      {"init.gyro_bias_sigma", init_gyro_bias_sigma},
      {"init.force_sigma", init_force_sigma},
      {"solver.max_solve_time_s", max_solve_time_s},
      {"solver.repropagate_accel_bias", repropagate_accel_bias},
      {"solver.repropagate_gyro_bias", repropagate_gyro_bias},
      {"validity.max_force_sigma", valid_max_force_sigma},
      {"input.max_imu_gap_s", max_imu_gap_s},
      {"input.max_rotor_gap_s", max_rotor_gap_s},
      {"input.buffer_s", buffer_s},
  };
  for (const auto& p : positives)
    if (!pos(p.value)) return issue(p.key, p.value, "> 0");
  if (!nonneg(drag_coefficient)) return issue("vehicle.drag_coefficient", drag_coefficient, ">= 0");
  if (!nonneg(force_huber)) return issue("force.huber", force_huber, ">= 0 (0: quadratic)");
  if (!nonneg(max_rotor_wait_s)) return issue("input.max_rotor_wait_s", max_rotor_wait_s, ">= 0");
  if (window_size < 3 || window_size > 50)
    return issue("window.size", window_size, "in [3, 50]");
  if (max_iterations < 1 || max_iterations > 100)
    return issue("solver.max_iterations", max_iterations, "in [1, 100]");
  if (valid_min_keyframes < 1)
    return issue("validity.min_keyframes", valid_min_keyframes, ">= 1");
  if (trust_region != "dogleg" && trust_region != "levenberg_marquardt")
    return ConfigIssue{"solver.trust_region",
                       "'" + trust_region + "' must be one of dogleg, levenberg_marquardt"};
  if (min_keyframe_interval_s >= keyframe_period_s)
    return issue("window.min_keyframe_interval_s", min_keyframe_interval_s,
                 "< window.keyframe_period_s (" + num(keyframe_period_s) + ")");
  if (!(pose_timeout_s > keyframe_period_s) || !std::isfinite(pose_timeout_s))
    return issue("pose.timeout_s", pose_timeout_s,
                 "> window.keyframe_period_s (" + num(keyframe_period_s) + ")");
  if (buffer_s < window_size * keyframe_period_s)
    return issue("input.buffer_s", buffer_s,
                 ">= window.size x window.keyframe_period_s (" +
                     num(window_size * keyframe_period_s) + ")");
  return std::nullopt;
}

EstimatorConfig EstimatorConfig::load(const ConfigNode& node) {
  EstimatorConfig c;
  const ConfigNode veh = node.child("vehicle");
  c.mass_kg = veh.get<double>("mass_kg", c.mass_kg, positive());
  c.thrust_coefficient = veh.get<double>("thrust_coefficient", c.thrust_coefficient, positive());
  c.drag_coefficient = veh.get<double>("drag_coefficient", c.drag_coefficient, non_negative());
  const ConfigNode imu = node.child("imu");
  c.imu_rate_hz = imu.get<double>("rate_hz", c.imu_rate_hz, positive());
  c.accel_noise_sigma = imu.get<double>("accel_noise_sigma", c.accel_noise_sigma, positive());
  c.gyro_noise_sigma = imu.get<double>("gyro_noise_sigma", c.gyro_noise_sigma, positive());
  c.accel_bias_random_walk =
      imu.get<double>("accel_bias_random_walk", c.accel_bias_random_walk, positive());
  c.gyro_bias_random_walk =
      imu.get<double>("gyro_bias_random_walk", c.gyro_bias_random_walk, positive());
  const ConfigNode thr = node.child("thrust");
  c.rotor_rate_hz = thr.get<double>("rate_hz", c.rotor_rate_hz, positive());
  c.thrust_noise_sigma = thr.get<double>("noise_sigma", c.thrust_noise_sigma, positive());
  c.thrust_lateral_noise_sigma =
      thr.get<double>("lateral_noise_sigma", c.thrust_lateral_noise_sigma, positive());
  const ConfigNode pose = node.child("pose");
  c.pose_position_sigma = pose.get<double>("position_sigma", c.pose_position_sigma, positive());
  c.pose_attitude_sigma = pose.get<double>("attitude_sigma", c.pose_attitude_sigma, positive());
  c.pose_timeout_s = pose.get<double>("timeout_s", c.pose_timeout_s, positive());
  const ConfigNode win = node.child("window");
  c.window_size = win.get<int>("size", c.window_size, in_range(3, 50));
  c.keyframe_period_s = win.get<double>("keyframe_period_s", c.keyframe_period_s, positive());
  c.min_keyframe_interval_s =
      win.get<double>("min_keyframe_interval_s", c.min_keyframe_interval_s, positive());
  const ConfigNode force = node.child("force");
  c.force_random_walk = force.get<double>("random_walk", c.force_random_walk, positive());
  c.force_huber = force.get<double>("huber", c.force_huber, non_negative());
  const ConfigNode init = node.child("init");
  c.init_position_sigma = init.get<double>("position_sigma", c.init_position_sigma, positive());
  c.init_attitude_sigma = init.get<double>("attitude_sigma", c.init_attitude_sigma, positive());
  c.init_velocity_sigma = init.get<double>("velocity_sigma", c.init_velocity_sigma, positive());
  c.init_accel_bias_sigma =
      init.get<double>("accel_bias_sigma", c.init_accel_bias_sigma, positive());
  c.init_gyro_bias_sigma = init.get<double>("gyro_bias_sigma", c.init_gyro_bias_sigma, positive());
  c.init_force_sigma = init.get<double>("force_sigma", c.init_force_sigma, positive());
  const ConfigNode sol = node.child("solver");
  c.max_iterations = sol.get<int>("max_iterations", c.max_iterations, in_range(1, 100));
  c.max_solve_time_s = sol.get<double>("max_solve_time_s", c.max_solve_time_s, positive());
  c.trust_region = sol.get<std::string>("trust_region", c.trust_region,
                                        one_of({"dogleg", "levenberg_marquardt"}));
  c.repropagate_accel_bias =
      sol.get<double>("repropagate_accel_bias", c.repropagate_accel_bias, positive());
  c.repropagate_gyro_bias =
      sol.get<double>("repropagate_gyro_bias", c.repropagate_gyro_bias, positive());
  const ConfigNode val = node.child("validity");
  c.valid_min_keyframes = val.get<int>("min_keyframes", c.valid_min_keyframes, positive_int());
  c.valid_max_force_sigma = val.get<double>("max_force_sigma", c.valid_max_force_sigma, positive());
  const ConfigNode in = node.child("input");
  c.max_imu_gap_s = in.get<double>("max_imu_gap_s", c.max_imu_gap_s, positive());
  c.max_rotor_gap_s = in.get<double>("max_rotor_gap_s", c.max_rotor_gap_s, positive());
  c.max_rotor_wait_s = in.get<double>("max_rotor_wait_s", c.max_rotor_wait_s, non_negative());
  c.buffer_s = in.get<double>("buffer_s", c.buffer_s, positive());
  if (const auto bad = c.validate()) node.fail(bad->key, bad->message);
  return c;
}

}  // namespace gust::force_estimator
