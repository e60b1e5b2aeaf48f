#include "gust/nmpc/nmpc_config.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::nmpc {

namespace {
using validate::num;
using validate::issue;
using validate::pos;
using validate::nonneg;

std::optional<ConfigIssue> check_weights(const std::string& prefix, const CostWeights& w) {
  const std::pair<const char*, double> scalars[] = {
      {"position", w.position},
      {"yaw", w.yaw},
      {"velocity", w.velocity},
      {"attitude", w.attitude},
      {"terminal_position", w.terminal_position},
      {"terminal_yaw", w.terminal_yaw},
      {"terminal_velocity", w.terminal_velocity}};
  for (const auto& [k, v] : scalars)
    if (!nonneg(v)) return issue(prefix + "." + k, v, ">= 0");
  for (int i = 0; i < kNu; ++i) {
    // The input weights make the QP strictly convex in u: they must be positive.
    if (!pos(w.input[i])) return issue(prefix + ".input", w.input[i], "> 0 on every input");
    if (!nonneg(w.rate[i])) return issue(prefix + ".rate", w.rate[i], ">= 0 on every input");
  }
  return std::nullopt;
}

Input read_input_vector(const ConfigNode& n, const std::string& key, const Input& fallback) {
  if (!n.has(key)) return fallback;
  // A scalar applies to all four inputs; a list gives [roll_rate, pitch_rate, yaw_rate, T].
  try {
    return Input::Constant(n.get<double>(key, 0.0));
  } catch (const ConfigError&) {
  }
  const std::vector<double> v = n.get<std::vector<double>>(key, {});
  if (v.size() != kNu) n.fail(key, "expected a number or a list of 4 numbers, got " +
                                       std::to_string(v.size()) + " numbers");
  return Input(v[0], v[1], v[2], v[3]);
}

CostWeights read_weights(const ConfigNode& n, const CostWeights& d) {
  CostWeights w;
  w.position = n.get<double>("position", d.position);
  w.yaw = n.get<double>("yaw", d.yaw);
  w.velocity = n.get<double>("velocity", d.velocity);
  w.attitude = n.get<double>("attitude", d.attitude);
  w.input = read_input_vector(n, "input", d.input);
  w.rate = read_input_vector(n, "rate", d.rate);
  w.terminal_position = n.get<double>("terminal_position", d.terminal_position);
  w.terminal_yaw = n.get<double>("terminal_yaw", d.terminal_yaw);
  w.terminal_velocity = n.get<double>("terminal_velocity", d.terminal_velocity);
  return w;
}

template <int D>
Eigen::Matrix<double, D, 1> read_vector(const ConfigNode& n, const std::string& key,
                                        const Eigen::Matrix<double, D, 1>& fallback) {
  if (!n.has(key)) return fallback;
  const std::vector<double> v = n.get<std::vector<double>>(key, {});
  if (static_cast<int>(v.size()) != D)
    n.fail(key, "expected a list of " + std::to_string(D) + " numbers, got " +
                    std::to_string(v.size()));
  Eigen::Matrix<double, D, 1> out;
  for (int i = 0; i < D; ++i) out[i] = v[i];
  return out;
}
}  // namespace

NmpcConfig::NmpcConfig() {
  near_goal.position = 15.0;
  near_goal.input = Input::Constant(1.5);
  near_goal.rate = Input::Constant(10.0);
  near_goal.terminal_position = 25.0;
  near_goal.terminal_velocity = 20.0;
  qp.max_iterations = 40;
  qp.tol_stationarity = qp.tol_equality = qp.tol_complementarity = 1e-6;  // RTI QP
  // Interior-point start scaled to this QP (steps in m, L1 weights ~2000, the corridor
  // multipliers mostly zero): margins >= 0.1 and soft multipliers at 10% of their weight
  // take 5 instead of 8 iterations (median) on gust_bench_nmpc. On the QPs recorded in
  // closed-loop flights (gust_bench_nmpc --recorded-grid) 0.01 / 0.01 takes 5 instead of
  // 6 (p90 9 instead of 10), but Table II's worst clearance at (0, 2.5, 0) fell from 0.17
  // to 0.08 m with it (one seed of 20; success 1.00 everywhere): not the default.
  qp.initial_slack = 0.1;
  qp.soft_multiplier_fraction = 0.1;
}

