// NmpcSolver: configuration, closed loop on the model with an unmodelled force, bad input.
#include <gtest/gtest.h>

#include <cstdio>

#include "gust/core/config.hpp"
#include "gust/nmpc/nmpc_component_config.hpp"
#include "gust/nmpc/nmpc_solver.hpp"

namespace gust::nmpc {
namespace {

std::string load_error(const std::string& yaml) {
  try {
    auto root = ConfigNode::load_string(yaml, "nmpc.yaml");
    NmpcConfig::load(root);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(NmpcConfig, DefaultsAreReferenceValuesAndShippedFileLoads) {
  const NmpcConfig c;
  EXPECT_FALSE(c.validate().has_value());
  EXPECT_DOUBLE_EQ(c.model.drag, 0.33);
  EXPECT_DOUBLE_EQ(c.model.ts, 0.05);
  EXPECT_DOUBLE_EQ(c.weights.position, 7.0);
  EXPECT_DOUBLE_EQ(c.weights.rate[0], 80.0);
  EXPECT_DOUBLE_EQ(c.weights.terminal_position, 12.0);
  EXPECT_DOUBLE_EQ(c.near_goal.position, 12.0);
  EXPECT_DOUBLE_EQ(c.near_goal.input[3], 1.5);
  EXPECT_DOUBLE_EQ(c.near_goal.terminal_position, 15.0);
  EXPECT_DOUBLE_EQ(c.frs.disturbance_bound, 0.5);
  EXPECT_EQ(c.frs.propagation, FrsPropagation::kExact);
  // The shipped file: the algorithm sections plus the gust_nmpc `component` section.
  auto root = ConfigNode::load_file(std::string(GUST_SOURCE_DIR) + "/config/nmpc.yaml");
  const NmpcComponentConfig fc = NmpcComponentConfig::load(root);
  root.finish();
  const NmpcConfig& f = fc.nmpc;
  EXPECT_DOUBLE_EQ(f.weights.rate[2], 80.0);
  EXPECT_DOUBLE_EQ(f.max_tilt, c.max_tilt);
  EXPECT_EQ(f.frs.lqr_state_weight, c.frs.lqr_state_weight);
  const NmpcComponentConfig d;
  EXPECT_EQ(d.validate(), "");
  EXPECT_DOUBLE_EQ(fc.control_rate_hz, d.control_rate_hz);
  EXPECT_DOUBLE_EQ(fc.setpoint_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(fc.force_dead_band, 0.5);
  EXPECT_DOUBLE_EQ(fc.replan_reference_distance, 1.0);
  EXPECT_EQ(fc.max_consecutive_failures, 2);
  EXPECT_DOUBLE_EQ(fc.replan_odometry_distance, 2.0);
  EXPECT_DOUBLE_EQ(fc.cycle_budget_ms, d.cycle_budget_ms);
}

std::string component_load_error(const std::string& yaml) {
  try {
    auto root = ConfigNode::load_string(yaml, "nmpc.yaml");
    NmpcComponentConfig::load(root);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(NmpcComponentConfig, ErrorsNameTheKey) {
  EXPECT_EQ(component_load_error("component: {setpoint_rate_hz: 50}"), "");
  const std::string rate = component_load_error("component: {control_rate_hz: 10}");
  EXPECT_NE(rate.find("component.control_rate_hz"), std::string::npos) << rate;
  EXPECT_NE(rate.find("must equal 1 / model.ts = 20 Hz"), std::string::npos) << rate;
  EXPECT_EQ(component_load_error("model: {ts: 0.1}\ncomponent: {control_rate_hz: 10}"), "");
  const std::string sp = component_load_error("component: {setpoint_rate_hz: 10}");
  EXPECT_NE(sp.find("component.setpoint_rate_hz"), std::string::npos) << sp;
  EXPECT_NE(component_load_error("component: {force_bound: 0}").find("component.force_bound"), std::string::npos);
  EXPECT_NE(component_load_error("component: {force_dead_band: -1}").find("component.force_dead_band"),
            std::string::npos);
  const std::string typo = component_load_error("component: {odometry_timeout: 1}");
  EXPECT_NE(typo.find("odometry_timeout"), std::string::npos) << typo;
  EXPECT_NE(typo.find("unknown key"), std::string::npos) << typo;
  EXPECT_NE(component_load_error("weights: {rate: -1}").find("weights.rate"), std::string::npos);
  NmpcComponentConfig bad;
  bad.max_consecutive_failures = -1;
  EXPECT_NE(bad.validate().find("component.max_consecutive_failures = -1"), std::string::npos) << bad.validate();
}

TEST(NmpcConfig, ErrorsNameTheField) {
  EXPECT_NE(load_error("weights: {rate: -1}").find("weights.rate"), std::string::npos);
  EXPECT_NE(load_error("weights: {rate: -1}").find("-1 must be >= 0"), std::string::npos);
  EXPECT_NE(load_error("weights: {positon: 3}").find("positon"), std::string::npos);
  EXPECT_NE(load_error("model: {ts: 0}").find("model.ts"), std::string::npos);
  EXPECT_NE(load_error("bounds: {min_thrust_g: 1.2}").find("bounds.min_thrust_g"),
            std::string::npos);
  EXPECT_NE(load_error("frs: {propagation: fancy}").find("frs.propagation"), std::string::npos);
  EXPECT_NE(load_error("frs: {lqr_state_weight: [1, 2]}").find("frs.lqr_state_weight"),
            std::string::npos);
  EXPECT_NE(load_error("near_goal: {input: [1, 1, 1, 0]}").find("near_goal.input"),
            std::string::npos);
  EXPECT_EQ(load_error("weights: {input: [1, 1, 2, 0.5]}\nsolver: {qp_tolerance: 1e-7}"), "");
  NmpcConfig bad;
  bad.corridor_penalty = 0;
  try {
    NmpcSolver solver(bad);
    FAIL() << "constructed with a bad config";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("penalty.corridor"), std::string::npos);
  }
}

// A box corridor |p - c|_i <= half_i as 6 halfspaces.
StagePolytope box(const Eigen::Vector3d& c, const Eigen::Vector3d& half) {
  StagePolytope p;
  p.count = 6;
  for (int i = 0; i < 3; ++i) {
    p.halfspaces[2 * i].normal = Eigen::Vector3d::Unit(i);
    p.halfspaces[2 * i].offset = c[i] + half[i];
    p.halfspaces[2 * i + 1].normal = -Eigen::Vector3d::Unit(i);
    p.halfspaces[2 * i + 1].offset = -c[i] + half[i];
  }
  return p;
}

TEST(NmpcSolver, ClosedLoopWithUnmodelledForceKeepsConstraintsAndConverges) {
  const NmpcConfig config;
  NmpcSolver solver(config);
  // Fly from the origin to (4, 0, 1) at 1 m/s through a corridor whose y side is 0.6 m
  // from the path; a constant force pushes toward that side, only partly known.
  const Eigen::Vector3d start(0, 0, 1), goal(4, 0, 1);
  const Eigen::Vector3d true_force(0.3, 1.5, 0.0);
  const Eigen::Vector3d nominal(0.0, 1.0, 0.0);  // 0.5 m/s^2 on y unmodelled (= w_m)
  const StagePolytope corridor = box(Eigen::Vector3d(2, 0, 1), Eigen::Vector3d(3, 0.6, 0.6));
  State x = State::Zero();
  x.segment<3>(kPos) = start;
  Input applied = Input::Zero();
  ModelParams fine = config.model;
  fine.ts = config.model.ts / 10;
  double final_error = 0;
  double worst_margin = -1;  // max over time of a.p + |a| r - b for the body (m)
  const int cycles = 160;    // 8 s
  std::vector<double> errors;
  for (int cyc = 0; cyc < cycles; ++cyc) {
    NmpcProblem p;
    p.x0 = x;
    p.last_input = applied;
    p.nominal_force = nominal;
    for (int k = 0; k <= kN; ++k) {
      const double t = std::min((cyc + k) * config.model.ts, 4.0);
      p.reference[k].position = start + (goal - start) * (t / 4.0);
      p.reference[k].velocity = (cyc + k) * config.model.ts < 4.0 ? Eigen::Vector3d(1, 0, 0)
                                                                   : Eigen::Vector3d::Zero();
      p.reference[k].yaw = 0;
      p.corridor[k] = corridor;
    }
    p.path_end_in_horizon = (cyc + kN) * config.model.ts >= 4.0;
    NmpcPrediction pred;
    const NmpcSummary s = solver.solve_rti(p, &pred);
    ASSERT_EQ(s.termination, NmpcTermination::kRtiStep) << "cycle " << cyc << ": " << s.message;
    EXPECT_TRUE(s.usable) << "cycle " << cyc;
    applied = pred.u[0];
    // Hard input bounds hold exactly.
    for (int j = 0; j < 3; ++j) EXPECT_LE(std::abs(applied[j]), config.max_euler_rate + 1e-9);
    EXPECT_GE(applied[kThrust], config.min_thrust_g * 9.81 - 1e-9);
    EXPECT_LE(applied[kThrust], config.max_thrust_g * 9.81 + 1e-9);
    for (int i = 0; i < 10; ++i) x = rk4_step(fine, x, applied, true_force);
    for (int h = 0; h < corridor.count; ++h) {
      const Halfspace& hs = corridor.halfspaces[h];
      worst_margin = std::max(worst_margin, hs.normal.dot(x.segment<3>(kPos)) + 0.22 - hs.offset);
    }
    EXPECT_LE(x.segment<3>(kVel).lpNorm<Eigen::Infinity>(), config.max_velocity + 0.05);
    final_error = (x.segment<3>(kPos) - goal).norm();
    errors.push_back(final_error);
  }
  std::printf("worst body margin %.3f m, final error %.3f m\n", worst_margin, final_error);
  // The body (radius 0.22 m) never left the corridor.
  EXPECT_LT(worst_margin, 0.0);
  EXPECT_GT(worst_margin, -0.3);  // the force pressed it toward the side: not vacuous
  // Tracking converged: near the goal and settled over the last second.
  EXPECT_LT(final_error, 0.25);
  double lo = 1e9, hi = 0;
  for (int i = cycles - 20; i < cycles; ++i) {
    lo = std::min(lo, errors[i]);
    hi = std::max(hi, errors[i]);
  }
  EXPECT_LT(hi - lo, 0.02);
}

TEST(NmpcSolver, ConvergedSqpReachesKktTolerance) {
  NmpcConfig config;
  NmpcSolver solver(config);
  NmpcProblem p;
  p.x0.segment<3>(kPos) << 0, 0, 1;
  p.x0.segment<3>(kVel) << 0.5, 0, 0;
  p.nominal_force << 0.5, -0.5, 0;
  for (int k = 0; k <= kN; ++k) {
    p.reference[k].position << 0.05 * k, 0.02 * k, 1.0;
    p.reference[k].velocity << 1.0, 0.4, 0;
    p.corridor[k] = box(Eigen::Vector3d(1, 0, 1), Eigen::Vector3d(2, 0.5, 0.5));
  }
  NmpcPrediction pred;
  const NmpcSummary s = solver.solve_converged(p, &pred);
  EXPECT_EQ(s.termination, NmpcTermination::kConverged) << s.message;
  EXPECT_LE(s.kkt_residual, config.sqp_tolerance);
  EXPECT_LT(s.defect, 1e-8);
  EXPECT_TRUE(s.usable);
  // The returned trajectory is a rollout of its inputs.
  State x = p.x0;
  for (int k = 0; k < kN; ++k) x = rk4_step(config.model, x, pred.u[k], p.nominal_force);
  EXPECT_LT((x - pred.x[kN]).norm(), 1e-7);
}

TEST(NmpcSolver, NonFiniteInputIsRejected) {
  NmpcSolver solver{NmpcConfig{}};
  NmpcProblem p;
  p.x0[kVel] = std::numeric_limits<double>::quiet_NaN();
  NmpcPrediction pred;
  const NmpcSummary s = solver.solve_rti(p, &pred);
  EXPECT_EQ(s.termination, NmpcTermination::kInvalidInput);
  EXPECT_FALSE(s.usable);
  NmpcProblem q;
  q.corridor[3].count = kMaxHalfspaces + 1;
  EXPECT_EQ(solver.solve_rti(q, &pred).termination, NmpcTermination::kInvalidInput);
}

}  // namespace
}  // namespace gust::nmpc
