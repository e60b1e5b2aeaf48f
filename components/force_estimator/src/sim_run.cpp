#include "gust/force_estimator/sim_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gust/core/math.hpp"
#include "gust/sim/simulator.hpp"

namespace gust::force_estimator {

namespace {

double figure8_rate(const Figure8& f) {
  // Phase rate giving the requested mean speed: mean of |dp/dphi| over a lap.
  const int n = 2000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * M_PI * (i + 0.5) / n;
    sum += std::hypot(f.half_x * std::cos(phi), 2.0 * f.half_y * std::cos(2.0 * phi));
  }
  return f.speed / (sum / n);
}

// Ground truth at stamp t (linear / slerp between the bracketing samples).
sim::GroundTruthSample truth_at(const std::vector<sim::GroundTruthSample>& g, TimeNs t) {
  auto it = std::lower_bound(g.begin(), g.end(), t,
                             [](const sim::GroundTruthSample& s, TimeNs x) { return s.stamp < x; });
  if (it == g.end()) return g.back();
  if (it->stamp == t || it == g.begin()) return *it;
  const auto& a = *(it - 1);
  const double w = static_cast<double>(t - a.stamp) / static_cast<double>(it->stamp - a.stamp);
  return sim::interpolate(a, *it, w);
}

}  // namespace

sim::Setpoint figure8_setpoint(const Figure8& f, TimeNs t) {
  const double w = figure8_rate(f);
  const double tau = to_sec(t) - f.start_s;
  double phi = 0, dphi = 0, ddphi = 0;
  if (tau > 0 && tau < f.ramp_s) {
    phi = 0.5 * w * tau * tau / f.ramp_s;
    dphi = w * tau / f.ramp_s;
    ddphi = w / f.ramp_s;
  } else if (tau >= f.ramp_s) {
    phi = w * (tau - 0.5 * f.ramp_s);
    dphi = w;
  }
  sim::Setpoint sp;
  sp.stamp = t;
  const double s1 = std::sin(phi), c1 = std::cos(phi), s2 = std::sin(2 * phi), c2 = std::cos(2 * phi);
  sp.position = f.center + Eigen::Vector3d(f.half_x * s1, f.half_y * s2, 0.0);
  const Eigen::Vector3d dp(f.half_x * c1, 2.0 * f.half_y * c2, 0.0);
  const Eigen::Vector3d ddp(-f.half_x * s1, -4.0 * f.half_y * s2, 0.0);
  sp.velocity = dp * dphi;
  sp.acceleration = ddp * dphi * dphi + dp * ddphi;
  const double wy = 2.0 * M_PI / f.yaw_period_s;
  sp.yaw = f.yaw_amplitude * std::sin(wy * to_sec(t));
  sp.yaw_rate = f.yaw_amplitude * wy * std::cos(wy * to_sec(t));
  return sp;
}

sim::Scenario make_scenario(const SimRunOptions& o) {
  sim::Scenario s;
  s.name = "force_estimator_figure8";
  s.origin = "sim_run.cpp";
  s.seed = o.seed;
  s.time_limit_s = o.duration_s + 10.0;
  s.start_position = o.path.center;
  s.start_yaw = 0.0;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  int k = 0;
  for (const ForceStep& st : o.steps) {
    sim::ForceZone z;
    z.name = "step" + std::to_string(k++);
    z.min = s.world.bounds_min;
    z.max = s.world.bounds_max;
    z.force = st.force - prev;
    z.ramp_s = 0.0;
    z.active_from_s = st.t_s;
    s.forces.zones.push_back(z);
    prev = st.force;
  }
  auto& imu = s.sensors.imu;
  imu.accel_noise_density = o.imu_accel_sigma / std::sqrt(imu.rate_hz);
  imu.accel_bias_initial = o.accel_bias;
  imu.accel_bias_random_walk = 0.0;  // constant: the truth is known for evaluation
  const auto& v = s.vehicle;
  const double w_hover = std::sqrt(v.mass_kg * kGravity / (4.0 * v.thrust_coefficient));
  // sigma_T = 4 k_f w sigma_w / m for four independent rotors at hover speed.
  s.sensors.rotor_speeds.noise_sigma = o.thrust_sigma * v.mass_kg / (4.0 * v.thrust_coefficient * w_hover);
  s.sensors.pose.position_sigma = o.pose_position_sigma;
  s.sensors.pose.attitude_sigma = o.pose_attitude_sigma;
  s.sensors.pose.latency_s = o.pose_latency_s;
  s.sensors.depth.enabled = false;
  return s;
}