std::optional<ConfigIssue> NmpcConfig::validate() const {
  if (!(nonneg(model.drag) && model.drag <= 5.0)) return issue("model.drag", model.drag, "in [0, 5] 1/s");
  if (!(pos(model.ts) && model.ts <= 0.5)) return issue("model.ts", model.ts, "in (0, 0.5] s");
  if (auto bad = check_weights("weights", weights)) return bad;
  if (auto bad = check_weights("near_goal", near_goal)) return bad;
  if (!pos(max_euler_rate)) return issue("bounds.max_euler_rate", max_euler_rate, "> 0 rad/s");
  if (!(pos(min_thrust_g) && min_thrust_g < 1.0))
    return issue("bounds.min_thrust_g", min_thrust_g, "in (0, 1) (below hover)");
  if (!(std::isfinite(max_thrust_g) && max_thrust_g > 1.0 && max_thrust_g <= 10.0))
    return issue("bounds.max_thrust_g", max_thrust_g, "in (1, 10] (above hover)");
  if (!pos(max_velocity)) return issue("bounds.max_velocity", max_velocity, "> 0 m/s");
  if (!(pos(max_tilt) && max_tilt < 1.5707963267948966))
    return issue("bounds.max_tilt", max_tilt, "in (0, pi/2) rad");
  if (!pos(corridor_penalty)) return issue("penalty.corridor", corridor_penalty, "> 0");
  if (!pos(state_penalty)) return issue("penalty.state", state_penalty, "> 0");
  if (!nonneg(frs.disturbance_bound))
    return issue("frs.disturbance_bound", frs.disturbance_bound, ">= 0 m/s^2");
  if (!nonneg(frs.initial_radius)) return issue("frs.initial_radius", frs.initial_radius, ">= 0 m");
  if (!nonneg(frs.body_radius)) return issue("frs.body_radius", frs.body_radius, ">= 0 m");
  if (!nonneg(frs.body_half_height))
    return issue("frs.body_half_height", frs.body_half_height, ">= 0 m");
  for (int i = 0; i < kNx; ++i)
    if (!pos(frs.lqr_state_weight[i]))
      return issue("frs.lqr_state_weight", frs.lqr_state_weight[i], "> 0 on every state");
  for (int i = 0; i < kNu; ++i)
    if (!pos(frs.lqr_input_weight[i]))
      return issue("frs.lqr_input_weight", frs.lqr_input_weight[i], "> 0 on every input");
  if (frs.terminal_iterations < 0 || frs.terminal_iterations > 1000)
    return issue("frs.terminal_iterations", frs.terminal_iterations, "in [0, 1000]");
  if (qp.max_iterations < 1 || qp.max_iterations > 1000)
    return issue("solver.qp_max_iterations", qp.max_iterations, "in [1, 1000]");
  const std::pair<const char*, double> tols[] = {{"solver.qp_tolerance", qp.tol_stationarity},
                                                  {"solver.sqp_tolerance", sqp_tolerance}};
  for (const auto& [k, v] : tols)
    if (!(pos(v) && v <= 1e-2)) return issue(k, v, "in (0, 1e-2]");
  if (sqp_max_iterations < 1 || sqp_max_iterations > 1000)
    return issue("solver.sqp_max_iterations", sqp_max_iterations, "in [1, 1000]");
  if (!pos(usable_violation)) return issue("solver.usable_violation", usable_violation, "> 0 m");
  return std::nullopt;
}

NmpcConfig NmpcConfig::load(const ConfigNode& node) {
  NmpcConfig c;
  const ConfigNode model = node.child("model");
  c.model.drag = model.get<double>("drag", c.model.drag);
  c.model.ts = model.get<double>("ts", c.model.ts);
  c.feed_forward = node.get<bool>("feed_forward", c.feed_forward);
  c.weights = read_weights(node.child("weights"), c.weights);
  c.near_goal = read_weights(node.child("near_goal"), c.near_goal);
  const ConfigNode bounds = node.child("bounds");
  c.max_euler_rate = bounds.get<double>("max_euler_rate", c.max_euler_rate);
  c.min_thrust_g = bounds.get<double>("min_thrust_g", c.min_thrust_g);
  c.max_thrust_g = bounds.get<double>("max_thrust_g", c.max_thrust_g);
  c.max_velocity = bounds.get<double>("max_velocity", c.max_velocity);
  c.max_tilt = bounds.get<double>("max_tilt", c.max_tilt);
  const ConfigNode penalty = node.child("penalty");
  c.corridor_penalty = penalty.get<double>("corridor", c.corridor_penalty);
  c.state_penalty = penalty.get<double>("state", c.state_penalty);
  const ConfigNode frs = node.child("frs");
  c.frs.disturbance_bound = frs.get<double>("disturbance_bound", c.frs.disturbance_bound);
  c.frs.initial_radius = frs.get<double>("initial_radius", c.frs.initial_radius);
  c.frs.body_radius = frs.get<double>("body_radius", c.frs.body_radius);
  c.frs.body_half_height = frs.get<double>("body_half_height", c.frs.body_half_height);
  const std::string prop = frs.get<std::string>(
      "propagation", "exact", one_of({"exact", "accumulator"}));
  c.frs.propagation = prop == "exact" ? FrsPropagation::kExact : FrsPropagation::kAccumulator;
  c.frs.lqr_state_weight = read_vector<kNx>(frs, "lqr_state_weight", c.frs.lqr_state_weight);
  c.frs.lqr_input_weight = read_vector<kNu>(frs, "lqr_input_weight", c.frs.lqr_input_weight);
  c.frs.terminal_iterations = frs.get<int>("terminal_iterations", c.frs.terminal_iterations);
  c.scale_tube_to_corridor = frs.get<bool>("scale_to_corridor", c.scale_tube_to_corridor);
  const ConfigNode solver = node.child("solver");
  c.qp.max_iterations = solver.get<int>("qp_max_iterations", c.qp.max_iterations);
  const double qtol = solver.get<double>("qp_tolerance", c.qp.tol_stationarity);
  c.qp.tol_stationarity = c.qp.tol_equality = c.qp.tol_complementarity = qtol;
  c.sqp_max_iterations = solver.get<int>("sqp_max_iterations", c.sqp_max_iterations);
  c.sqp_tolerance = solver.get<double>("sqp_tolerance", c.sqp_tolerance);
  c.usable_violation = solver.get<double>("usable_violation", c.usable_violation);
  if (const auto bad = c.validate()) node.fail(bad->key, bad->message);
  return c;
}

}  // namespace gust::nmpc
