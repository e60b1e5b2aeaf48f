#include "gust/nmpc/nmpc_component_config.hpp"

#include <cmath>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::nmpc {

namespace {
using validate::num;
using validate::in;
using validate::in_open_lo;
}  // namespace

std::string NmpcComponentConfig::validate() const {
  if (const auto bad = nmpc.validate()) return bad->key + ": " + bad->message;
  const std::string c = "component.";
  if (!in_open_lo(control_rate_hz, 0.0, 1000.0) ||
      std::abs(control_rate_hz * nmpc.model.ts - 1.0) > 1e-6)
    return c + "control_rate_hz = " + num(control_rate_hz) + ": must equal 1 / model.ts = " +
           num(1.0 / nmpc.model.ts) + " Hz (the warm start shifts by one stage per cycle)";
  if (!in(setpoint_rate_hz, control_rate_hz, 1000.0))
    return c + "setpoint_rate_hz = " + num(setpoint_rate_hz) + ": must be in [control_rate_hz, 1000] Hz";
  if (!in(odometry_timeout_s, 0.01, 5.0))
    return c + "odometry_timeout_s = " + num(odometry_timeout_s) + ": must be in [0.01, 5] s";
  if (!in(force_dead_band, 0.0, 5.0))
    return c + "force_dead_band = " + num(force_dead_band) + ": must be in [0, 5] m/s^2";
  if (!in(force_dead_band_hysteresis, 0.0, force_dead_band))
    return c + "force_dead_band_hysteresis = " + num(force_dead_band_hysteresis) +
           ": must be in [0, force_dead_band = " + num(force_dead_band) + "] m/s^2";
  if (!in_open_lo(force_bound, 0.0, 15.0))
    return c + "force_bound = " + num(force_bound) + ": must be in (0, 15] m/s^2";
  if (!in(force_timeout_s, 0.05, 10.0))
    return c + "force_timeout_s = " + num(force_timeout_s) + ": must be in [0.05, 10] s";
  const double max_envelope = (nmpc.max_thrust_g - 1.0) * 9.81;
  if (!in_open_lo(force_envelope, 0.0, max_envelope + 1e-9))
    return c + "force_envelope = " + num(force_envelope) + ": must be in (0, (bounds.max_thrust_g - 1) g = " +
           num(max_envelope) + "] m/s^2";
  if (!in_open_lo(disturbance_bound_max, 0.0, 5.0))
    return c + "disturbance_bound_max = " + num(disturbance_bound_max) + ": must be in (0, 5] m/s^2";
  if (!in(disturbance_bound_min, 0.0, disturbance_bound_max))
    return c + "disturbance_bound_min = " + num(disturbance_bound_min) + ": must be in [0, disturbance_bound_max = " +
           num(disturbance_bound_max) + "] m/s^2";
  if (!in(corridor_wait_s, 0.0, 5.0))
    return c + "corridor_wait_s = " + num(corridor_wait_s) + ": must be in [0, 5] s";
  if (!in_open_lo(replan_reference_distance, 0.0, 100.0))
    return c + "replan_reference_distance = " + num(replan_reference_distance) + ": must be in (0, 100] m";
  if (max_consecutive_failures < 0 || max_consecutive_failures > 100)
    return c + "max_consecutive_failures = " + std::to_string(max_consecutive_failures) + ": must be in [0, 100]";
  if (!in_open_lo(replan_odometry_distance, 0.0, 100.0))
    return c + "replan_odometry_distance = " + num(replan_odometry_distance) + ": must be in (0, 100] m";
  if (!in(setpoint_lead_s, 0.0, 0.5))
    return c + "setpoint_lead_s = " + num(setpoint_lead_s) + ": must be in [0, 0.5] s";
  if (!in_open_lo(cycle_budget_ms, 0.0, 1000.0))
    return c + "cycle_budget_ms = " + num(cycle_budget_ms) + ": must be in (0, 1000] ms";
  return "";
}

