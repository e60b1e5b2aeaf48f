// NmpcSolver: configuration, closed loop on the model with an unmodelled force, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "gust/core/config.hpp"
#include "gust/core/math.hpp"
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
  // The Table I sweep's point (nmpc_config.hpp), not the released 7 / 80 / 12 (12 / 80 / 15).
  EXPECT_DOUBLE_EQ(c.weights.position, 15.0);
  EXPECT_DOUBLE_EQ(c.weights.rate[0], 10.0);
  EXPECT_DOUBLE_EQ(c.weights.terminal_position, 25.0);
  EXPECT_DOUBLE_EQ(c.weights.attitude, 0.0);
  EXPECT_TRUE(c.feed_forward);
  EXPECT_DOUBLE_EQ(c.near_goal.position, 15.0);
  EXPECT_DOUBLE_EQ(c.near_goal.input[3], 1.5);
  EXPECT_DOUBLE_EQ(c.near_goal.terminal_position, 25.0);
  EXPECT_DOUBLE_EQ(c.frs.disturbance_bound, 0.5);
  EXPECT_EQ(c.frs.propagation, FrsPropagation::kExact);
  // The shipped file: the algorithm sections plus the gust_nmpc `component` section.
  auto root = ConfigNode::load_file(std::string(GUST_SOURCE_DIR) + "/config/nmpc.yaml");
  const NmpcComponentConfig fc = NmpcComponentConfig::load(root);
  root.finish();
  const NmpcConfig& f = fc.nmpc;
  EXPECT_DOUBLE_EQ(f.weights.rate[2], c.weights.rate[2]);
  EXPECT_DOUBLE_EQ(f.weights.position, c.weights.position);
  EXPECT_DOUBLE_EQ(f.near_goal.terminal_position, c.near_goal.terminal_position);
  EXPECT_EQ(f.feed_forward, c.feed_forward);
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
  EXPECT_NE(component_load_error("component: {model_force_band: 1.5}").find("component.model_force_band"),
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
  EXPECT_NE(load_error("weights: {attitude: -2}").find("weights.attitude"), std::string::npos);
  EXPECT_NE(load_error("feed_forward: maybe").find("feed_forward"), std::string::npos);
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

// The depth camera looks along the heading (87 deg field of view, +-43.5 deg): the yaw
// must follow the reference's direction of motion, or the vehicle flies into space it has
// not seen. A path that turns 90 deg at 1.5 m/s (a replan around an obstacle): how long
// the flight direction stays outside the camera's view after the turn.
struct TurnResult {
  double blind_s = 0.0;       // s after the turn with the velocity outside +-43.5 deg of the heading
  double settle_s = 0.0;      // s after the turn until |yaw - yaw_ref| < 10 deg for good
};
TurnResult fly_a_turn(const NmpcConfig& config) {
  NmpcSolver solver(config);
  const double speed = 1.5, t_turn = 2.0, t_end = 5.0, ts = config.model.ts;
  const Eigen::Vector3d corner(speed * t_turn, 0, 1);
  auto ref_at = [&](double t, ReferenceStage* r) {
    const bool after = t >= t_turn;
    r->velocity = after ? Eigen::Vector3d(0, speed, 0) : Eigen::Vector3d(speed, 0, 0);
    r->position = after ? corner + Eigen::Vector3d(0, speed * (t - t_turn), 0) : Eigen::Vector3d(speed * t, 0, 1);
    r->yaw = after ? M_PI / 2 : 0.0;
  };
  const StagePolytope corridor = box(Eigen::Vector3d(2, 2, 1), Eigen::Vector3d(8, 8, 2));
  State x = State::Zero();
  x.segment<3>(kPos) << 0, 0, 1;
  x.segment<3>(kVel) << speed, 0, 0;
  Input applied = Input::Zero();
  applied[kThrust] = 9.81;
  ModelParams fine = config.model;
  fine.ts = ts / 10;
  TurnResult out;
  double last_unsettled = t_turn;
  for (int cyc = 0; cyc * ts < t_end; ++cyc) {
    const double t = cyc * ts;
    NmpcProblem p;
    p.x0 = x;
    p.last_input = applied;
    for (int k = 0; k <= kN; ++k) {
      ref_at(t + k * ts, &p.reference[k]);
      p.corridor[k] = corridor;
    }
    NmpcPrediction pred;
    const NmpcSummary s = solver.solve_rti(p, &pred);
    EXPECT_TRUE(s.usable) << "t " << t << ": " << s.message;
    applied = pred.u[0];
    for (int i = 0; i < 10; ++i) x = rk4_step(fine, x, applied, Eigen::Vector3d::Zero());
    if (t < t_turn) continue;
    const Eigen::Vector2d v = x.segment<2>(kVel);
    const double off = std::abs(wrap_angle(std::atan2(v.y(), v.x()) - x[kYaw]));
    if (v.norm() > 0.3 && off > 43.5 * M_PI / 180) out.blind_s += ts;
    if (std::abs(wrap_angle(x[kYaw] - M_PI / 2)) > 10 * M_PI / 180) last_unsettled = t + ts;
  }
  out.settle_s = last_unsettled - t_turn;
  return out;
}

TEST(NmpcSolver, HeadingFollowsATurnSoTheCameraSeesWhereTheVehicleFlies) {
  const TurnResult shipped = fly_a_turn(NmpcConfig{});
  std::printf("shipped weights: %.2f s flown outside the camera's view, heading settled in %.2f s\n",
              shipped.blind_s, shipped.settle_s);
  EXPECT_LE(shipped.blind_s, 0.3);
  EXPECT_LE(shipped.settle_s, 1.2);
  // The weight matters: at the old yaw weight (1) the vehicle flies blind for longer.
  NmpcConfig weak;
  weak.weights.yaw = weak.weights.terminal_yaw = 1.0;
  weak.near_goal.yaw = weak.near_goal.terminal_yaw = 1.0;
  const TurnResult old = fly_a_turn(weak);
  std::printf("yaw weight 1: %.2f s blind, settled in %.2f s\n", old.blind_s, old.settle_s);
  EXPECT_GT(old.blind_s, shipped.blind_s);
}

// A channel narrower than the safe ellipsoid (body + reachable set at a 1.5 m/s^2 bound)
// with the path near one wall: tightened on both walls at once the constraint is violated
// on opposite faces whatever the position, the slacks sum to a constant and the tracking
// cost alone places the vehicle; keeping the body margin and the share of the reachable
// set that fits holds it inside (frs.scale_to_corridor).
double worst_wall_overlap(bool scale, double* min_share) {
  NmpcConfig config;
  config.scale_tube_to_corridor = scale;
  NmpcSolver solver(config);
  const StagePolytope channel = box(Eigen::Vector3d(5, 0, 1), Eigen::Vector3d(8, 0.35, 0.8));
  State x = State::Zero();
  x.segment<3>(kPos) << 0, 0, 1;
  Input applied = Input::Zero();
  ModelParams fine = config.model;
  fine.ts = config.model.ts / 10;
  double worst = -1.0;
  *min_share = 1.0;
  for (int cyc = 0; cyc < 80; ++cyc) {
    NmpcProblem p;
    p.x0 = x;
    p.last_input = applied;
    p.disturbance_bound = Eigen::Vector3d::Constant(1.5);
    for (int k = 0; k <= kN; ++k) {
      const double t = (cyc + k) * config.model.ts;
      p.reference[k].position << std::min(t, 4.0), 0.3, 1.0;  // 0.05 m from the wall
      p.reference[k].velocity << (t < 4.0 ? 1.0 : 0.0), 0, 0;
      p.corridor[k] = channel;
    }
    NmpcPrediction pred;
    const NmpcSummary s = solver.solve_rti(p, &pred);
    EXPECT_EQ(s.termination, NmpcTermination::kRtiStep) << s.message;
    *min_share = std::min(*min_share, s.min_tube_share);
    applied = pred.u[0];
    for (int i = 0; i < 10; ++i) x = rk4_step(fine, x, applied, Eigen::Vector3d(0, 0.5, 0));
    if (cyc >= 20) worst = std::max(worst, std::abs(x[kPos + 1]) + config.frs.body_radius - 0.35);
  }
  return worst;
}

TEST(NmpcSolver, ASafeEllipsoidWiderThanTheCorridorStillHoldsTheBodyInside) {
  double share = 1.0, unscaled_share = 1.0;
  const double scaled = worst_wall_overlap(true, &share);
  const double unscaled = worst_wall_overlap(false, &unscaled_share);
  std::printf("body beyond the wall: %.3f m keeping the share that fits (min share %.2f), %.3f m with the "
              "whole reachable set\n", scaled, share, unscaled);
  EXPECT_LT(share, 0.5);               // the reachable set does not fit: cut
  EXPECT_EQ(unscaled_share, 1.0);      // off: never cut
  EXPECT_LE(scaled, 0.01);             // the body stays inside (within the 1 cm margin)
  EXPECT_GT(unscaled, 0.03);           // the old constraint let the path pull it out
}

// A circle of radius 1.5 m at 2 m/s (2.7 m/s^2 inward) in a 1 m/s^2 side force the model
// knows, flown on the solver's own model for 8 s: the worst distance to the reference
// over the last 4 s (the steady laps).
double circle_lag(const NmpcConfig& config) {
  const double radius = 1.5, speed = 2.0;
  NmpcSolver solver(config);
  const double w = speed / radius;
  const Eigen::Vector3d force(0, 1.0, 0);
  auto ref_at = [&](double t) {
    ReferenceStage r;
    r.position << radius * std::cos(w * t), radius * std::sin(w * t), 1.0;
    r.velocity << -speed * std::sin(w * t), speed * std::cos(w * t), 0;
    r.acceleration << -speed * w * std::cos(w * t), -speed * w * std::sin(w * t), 0;
    r.yaw = w * t + M_PI / 2;
    return r;
  };
  State x = State::Zero();
  x.segment<3>(kPos) = ref_at(0).position;
  x.segment<3>(kVel) = ref_at(0).velocity;
  x[kYaw] = M_PI / 2;
  Input applied = Input::Zero();
  double worst = 0;
  for (int cyc = 0; cyc < 160; ++cyc) {
    NmpcProblem p;
    p.x0 = x;
    p.last_input = applied;
    p.nominal_force = force;
    for (int k = 0; k <= kN; ++k) p.reference[k] = ref_at((cyc + k) * config.model.ts);
    NmpcPrediction pred;
    const NmpcSummary s = solver.solve_rti(p, &pred);
    EXPECT_EQ(s.termination, NmpcTermination::kRtiStep) << s.message;
    applied = pred.u[0];
    x = rk4_step(config.model, x, applied, force);
    if (cyc >= 80) worst = std::max(worst, (x.segment<3>(kPos) - ref_at((cyc + 1) * config.model.ts).position).norm());
  }
  return worst;
}

TEST(NmpcSolver, FeedForwardOfTheReferenceAccelerationRemovesTheLag) {
  NmpcConfig config;
  const double with = circle_lag(config);
  config.feed_forward = false;
  const double without = circle_lag(config);
  std::printf("circle: worst distance to the reference %.3f m with feed-forward, %.3f m without\n", with, without);
  EXPECT_LT(with, 0.5 * without);
  EXPECT_LT(with, 0.2);
}

TEST(NmpcSolver, TheInputReferenceHoldsTheVehicleAgainstTheForce) {
  // At rest in a 1 m/s^2 push along +x: thrust |g e3 - b|, no rates (drag plays no part).
  NmpcConfig config;
  NmpcSolver solver(config);
  NmpcProblem p;
  p.x0.segment<3>(kPos) << 0, 0, 1;
  p.nominal_force << 1.0, 0, 0;
  for (int k = 0; k <= kN; ++k) p.reference[k].position << 0, 0, 1;
  NmpcPrediction pred;
  ASSERT_EQ(solver.solve_rti(p, &pred).termination, NmpcTermination::kRtiStep);
  for (int k = 0; k <= kN; ++k) {
    EXPECT_NEAR(solver.input_reference()[k][kThrust], std::hypot(1.0, config.model.gravity), 1e-9);
    EXPECT_NEAR(solver.input_reference()[k].head<3>().norm(), 0.0, 1e-9);
  }
  // The vehicle leans into the push: pitch < 0 tilts the thrust toward -x.
  EXPECT_LT(pred.x[kN][kPitch], -0.02);
}

TEST(NmpcSolver, TheLastQpIsTheOneSolvedWithItsSolution) {
  // gust_bench_nmpc --dump writes last_qp() with last_qp_solution(): the pair must match
  // (it used to be the QP rebuilt after the step, with the previous QP's solution).
  NmpcConfig config;
  NmpcSolver solver(config);
  NmpcProblem p;
  p.x0.segment<3>(kPos) << 0, 0, 1;
  p.nominal_force << 0, 1.0, 0;
  for (int k = 0; k <= kN; ++k) {
    p.reference[k].position << 0.1 * k, 0, 1;
    p.reference[k].velocity << 2.0, 0, 0;
    p.corridor[k] = box(Eigen::Vector3d(1, 0, 1), Eigen::Vector3d(3, 0.5, 0.5));
  }
  NmpcPrediction pred;
  auto previous = std::make_unique<NmpcQpSolution>();
  for (int cyc = 0; cyc < 3; ++cyc) {
    ASSERT_EQ(solver.solve_rti(p, &pred).termination, NmpcTermination::kRtiStep);
    const double residual = NmpcQpSolver::kkt_residual(solver.last_qp(), solver.last_qp_solution()).max();
    // At the RTI tolerance (1e-6 on the mean complementarity) the worst row is ~1e-4; the
    // previous cycle's solution (the old dump's pairing) is off by far more.
    EXPECT_LT(residual, 1e-3) << "cycle " << cyc;
    if (cyc > 0) {
      const double stale = NmpcQpSolver::kkt_residual(solver.last_qp(), *previous).max();
      EXPECT_GT(stale, 1e-2) << "cycle " << cyc;
    }
    *previous = solver.last_qp_solution();
    p.x0 = pred.x[1];
  }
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

// Far from the solution (a reference 1.5 m off, a side force, a tight corridor face) and
// to a tight tolerance: the merit line search keeps the SQP from overshooting, and a
// residual that stops falling tightens the QPs (it was the QP's own accuracy: the full
// steps had stalled at 1.3e-7 with sqp_tolerance 1e-7 on 1.7 % of gust_bench_nmpc).
TEST(NmpcSolver, ConvergedSqpReachesATightToleranceFromFarAway) {
  NmpcConfig config;
  config.sqp_tolerance = 1e-9;
  NmpcSolver solver(config);
  NmpcProblem p;
  p.x0.segment<3>(kPos) << 0, 0, 1;
  p.x0.segment<3>(kVel) << 1.5, -1.0, 0.3;
  p.x0[kRoll] = 0.3;
  p.nominal_force << 1.0, 2.0, 0;
  for (int k = 0; k <= kN; ++k) {
    p.reference[k].position << 0.1 * k, 1.5 + 0.03 * k, 1.4;
    p.reference[k].velocity << 2.0, 0.6, 0;
    p.reference[k].yaw = 0.8;
    p.corridor[k] = box(Eigen::Vector3d(1, 0.6, 1), Eigen::Vector3d(2.5, 0.9, 0.6));
  }
  NmpcPrediction pred;
  const NmpcSummary s = solver.solve_converged(p, &pred);
  std::printf("SQP: %d iterations, %d short steps, %d merit failures, kkt %.2e\n", s.sqp_iterations, s.short_steps,
              s.merit_failures, s.kkt_residual);
  EXPECT_EQ(s.termination, NmpcTermination::kConverged) << s.message << ", kkt " << s.kkt_residual;
  EXPECT_LE(s.kkt_residual, 1e-9);
  EXPECT_LT(s.defect, 1e-8);
  EXPECT_EQ(s.merit_failures, 0);
  // The merit: the objective on a rollout (no gaps), plus nu per unit of gap otherwise.
  std::array<State, kN + 1> x = pred.x;
  std::array<Input, kN + 1> u;
  std::array<Input, kN> u_obj;
  for (int k = 0; k < kN; ++k) u[k] = u_obj[k] = pred.u[k];
  u[kN] = u[kN - 1];
  const double j = solver.objective(p, x, u_obj);
  EXPECT_NEAR(solver.merit(p, x, u, 100.0), j, 1e-6 * std::abs(j));
  x[5][kPos] += 0.01;  // a 1 cm gap before stage 5 and a changed one after it
  const double gaps = (rk4_step(config.model, x[4], u[4], p.nominal_force) - x[5]).lpNorm<1>() +
                      (rk4_step(config.model, x[5], u[5], p.nominal_force) - x[6]).lpNorm<1>();
  EXPECT_NEAR(solver.merit(p, x, u, 100.0) - solver.objective(p, x, u_obj), 100.0 * gaps, 1e-6);
  EXPECT_GT(gaps, 0.01);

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
