// NmpcComponent: the gust_nmpc process around NmpcSolver (REFERENCE.md §Vehicle model,
// §Forward reachable set, §Replanning).
//
// Inputs
//   odometry (msg::Odometry, sensor): the newest sample with status OK / DEGRADED is the
//     measured state x0 of the next solve (never the previous prediction): p, v and yaw
//     (R = Rz(yaw) Ry(pitch) Rx(roll); yaw kept continuous across +-pi); roll / pitch
//     measured too with `use_measured_attitude`, else the commanded ones of the previous
//     prediction (nmpc_component_config.hpp says why). Its stamp (clamped to [now - odometry_timeout_s, now]) is
//     the time of stage 0. Samples failing gust::msgs::check_odometry, older than the newest
//     one taken, or stamped beyond now + odometry_timeout_s: dropped.
//   external_force (msg::ExternalForce, command): valid estimates with status OK /
//     DEGRADED that pass gust::msgs::ForceGate (finite, inside +-`force_envelope`, no jump
//     beyond their own uncertainty unless it persists: a real step) give the nominal force
//     b_ext: `nominal_force` of the estimator's statistics when nominal_valid (else the raw
//     `force`), per-axis dead band with hysteresis (`force_dead_band`,
//     `force_dead_band_hysteresis`: gust/core/dead_band.hpp), clamp to +-`force_bound`;
//     older than `force_timeout_s` -> 0. Refused estimates: counted, DEGRADED with the
//     reason until an estimate is accepted again (at most force_timeout_s). The FRS disturbance bound per axis
//     (`adaptive_disturbance_bound`): residual_bound + |nominal - b_ext| clamped to
//     [`disturbance_bound_min`, `disturbance_bound_max`]; the maximum while no usable
//     estimate is fresh and while estimates are being refused (the force is in doubt,
//     e.g. the first keyframes of a real step); frs.disturbance_bound when not adaptive or
//     without statistics. With `nominal_within_bound`, an axis whose raw `force` lies
//     farther than `model_force_band` x that bound from b_ext moves b_ext to the band's
//     edge (a step before the statistics confirm it, a gust: the rest of the error is then
//     what the reachable set covers; the default quarter band follows gusts closely
//     without holding on to the lagging estimate when a gust ends).
//   reference_path (msg::ReferencePath, latched): stage k takes the path at
//     t_k = t0 + k ts (position, velocity, acceleration: the feed-forward of
//     NmpcConfig::feed_forward; linear between samples; yaw unwrapped; after the end: the
//     end position at rest). path_end_in_horizon when the end is before t_N and the path
//     reaches the goal. Samples must be finite (acceleration too), with strictly increasing t_ns.
//   corridor (msg::Corridor, latched): adopted only for the current path and only when
//     valid (gust::msgs::check_corridor: >= 1 polytope of 4..32 finite unit-normal
//     halfspaces, indices in range) and holding every path sample in its polytope (2 cm).
//     One for an earlier path_id is ignored (stale / stray), one for a later path waits for
//     it; all refusals counted. Stage k takes the polytope of the path sample nearest in
//     time to t_k, or, when the last prediction puts stage k outside it (a lagging
//     vehicle), the latest earlier polytope holding that predicted position (never one
//     before stage k-1's); or the next polytope, when the stage's reference has left the
//     sample's polytope tightened by the stage's last safe ellipsoid and the next one
//     holds the predicted position and the reference deeper (choose_stage_polytope).
//   Never unconstrained while moving: until the current path has a valid corridor, the
//     stages are constrained by the last valid corridor's polytopes holding the vehicle
//     (and each stage's predicted position), constraint_source PREVIOUS_CORRIDOR, DEGRADED.
//     When the path's corridor failed or was refused, when none arrives within
//     `corridor_wait_s`, or when no earlier polytope holds the vehicle, the NMPC brakes to
//     a hold (the 2 m/s^2 stopping point when the holding polytope contains it, else the
//     position) inside those polytopes, or unconstrained only when none holds the vehicle
//     (constraint_source NONE); DEGRADED "braking to a hold: why", brake_events +1. A valid
//     corridor for the path resumes tracking.
//   Without a reference path the vehicle holds the odometry position (and yaw) latched
//   when holding began, with no corridor constraints (health IDLE): no map is known here
//   that a box around the vehicle could respect, and the input/state bounds still hold.
// Outputs
//   trajectory_setpoint (command), `setpoint_rate_hz` (100 Hz), stamp = now: the latest
//     prediction sampled at now. Position: cubic Hermite between the stages' p and v;
//     velocity: its derivative; Euler angles: linear (the model integrates constant rates
//     over a stage). Acceleration, attitude, body rates and thrust are taken
//     `setpoint_lead_s` (0.2 s) further ahead: the tracking controller's attitude response
//     time, without which the loop is poorly damped. Acceleration: a_cmd = T R e3 - g e3 -
//     kd (I - r3 r3^T) v, i.e. the model's dv/dt minus the nominal force: what the thrust
//     must produce beyond gravity and rotor drag (a tracking controller with drag
//     compensation, as the sim's autopilot, then commands thrust T along R e3, and the
//     force's compensation is in it). yaw (wrapped), yaw_rate = commanded yaw-angle rate;
//     attitude, body_rates (Euler rates mapped to body rates), thrust filled. Odometry
//     lost (no solve for odometry_timeout_s): the setpoints stop along the last
//     prediction's path, at kStopDeceleration (2 m/s^2) from its speed then, then stay
//     there (velocity 0, acceleration against the known force, attitude_valid false)
//     until odometry returns -- never flying the prediction's unverified tail open loop
//     (found by tests/launch/chaos_flight_test.cpp: SIGKILLing gust_force_estimator
//     mid-flight, the last prediction carried the vehicle out of the world's top). Beyond
//     the prediction's end without a stop (no solve for 1 s) the last stage at rest.
//     Nothing before the first solve (the autopilot holds its start pose).
//   nmpc_prediction (sensor), per solve: N + 1 stages from t0 every ts with the safe
//     ellipsoid Q_k, the inputs (stage N repeats input N-1) and the polytope index.
//   nmpc_status (command), per control cycle: health (IDLE holding without a path, OK,
//     DEGRADED = not usable (corridor violation > solver.usable_violation) or slower than
//     `cycle_budget_ms`, FAILED = solver failure or no fresh odometry), path_id, solve /
//     cycle ms, iterations, KKT residual, max violation, tracking error |reference(t0) -
//     measured position|, consecutive failures, replan_request with the reason (a stage
//     farther than `replan_reference_distance` from its reference (with
//     `replan_distance_covers_tube`, off by default: beyond what its reachable set
//     explains); too many failed solves;
//     odometry far from the last prediction), the constraint source, the FRS bound used,
//     the fallback / brake / rejected-corridor / refused-force counters, and the tube
//     share (min_tube_share, reduced_tube_cycles: frs.scale_to_corridor).
// Rates: one control cycle every 1 / `control_rate_hz` (= 1 / model.ts, 20 Hz); setpoints at
//   `setpoint_rate_hz`.
// Time budget: the cycle is one solve_rti (FRS ellipsoids + one QP; about 1 ms on a
//   desktop core) plus O(N x halfspaces) problem assembly; the setpoint tick is O(1).
// Parameters: NmpcComponentConfig (config/nmpc.yaml). Malformed messages are dropped,
//   counted (counters()) and warned about at most once a second; no handler throws.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "gust/core/bus.hpp"
#include "gust/core/dead_band.hpp"
#include "gust/core/log.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/msgs/validate.hpp"
#include "gust/nmpc/nmpc_component_config.hpp"
#include "gust/nmpc/nmpc_solver.hpp"