NmpcComponentConfig NmpcComponentConfig::load(const ConfigNode& root) {
  NmpcComponentConfig c;
  c.nmpc = NmpcConfig::load(root);
  const ConfigNode n = root.child("component");
  c.control_rate_hz = n.get<double>("control_rate_hz", c.control_rate_hz, in_range(1.0, 1000.0));
  c.setpoint_rate_hz = n.get<double>("setpoint_rate_hz", c.setpoint_rate_hz, in_range(1.0, 1000.0));
  c.odometry_timeout_s = n.get<double>("odometry_timeout_s", c.odometry_timeout_s, in_range(0.01, 5.0));
  c.force_dead_band = n.get<double>("force_dead_band", c.force_dead_band, in_range(0.0, 5.0));
  c.force_dead_band_hysteresis =
      n.get<double>("force_dead_band_hysteresis", c.force_dead_band_hysteresis, in_range(0.0, 5.0));
  c.force_bound = n.get<double>("force_bound", c.force_bound, [](const double& v) -> std::string {
    return v > 0.0 && v <= 15.0 ? "" : "a value in (0, 15]";
  });
  c.force_timeout_s = n.get<double>("force_timeout_s", c.force_timeout_s, in_range(0.05, 10.0));
  c.force_envelope = n.get<double>("force_envelope", c.force_envelope, in_range(1e-6, 100.0));
  c.adaptive_disturbance_bound = n.get<bool>("adaptive_disturbance_bound", c.adaptive_disturbance_bound);
  c.nominal_within_bound = n.get<bool>("nominal_within_bound", c.nominal_within_bound);
  c.model_force_band = n.get<double>("model_force_band", c.model_force_band, in_range(0.0, 1.0));
  c.disturbance_bound_min = n.get<double>("disturbance_bound_min", c.disturbance_bound_min, in_range(0.0, 5.0));
  c.disturbance_bound_max = n.get<double>("disturbance_bound_max", c.disturbance_bound_max, in_range(1e-6, 5.0));
  c.corridor_wait_s = n.get<double>("corridor_wait_s", c.corridor_wait_s, in_range(0.0, 5.0));
  auto dist = [](const double& v) -> std::string { return v > 0.0 && v <= 100.0 ? "" : "a value in (0, 100]"; };
  c.replan_reference_distance = n.get<double>("replan_reference_distance", c.replan_reference_distance, dist);
  c.replan_distance_covers_tube = n.get<bool>("replan_distance_covers_tube", c.replan_distance_covers_tube);
  c.max_consecutive_failures = n.get<int>("max_consecutive_failures", c.max_consecutive_failures, in_range(0, 100));
  c.replan_odometry_distance = n.get<double>("replan_odometry_distance", c.replan_odometry_distance, dist);
  c.setpoint_lead_s = n.get<double>("setpoint_lead_s", c.setpoint_lead_s, in_range(0.0, 0.5));
  c.use_measured_attitude = n.get<bool>("use_measured_attitude", c.use_measured_attitude);
  c.cycle_budget_ms = n.get<double>("cycle_budget_ms", c.cycle_budget_ms, [](const double& v) -> std::string {
    return v > 0.0 && v <= 1000.0 ? "" : "a value in (0, 1000]";
  });
  c.use_force_estimate = n.get<bool>("use_force_estimate", c.use_force_estimate);
  // Cross-field rules (control rate vs model.ts, setpoint rate vs control rate).
  if (const std::string bad = c.validate(); !bad.empty()) {
    const auto eq = bad.find(" = ");
    const std::string key = bad.rfind("component.", 0) == 0 && eq != std::string::npos
                                ? bad.substr(10, eq - 10)
                                : std::string();
    if (!key.empty()) n.fail(key, bad.substr(eq + 3));
    root.fail("component", bad);
  }
  return c;
}

}  // namespace gust::nmpc
