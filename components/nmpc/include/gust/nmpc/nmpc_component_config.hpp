// Configuration of the gust_nmpc process (NmpcComponent): the algorithm sections of
// config/nmpc.yaml (NmpcConfig) plus the section `component` read here. Plain struct, no
// DDS, so the shipped file is tested with the algorithm library.
#pragma once

#include <string>

#include "gust/nmpc/nmpc_config.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::nmpc {

struct NmpcComponentConfig {
  NmpcConfig nmpc;  // top-level sections model, weights, near_goal, bounds, penalty, frs, solver

  // Section `component`:
  // Control cycle (one solve_rti). The warm start shifts the last solution by one stage,
  // so it must equal 1 / model.ts.
  double control_rate_hz = 20.0;  // `control_rate_hz`
  double setpoint_rate_hz = 100.0;  // `setpoint_rate_hz`, in [control_rate_hz, 1000]
  // No solve without an odometry sample received within this (receive time, bus clock).
  double odometry_timeout_s = 0.2;  // `odometry_timeout_s`, in [0.01, 5]
  // Nominal force: per axis, |f_i| <= dead band is taken as 0 (estimator noise is not a
  // force); each axis is clamped to +-force_bound (the thrust range must stay able to
  // hover against it); an estimate older than force_timeout_s (receive time) is dropped.
  double force_dead_band = 0.5;   // `force_dead_band`, m/s^2, in [0, 5]
  // `force_dead_band_hysteresis`, m/s^2, in [0, force_dead_band]: an axis past the band
  // returns to 0 only below force_dead_band minus this (gust/core/dead_band.hpp).
  double force_dead_band_hysteresis = 0.25;
  double force_bound = 5.0;       // `force_bound`, m/s^2, in (0, 15]
  double force_timeout_s = 1.0;   // `force_timeout_s`, in [0.05, 10]
  // Plausibility of external_force (gust::msgs::ForceGate): an estimate beyond this
  // per-axis envelope is a fault, not wind (the thrust cannot counter it: at most
  // (bounds.max_thrust_g - 1) g), and one that jumps beyond its own uncertainty is refused
  // unless the new level persists (a real step). Refused estimates are counted, reported
  // in nmpc_status (DEGRADED) and never flown against. `force_envelope`, m/s^2, in
  // (0, (max_thrust_g - 1) g].
  double force_envelope = 9.81;
  // The FRS disturbance bound per axis. true: the estimator's residual_bound (when
  // nominal_valid) plus the part of the nominal force the dead band removed, clamped to
  // [disturbance_bound_min, disturbance_bound_max]: it grows in turbulence and shrinks in
  // steady wind; without a usable estimate within force_timeout_s it is
  // disturbance_bound_max (the force is unknown). false, or estimates without statistics:
  // the constant frs.disturbance_bound. `adaptive_disturbance_bound`.
  bool adaptive_disturbance_bound = true;
  // true: the model's force never lies farther than the reachable-set bound from the
  // latest accepted estimate: an axis whose estimate left the band nominal +- bound moves
  // the model force to the band's edge (a force step before the statistics confirm it,
  // a gust beyond the bound). The nominal alone lags a step by its detection time, during
  // which the force error exceeds anything the reachable set covers (wind shear).
  // `nominal_within_bound`.
  bool nominal_within_bound = true;
  // The band's half-width as a fraction of the bound, in [0, 1]: 1 lets the model force
  // sit anywhere within the reachable set's cover of the estimate; 0 makes it the latest
  // estimate itself (the nominal then only sets the bound). 0.25 from a sweep on the
  // turbulent forest (docs/results.md, issue 16): in turbulence the bound is large, and a
  // model force up to a whole bound off the estimate left the vehicle offset by every gust;
  // the estimate itself (0) over-corrects when a gust ends before the lagging estimate does.
  // `model_force_band`.
  double model_force_band = 0.25;
  double disturbance_bound_min = 0.3;  // `disturbance_bound_min`, m/s^2, in [0, disturbance_bound_max]
  double disturbance_bound_max = 1.5;  // `disturbance_bound_max`, m/s^2, in (0, 5]
  // Never unconstrained: a new path is flown with the previous corridor's polytopes that
  // hold the vehicle until its own corridor arrives; after this long without it (or at
  // once when its corridor failed, or no previous polytope holds the vehicle) the NMPC
  // brakes to a hold inside those polytopes and reports DEGRADED. `corridor_wait_s`, in
  // [0, 5].
  double corridor_wait_s = 0.3;
  // Replan request (REFERENCE.md §Replanning): a prediction stage farther than this from
  // its reference sample, more than max_consecutive_failures failed solves in a row, or
  // odometry farther than replan_odometry_distance from the previous prediction at now.
  double replan_reference_distance = 1.0;  // `replan_reference_distance`, m, in (0, 100]
  // true: a stage's distance counts only beyond what its reachable set explains (the safe
  // ellipsoid's largest semi-axis less the body radius): a vehicle pushed about inside its
  // tube is not off its path, as a nominal-force change inside the residual bound is no
  // reason to replan either. Off by default: in the turbulent forest it halved the replans
  // but tripled the cycles flown with the corridor violated, one flight's clearance fell to
  // 0.03 m and one collided (docs/results.md, Table III). `replan_distance_covers_tube`.
  bool replan_distance_covers_tube = false;
  int max_consecutive_failures = 2;        // `max_consecutive_failures`, in [0, 100]
  double replan_odometry_distance = 2.0;   // `replan_odometry_distance`, m, in (0, 100]
  // Roll and pitch of stage 0. true (default): measured, like p, v and yaw. false: the
  // previous prediction's angles at t0 (the commanded thrust direction), for a vehicle
  // whose controller does not reach the commanded attitude at all (an attitude estimate
  // that is not trusted). Without setpoint_lead_s either choice oscillates with the sim's
  // autopilot: it reaches the commanded thrust direction ~0.1 s late, so measured angles
  // lag the plan and commanded ones integrate the velocity error. Measured angles are
  // used whenever there is no recent prediction.
  bool use_measured_attitude = true;  // `use_measured_attitude`
  // The setpoint's acceleration, attitude, body rates and thrust are taken this far ahead
  // of its position and velocity in the prediction: the tracking controller's response
  // time, so the commanded thrust direction is reached when the plan needs it. The sim's
  // autopilot reaches 63 % of an acceleration step after 0.13 s and overshoots
  // (tests/nmpc/component_test.cpp measures it); 0.2 s, within [rise, rise + 0.1], had
  // the least path error and control cost in the Table I sweep (docs/results.md, 0.15
  // before).
  double setpoint_lead_s = 0.2;  // `setpoint_lead_s`, in [0, 0.5]
  // A cycle (FRS + RTI, wall time) slower than this is reported DEGRADED.
  double cycle_budget_ms = 25.0;  // `cycle_budget_ms`, in (0, 1000]
  // false: external_force is ignored (b_ext = 0), the force-unaware baseline of the
  // paper's Table II. `use_force_estimate`.
  bool use_force_estimate = true;

  // Empty when valid, else "key = value: must be rule" (nmpc.validate() included).
  std::string validate() const;
  // Reads the whole file; does not call finish(). Throws ConfigError naming the key.
  static NmpcComponentConfig load(const ConfigNode& root);
};

}  // namespace gust::nmpc
