// Configuration of the NMPC: a plain struct with documented defaults (REFERENCE.md),
// loaded strictly from YAML (config/nmpc.yaml) by NmpcConfig::load.
//
// Cost (weights multiply squared errors; no factor 1/2):
//   sum_{k=1}^{N-1} position |p_k - p_ref|^2 + yaw (yaw_k - yaw_ref)^2
//                   + velocity |v_k - v_ref|^2 + attitude |(roll, pitch)_k - (roll, pitch)_ref|^2
// + sum_{k=0}^{N-1} sum_j input_j (u_k - u_ref,k)_j^2
//                   + rate_j ((u_k - u_{k-1}) - (u_ref,k - u_ref,k-1))_j^2
// + terminal_position |p_N - p_ref|^2 + terminal_yaw (yaw_N - yaw_ref)^2
// + [path end inside the horizon] terminal_velocity |v_N - v_ref|^2
// + corridor_penalty * sum corridor slack + state_penalty * sum state-bound slack.
// With `feed_forward` (default) u_ref,k and (roll, pitch)_ref are what flying the
// reference exactly takes (NmpcSolver: the thrust vector of the reference acceleration
// against gravity, b_ext and drag, the Euler angles of that vector at the reference yaw,
// their differences as rates), so following the reference costs no input effort and the
// rate cost no longer trails it (issue 22: the 0.2 s lag of the input-rate-heavy cost);
// without it u_ref = u_hover = [0, 0, 0, |g e3 - b_ext|] and the attitude reference is
// level (the released scheme). u_{-1} is the last applied input, u_ref,-1 = u_ref,0. When the path end
// is inside the horizon the `near_goal` weights replace position, input, rate and
// terminal_position (the released planner's switch).
//
// The yaw weights (20, not the 1 used before): the depth camera looks along the heading,
// so the heading must follow the reference's direction of motion or the vehicle flies
// into space it has not seen. At 1 the heading took > 3 s to follow a 90 deg turn at
// 1.5 m/s (1.15 s flown outside the 87 deg field of view; tests/nmpc/nmpc_test.cpp
// HeadingFollowsATurn...), and in the turbulent forest the velocity was outside the view
// 55 % of the moving time; chosen by the sweep in docs/results.md (Heading).
#pragma once

#include <optional>
#include <string>

#include "gust/core/validate.hpp"
#include "gust/nmpc/frs.hpp"
#include "gust/nmpc/model.hpp"
#include "gust/nmpc/ocp_qp.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::nmpc {

using ConfigIssue = gust::ConfigIssue;  // gust/core/validate.hpp

// The position and rate weights (15 / 10; the released planner's 7 / 80 before): chosen
// by the Table I sweep of docs/results.md (rate in {80, 20, 10, 5} x position in {7, 15,
// 30} x setpoint lead in {0.15, 0.2}), the point with the least path error and control
// cost whose Table II and III flights kept their success; the heavy rate weight made every
// change of tilt slow, so a force step or a corridor switch left the vehicle behind.
struct CostWeights {
  double position = 15.0;          // 1/m^2
  double yaw = 20.0;               // 1/rad^2 (the heading carries the camera: see the file comment)
  double velocity = 0.0;           // s^2/m^2 (stage velocity tracking; off by default)
  double attitude = 0.0;           // 1/rad^2, roll and pitch against the reference's
  Input input = Input::Constant(1.0);   // on [roll_rate, pitch_rate, yaw_rate, T - T_hover]
  Input rate = Input::Constant(10.0);   // on u_k - u_{k-1} (minus the reference's change)
  double terminal_position = 25.0;
  double terminal_yaw = 20.0;
  double terminal_velocity = 20.0;  // only when the path end is inside the horizon
};

struct NmpcConfig {
  ModelParams model;  // model.drag (`model.drag`), model.ts (`model.ts`)
  CostWeights weights;    // `weights`
  CostWeights near_goal;  // `near_goal`: 15 / 1.5 / 10 / 25 (+ terminal velocity 20)
  // Bounds (REFERENCE.md): `bounds.*`
  double max_euler_rate = 1.5707963267948966;  // rad/s, |roll/pitch/yaw rate| (90 deg/s)
  double min_thrust_g = 0.5;                   // thrust in [min, max] x g (mass-normalised)
  double max_thrust_g = 2.0;
  double max_velocity = 2.0;                   // m/s, per axis, soft
  double max_tilt = 1.2566370614359172;        // rad, |roll|, |pitch| (0.4 pi), soft
  // Exact L1 penalties of the soft constraints (`penalty.corridor`, `penalty.state`).
  double corridor_penalty = 2000.0;
  double state_penalty = 2000.0;
  FrsOptions frs;  // `frs.*`
  // `frs.scale_to_corridor`: where a stage's safe ellipsoid (body (+) reachable set) does
  // not fit its polytope, keep the body's margin and only the share of the reachable-set
  // margin the polytope has room for (NmpcSolver, tube_share), instead of a constraint
  // violated on opposite faces at once, whose slacks then sum to a constant and no longer
  // hold the vehicle anywhere (the forest collisions of issue 16). false: the full margin.
  bool scale_tube_to_corridor = true;
  // `feed_forward`: the input and attitude references come from the reference's
  // acceleration (see the cost above); false: hover and level.
  bool feed_forward = true;
  // Solver (`solver.*`).
  QpOptions qp;                     // qp.max_iterations, tolerances
  int sqp_max_iterations = 50;      // converged mode
  double sqp_tolerance = 1e-7;      // converged mode: KKT residual (inf-norm, absolute)
  // A solve whose worst corridor violation exceeds this (m) is flagged not usable.
  double usable_violation = 0.2;

  NmpcConfig();
  std::optional<ConfigIssue> validate() const;
  // Reads `node` (all keys optional, defaults above); throws gust::ConfigError naming
  // the key, value and rule.
  static NmpcConfig load(const ConfigNode& node);
};

}  // namespace gust::nmpc