namespace gust::nmpc {

struct NmpcCounters {
  uint64_t rejected_odometry = 0;   // msgs::check_odometry, older than the newest taken, future stamps
  uint64_t unusable_odometry = 0;   // status INITIALIZING / INVALID
  uint64_t rejected_forces = 0;     // msgs::ForceGate: non-finite, outside force_envelope, jumps
  uint64_t unusable_forces = 0;     // valid = false or status not OK / DEGRADED
  uint64_t rejected_paths = 0;      // no samples, dt <= 0, non-increasing stamps, non-finite
  uint64_t rejected_corridors = 0;  // invalid (msgs::check_corridor), stale path_id, not holding the path
  uint64_t corridor_fallbacks = 0;  // cycles constrained by an earlier corridor's polytopes
  uint64_t brake_events = 0;        // brakes to a hold for want of a valid corridor
  uint64_t solves = 0;
  uint64_t failed_solves = 0;       // QP failed or invalid problem
  uint64_t skipped_cycles = 0;      // no fresh odometry
  uint64_t setpoints = 0;
  uint64_t replan_requests = 0;
  uint64_t reduced_tube_cycles = 0; // solves that kept less than the full reachable-set margin on some stage
};

class NmpcComponent {
 public:
  // Throws std::invalid_argument when config.validate() fails.
  NmpcComponent(Bus& bus, const NmpcComponentConfig& config);
  ~NmpcComponent();
  NmpcComponent(const NmpcComponent&) = delete;
  NmpcComponent& operator=(const NmpcComponent&) = delete;