EstimatorConfig matched_config(const SimRunOptions& o) {
  const sim::Scenario s = make_scenario(o);
  EstimatorConfig c;
  c.mass_kg = s.vehicle.mass_kg;
  c.thrust_coefficient = s.vehicle.thrust_coefficient * o.thrust_coefficient_scale;
  c.drag_coefficient = s.vehicle.drag_coefficient;
  c.imu_rate_hz = s.sensors.imu.rate_hz;
  c.accel_noise_sigma = o.imu_accel_sigma;
  c.gyro_noise_sigma = s.sensors.imu.gyro_noise_density * std::sqrt(s.sensors.imu.rate_hz);
  c.accel_bias_random_walk = 1e-3;  // the simulated bias is constant; keep a little slack
  c.gyro_bias_random_walk = s.sensors.imu.gyro_bias_random_walk;
  c.rotor_rate_hz = s.sensors.rotor_speeds.rate_hz;
  c.thrust_noise_sigma = o.thrust_sigma;
  c.pose_position_sigma = o.pose_position_sigma;
  c.pose_attitude_sigma = o.pose_attitude_sigma;
  return c;
}

SimRunResult run_on_sim(const SimRunOptions& o, const EstimatorConfig* config) {
  const sim::Scenario scenario = make_scenario(o);
  const EstimatorConfig cfg = config ? *config : matched_config(o);
  sim::Simulator simulator(scenario);
  SlidingWindowEstimator est(cfg);
  SimRunResult r;
  r.true_accel_bias = o.accel_bias;

  std::vector<sim::GroundTruthSample> truth;
  std::vector<ForceEstimate> estimates;
  struct OdomCheck {
    TimeNs stamp;
    Eigen::Vector3d position;
  };
  std::vector<OdomCheck> odom;
  const TimeNs end = from_sec(o.duration_s);
  const TimeNs chunk = from_sec(1.0 / scenario.sensors.imu.rate_hz);
  const TimeNs setpoint_period = 10 * kNsPerMs;
  bool any_valid = false;
  auto dropped = [&](TimeNs t) {
    const double ts = to_sec(t);
    for (const auto& d : o.pose_dropouts)
      if (ts >= d.first && ts < d.second) return true;
    return false;
  };
  for (TimeNs t = 0; t < end;) {
    if (t % setpoint_period == 0) simulator.set_setpoint(figure8_setpoint(o.path, t), t);
    t += chunk;
    simulator.advance_to(t);
    sim::SimOutputs out = simulator.take_outputs();
    truth.insert(truth.end(), out.ground_truth.begin(), out.ground_truth.end());
    for (const auto& m : out.imu) est.add_imu({m.stamp, m.accel, m.gyro});
    for (const auto& m : out.rotor_speeds) est.add_rotor_speeds({m.stamp, m.speeds});
    for (const auto& m : out.poses) {
      if (dropped(m.stamp)) continue;
      est.add_pose({m.stamp, m.position, m.orientation, m.position_sigma, m.attitude_sigma});
    }
    const size_t before = estimates.size();
    est.process(&estimates, &r.summaries);
    for (size_t i = before; i < estimates.size(); ++i) any_valid = any_valid || estimates[i].valid;
    OdometryEstimate od;
    if (any_valid && !out.imu.empty() && est.odometry(&od)) odom.push_back({od.stamp, od.position});
  }

  const double m = scenario.vehicle.mass_kg, kf = scenario.vehicle.thrust_coefficient;
  for (const ForceEstimate& e : estimates) {
    if (truth.empty() || e.stamp > truth.back().stamp) break;
    const sim::GroundTruthSample g = truth_at(truth, e.stamp);
    KeyframeRecord k;
    k.estimate = e;
    k.true_force = g.external_force;
    k.true_position = g.position;
    k.true_velocity = g.velocity;
    k.true_orientation = g.orientation;
    k.true_thrust = kf * g.rotor_speeds.squaredNorm() / m;
    r.keyframes.push_back(k);
  }
  double se = 0.0;
  for (const auto& c : odom) {
    if (c.stamp > truth.back().stamp) break;
    se += (c.position - truth_at(truth, c.stamp).position).squaredNorm();
    ++r.odometry_samples;
  }
  r.odometry_position_rmse_m = r.odometry_samples ? std::sqrt(se / r.odometry_samples) : 0.0;
  r.drops = est.drops();
  r.resets = est.resets();
  return r;
}

