// NmpcComponent: the gust_nmpc process around NmpcSolver (REFERENCE.md §Vehicle model,
// §Forward reachable set, §Replanning).
//
// Inputs
//   odometry (msg::Odometry, sensor): the newest sample with status OK / DEGRADED is the
//     measured state x0 of the next solve (never the previous prediction): p, v and yaw
//     (R = Rz(yaw) Ry(pitch) Rx(roll); yaw kept continuous across +-pi); roll / pitch
//     measured too with `use_measured_attitude`, else the commanded ones of the previous
//     prediction (nmpc_component_config.hpp says why). Its stamp (clamped to [now - odometry_timeout_s, now]) is
//     the time of stage 0. Non-finite fields or a quaternion far from unit norm: dropped.
//   external_force (msg::ExternalForce, command): valid estimates with status OK /
//     DEGRADED give the nominal force b_ext: per-axis dead band with hysteresis
//     (`force_dead_band`, `force_dead_band_hysteresis`: gust/core/dead_band.hpp), clamp
//     to +-`force_bound`; older than `force_timeout_s` -> 0.
//   reference_path (msg::ReferencePath, latched): stage k takes the path at
//     t_k = t0 + k ts (linear between samples; yaw unwrapped; after the end: the end
//     position at rest). path_end_in_horizon when the end is before t_N and the path
//     reaches the goal. Samples must be finite with strictly increasing t_ns.
//   corridor (msg::Corridor, latched): used only while corridor.path_id is the current
//     path's and sample_polytope has one entry per path sample; stage k takes the polytope
//     of the path sample nearest in time to t_k, or, when the last prediction puts stage k
//     outside it (a lagging vehicle), the latest earlier polytope holding that predicted
//     position (never one before stage k-1's). <= 32 halfspaces per polytope, finite,
//     non-zero normals, indices in range; otherwise dropped.
//   Without a reference path the vehicle holds the odometry position (and yaw) latched
//   when holding began, with no corridor constraints (health IDLE): no map is known here
//   that a box around the vehicle could respect, and the input/state bounds still hold.
// Outputs
//   trajectory_setpoint (command), `setpoint_rate_hz` (100 Hz), stamp = now: the latest
//     prediction sampled at now. Position: cubic Hermite between the stages' p and v;
//     velocity: its derivative; Euler angles: linear (the model integrates constant rates
//     over a stage). Acceleration, attitude, body rates and thrust are taken
//     `setpoint_lead_s` (0.15 s) further ahead: the tracking controller's attitude response
//     time, without which the loop is poorly damped. Acceleration: a_cmd = T R e3 - g e3 -
//     kd (I - r3 r3^T) v, i.e. the model's dv/dt minus the nominal force: what the thrust
//     must produce beyond gravity and rotor drag (a tracking controller with drag
//     compensation, as the sim's autopilot, then commands thrust T along R e3, and the
//     force's compensation is in it). yaw (wrapped), yaw_rate = commanded yaw-angle rate;
//     attitude, body_rates (Euler rates mapped to body rates), thrust filled. Beyond the
//     prediction's end (odometry lost for > 1 s) the last stage at rest. Nothing before
//     the first solve (the autopilot holds its start pose).
//   nmpc_prediction (sensor), per solve: N + 1 stages from t0 every ts with the safe
//     ellipsoid Q_k, the inputs (stage N repeats input N-1) and the polytope index.
//   nmpc_status (command), per control cycle: health (IDLE holding without a path, OK,
//     DEGRADED = not usable (corridor violation > solver.usable_violation) or slower than
//     `cycle_budget_ms`, FAILED = solver failure or no fresh odometry), path_id, solve /
//     cycle ms, iterations, KKT residual, max violation, tracking error |reference(t0) -
//     measured position|, consecutive failures, replan_request with the reason.
// Rates: one control cycle every 1 / `control_rate_hz` (= 1 / model.ts, 20 Hz); setpoints at
//   `setpoint_rate_hz`.
// Time budget: the cycle is one solve_rti (FRS ellipsoids + one QP; about 1 ms on a
//   desktop core) plus O(N x halfspaces) problem assembly; the setpoint tick is O(1).
// Parameters: NmpcComponentConfig (config/nmpc.yaml). Malformed messages are dropped,
//   counted (counters()) and warned about at most once a second; no handler throws.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "gust/core/bus.hpp"
#include "gust/core/dead_band.hpp"
#include "gust/core/log.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/nmpc/nmpc_component_config.hpp"
#include "gust/nmpc/nmpc_solver.hpp"

namespace gust::nmpc {

struct NmpcCounters {
  uint64_t rejected_odometry = 0;   // non-finite fields, quaternion not unit
  uint64_t unusable_odometry = 0;   // status INITIALIZING / INVALID
  uint64_t rejected_forces = 0;     // non-finite force
  uint64_t unusable_forces = 0;     // valid = false or status not OK / DEGRADED
  uint64_t rejected_paths = 0;      // no samples, dt <= 0, non-increasing stamps, non-finite
  uint64_t rejected_corridors = 0;  // > 32 halfspaces, non-finite, zero normal, bad index
  uint64_t mismatched_corridors = 0;  // path_id matches but sample count differs (once each)
  uint64_t solves = 0;
  uint64_t failed_solves = 0;       // QP failed or invalid problem
  uint64_t skipped_cycles = 0;      // no fresh odometry
  uint64_t setpoints = 0;
  uint64_t replan_requests = 0;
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
  // Fills reference, corridor and path_end_in_horizon of problem_ for stage times t0 + k ts;
  // the polytope index per stage into stage_polytope_ (0 when unconstrained).
  void build_reference(TimeNs t0);
  // Position of the stored prediction at t (false when there is none).
  bool prediction_position(TimeNs t, Eigen::Vector3d* p) const;
  // The stored prediction tau seconds after its stage 0 (clamped to the horizon) and the
  // input applied then.
  State sample_prediction(double tau, Input* u) const;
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
  std::unique_ptr<CorridorData> corridor_;
  uint32_t mismatch_warned_path_ = 0, mismatch_warned_revision_ = 0;

  // Hold point (no reference path), latched when holding begins.
  bool holding_ = false;
  Eigen::Vector3d hold_position_ = Eigen::Vector3d::Zero();
  double hold_yaw_ = 0.0;

  // Solver state.
  NmpcProblem problem_;
  std::array<uint32_t, kN + 1> stage_polytope_{};
  NmpcPrediction prediction_;
  NmpcSummary summary_;
  bool have_prediction_ = false;
  TimeNs prediction_t0_ = 0;
  Eigen::Vector3d prediction_force_ = Eigen::Vector3d::Zero();  // b_ext of the prediction
  TimeNs last_solve_ = 0;
  bool solved_before_ = false;
  int consecutive_failures_ = 0;

  uint32_t setpoint_seq_ = 0, prediction_seq_ = 0, status_seq_ = 0;
  NmpcCounters counters_;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::nmpc