  const NmpcCounters& counters() const { return counters_; }
  const NmpcSummary& last_summary() const { return summary_; }
  // Called after every solve with the QP that was solved, its solution and the summary
  // (benches record the closed loop's QPs with it: gust_bench_nmpc). On the cycle's thread.
  using QpObserver = std::function<void(const NmpcQp&, const NmpcQpSolution&, const NmpcSummary&)>;
  void set_qp_observer(QpObserver observer) { qp_observer_ = std::move(observer); }
  // The latest prediction (valid once has_prediction()) and the time of its stage 0.
  bool has_prediction() const { return have_prediction_; }
  const NmpcPrediction& prediction() const { return prediction_; }
  TimeNs prediction_time() const { return prediction_t0_; }
  const NmpcComponentConfig& config() const { return config_; }

 private:
  struct Path;
  struct CorridorData;

  void on_odometry(const msg::Odometry& m);
  void on_force(const msg::ExternalForce& m);
  void on_path(const msg::ReferencePath& m);
  void on_corridor(const msg::Corridor& m);
  void on_cycle();
  void on_setpoint_tick();

  Eigen::Vector3d nominal_force(TimeNs now) const;
  Eigen::Vector3d disturbance_bound(TimeNs now) const;
  // Fills reference, corridor and path_end_in_horizon of problem_ for stage times t0 + k ts;
  // the polytope index per stage into stage_polytope_ (0 when unconstrained); decides the
  // constraint source and whether to brake.
  void build_reference(TimeNs t0, const Eigen::Vector3d& p_meas, const Eigen::Vector3d& v_meas);
  // "" when every path sample lies in its polytope (kHoldTolerance), else why not.
  std::string holds_path(const CorridorData& c) const;
  // Makes c the current path's corridor when it holds the path (else it is refused and the
  // path has no valid corridor).
  void adopt(std::unique_ptr<CorridorData> c);
  // A polytope of c holding p (preferred first), or -1.
  static int holding_polytope(const CorridorData& c, const Eigen::Vector3d& p, int preferred = -1);
  // Position of the stored prediction at t (false when there is none).
  bool prediction_position(TimeNs t, Eigen::Vector3d* p) const;
  // Safe ellipsoid of the stored prediction's stage nearest t (q untouched when none).
  void prediction_ellipsoid(TimeNs t, Mat3* q) const;
  // The polytope of c, >= lowest (the previous stage's), for a stage whose reference
  // sample lies in polytope idx, with reference p_ref, predicted position p_hat and safe
  // ellipsoid q (build_reference).
  static uint32_t choose_stage_polytope(const CorridorData& c, uint32_t lowest, uint32_t idx,
                                        const Eigen::Vector3d& p_ref, const Eigen::Vector3d& p_hat, const Mat3& q);
  // The stored prediction tau seconds after its stage 0 (clamped to the horizon) and the
  // input applied then.
  State sample_prediction(double tau, Input* u) const;
  void begin_blind_stop(TimeNs now);
  double blind_stop_tau(double t) const;
  void publish_prediction(TimeNs t0);
  void publish_status(TimeNs t0, msg::NmpcHealth health, const std::string& reason, bool replan,
                      double tracking_error);
  void warn(const std::string& what);