ForceMetrics evaluate(const SimRunResult& r, const std::vector<ForceStep>& steps,
                      double eval_start_s, double exclude_s, double settle_tol,
                      double bias_eval_start_s) {
  ForceMetrics m;
  auto near_step = [&](double t) {
    for (const auto& s : steps)
      if (t >= s.t_s && t < s.t_s + exclude_s) return true;
    return false;
  };
  Eigen::Vector3d se = Eigen::Vector3d::Zero();
  double pos_se = 0.0, nees = 0.0;
  int pos_n = 0, within = 0;
  for (const auto& k : r.keyframes) {
    const ForceEstimate& e = k.estimate;
    const double t = to_sec(e.stamp);
    if (t >= bias_eval_start_s)
      m.bias_error_max = std::max(m.bias_error_max, (e.accel_bias - r.true_accel_bias).cwiseAbs().maxCoeff());
    if (!e.valid) continue;
    pos_se += (e.position - k.true_position).squaredNorm();
    ++pos_n;
    if (t < eval_start_s || near_step(t)) continue;
    const Eigen::Vector3d err = e.force - k.true_force;
    se += err.cwiseAbs2();
    const Eigen::Vector3d z = err.cwiseQuotient(e.force_sigma);
    nees += z.squaredNorm() / 3.0;
    for (int a = 0; a < 3; ++a) within += std::abs(z[a]) <= 3.0;
    ++m.samples;
  }
  if (m.samples) {
    m.rmse_per_axis = (se / m.samples).cwiseSqrt();
    m.nees_mean = nees / m.samples;
    m.within_3sigma = within / (3.0 * m.samples);
  }
  m.position_rmse_m = pos_n ? std::sqrt(pos_se / pos_n) : 0.0;

  for (size_t i = 0; i < steps.size(); ++i) {
    const double ts = steps[i].t_s;
    const double until = i + 1 < steps.size() ? std::min(steps[i + 1].t_s, ts + 2.0) : ts + 2.0;
    // Settled at the first keyframe after the last one outside the tolerance.
    std::vector<double> times;
    int last_bad = -1;
    for (const auto& k : r.keyframes) {
      const double t = to_sec(k.estimate.stamp);
      if (t < ts || t >= until) continue;
      const double err = (k.estimate.force - k.true_force).cwiseAbs().maxCoeff();
      if (!k.estimate.valid || !(err < settle_tol)) last_bad = static_cast<int>(times.size());
      times.push_back(t);
    }
    double ms = std::numeric_limits<double>::infinity();
    if (last_bad + 1 < static_cast<int>(times.size()))
      ms = (times[static_cast<size_t>(last_bad + 1)] - ts) * 1000.0;
    m.settle_ms.push_back(ms);
    m.settle_ms_max = std::max(m.settle_ms_max, ms);
  }

  std::vector<double> solve;
  for (const auto& s : r.summaries) solve.push_back(s.total_ms);
  if (!solve.empty()) {
    std::sort(solve.begin(), solve.end());
    m.solve_ms_median = solve[solve.size() / 2];
    m.solve_ms_max = solve.back();
  }
  return m;
}

}  // namespace gust::force_estimator