  Bus& bus_;
  NmpcComponentConfig config_;
  NmpcSolver solver_;
  Publisher<msg::TrajectorySetpoint> setpoint_pub_;
  Publisher<msg::NmpcPrediction> prediction_pub_;
  Publisher<msg::NmpcStatus> status_pub_;

  // Newest inputs.
  bool have_odometry_ = false;
  TimeNs odometry_received_ = 0;
  TimeNs odometry_stamp_ = 0;
  State odometry_ = State::Zero();
  bool have_yaw_ = false;
  bool have_force_ = false;
  TimeNs force_received_ = 0;
  ForceDeadBand dead_band_;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();  // after dead band and bound
  std::unique_ptr<Path> path_;
  TimeNs path_received_ = 0;
  std::unique_ptr<CorridorData> corridor_;          // the current path's, valid, holds the path
  std::unique_ptr<CorridorData> fallback_;          // the last valid corridor of an earlier path / revision
  std::unique_ptr<CorridorData> pending_corridor_;  // valid, for a path not received yet
  std::string corridor_failed_;                     // the current path's corridor was refused / failed: why
  int fallback_polytope_ = -1;                      // fallback polytope that held the vehicle last cycle
  msg::NmpcConstraintSource source_ = msg::CONSTRAINT_NONE;
  bool braking_ = false;
  std::string brake_reason_;
  Eigen::Vector3d brake_position_ = Eigen::Vector3d::Zero();
  double brake_yaw_ = 0.0;
  msgs::ForceGate force_gate_;
  Eigen::Vector3d force_bound_ = Eigen::Vector3d::Zero();  // adaptive FRS bound of the last estimate
  std::string force_refused_;
  TimeNs force_refused_at_ = 0;
  static constexpr double kHoldTolerance = 0.02;
  // m: a stage leaves its reference sample's polytope for the next one when that holds the
  // reference this much deeper (choose_stage_polytope).
  static constexpr double kStageSwitchMargin = 0.02;  // m, a path sample this far outside its polytope is held

  // Hold point (no reference path), latched when holding begins.
  bool holding_ = false;
  Eigen::Vector3d hold_position_ = Eigen::Vector3d::Zero();
  double hold_yaw_ = 0.0;

  QpObserver qp_observer_;

  // Solver state.
  NmpcProblem problem_;
  std::array<uint32_t, kN + 1> stage_polytope_{};
  NmpcPrediction prediction_;
  NmpcSummary summary_;
  bool have_prediction_ = false;
  TimeNs prediction_t0_ = 0;
  // Odometry lost: the setpoints stop along the last prediction (begin_blind_stop).
  static constexpr double kStopDeceleration = 2.0;  // m/s^2, of the blind stop and the brake to a hold
  bool blind_stop_ = false;
  TimeNs blind_t0_ = 0;
  double blind_tau0_ = 0.0;      // s into the prediction where the stop began
  double blind_duration_ = 0.0;  // s, speed / kStopDeceleration
  Eigen::Vector3d prediction_force_ = Eigen::Vector3d::Zero();  // b_ext of the prediction
  TimeNs last_solve_ = 0;
  bool solved_before_ = false;
  int consecutive_failures_ = 0;

  uint32_t setpoint_seq_ = 0, prediction_seq_ = 0, status_seq_ = 0;
  NmpcCounters counters_;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::nmpc
