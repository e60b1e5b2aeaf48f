// FrontendComponent: the gust_frontend process around KinodynamicAstar and
// ReplanStateMachine (REFERENCE.md §Front-end, §Replanning).
//
// Inputs
//   goal (msg::Goal, latched): checked with gust::msgs::check_goal (dropped and counted
//     otherwise), then against the geofence (`geofence`, geofence.hpp): a goal outside it is
//     refused with a planner_status "goal_refused: goal <id> refused: ... outside the
//     geofence ..." (ReplanStateMachine::refuse_goal: WAIT_GOAL when idle, else HOLD with a
//     braking path and no goal). Each other goal is a new goal (PLAN, or REPLAN when
//     moving). An occupied goal is moved only within search.goal_search_radius and only to
//     the vehicle's side of the obstacle (kinodynamic_astar.hpp), else the search fails
//     kGoalInCollision. yaw / use_yaw are not used (the path's yaw follows its horizontal
//     velocity).
//   odometry (msg::Odometry, sensor): checked with gust::msgs::check_odometry (finite, unit
//     quaternion, speeds / rates in limits; refused and counted otherwise); the newest
//     sample with status OK or DEGRADED is the vehicle state (start of PLAN searches, goal-reached fallback). A tick without one
//     received within `odometry_timeout_s` (receive time, bus clock), or, with
//     `require_map`, before the first map, does nothing (a goal waits).
//   external_force (msg::ExternalForce, command): checked with
//     gust::msgs::check_external_force against `force_envelope` (m/s^2, default 9.81 =
//     2 g max thrust - g): an estimate outside (e.g. 1e6 m/s^2 marked valid) is refused,
//     counted (rejected_forces), warned about and reported: an active planner goes HOLD
//     (force_implausible, the reason quoted); it is never planned with. Then only estimates
//     with valid = true and status OK / DEGRADED are used: the raw force feeds the jump stop
//     (replan.force_jump_stop); estimates the gust::msgs::ForceGate refuses (a jump beyond
//     their own uncertainty, not yet confirmed) are counted (gated_forces) and not used for
//     the nominal; of the rest, those with nominal_valid give the nominal force and
//     residual bound the state machine plans with (others counted, forces_without_nominal).
//     The newest estimate per tick counts.
//   occupancy_map (msg::OccupancyMap, latched): decoded into an OccupancyView (policy
//     `map_policy`: unknown free, outside the window occupied, hidden_depth 0.5 m behind
//     each seen surface occupied) and an InflatedViewChecker for the check radius:
//     search.inflation_radius, raised to search_check_radius() (clearance.hpp: the corridor's
//     `corridor_inflation_radius`, the map's voxel, the sub-step spacing, the force
//     envelope) when that is larger, so a path the front-end accepts always gets a corridor.
//     A map that does not parse is dropped and counted; the previous view stays in use.
//   nmpc_status (msg::NmpcStatus, command): replan_request and consecutive_failures,
//     taken only when the status is about the latest published path (path_id), so a
//     request about a superseded path does not trigger again.
//   nmpc_prediction (msg::NmpcPrediction, sensor): stage `tube_stage`'s safe ellipsoid
//     (body (+) reachable set of the force residual) sets the tube clearance the search
//     prefers (below). The predicted state at the tick time
//     (linear interpolation between stages; acceleration = the stage's velocity slope)
//     is the start of REPLAN searches; the last stage is the "predicted end" for goal
//     reached; |reference(now) - prediction(now)| is the tracking error. Without a
//     prediction covering now, odometry is used.
// Outputs
//   reference_path (msg::ReferencePath, latched): after every successful search; path_id
//     +1 per published path; samples every reference_dt from the tick time (t_ns on the
//     bus clock), p, v, total a (input + nominal force), yaw; nominal_force = the force the
//     search assumed; reaches_goal false for partial paths. On entering HOLD a braking path
//     is published (constant deceleration `hold_deceleration` from the predicted / measured
//     state to rest, then `hold_duration_s` at rest), reaches_goal false.
//   planner_status (msg::PlannerStatus, latched): on every transition, with the state,
//     previous state, "reason: message", goal_id, path_id (latest published), replans and
//     the last search time.
// Tube clearance (issue 16): in turbulence the NMPC's safe ellipsoids grow to where a
//   path through a gap that only fits the body cannot be flown (the late stages stop
//   before the gap, the prediction falls behind, the NMPC asks for replans of the same
//   gap). So each search first runs at tube_check_radius() of the latest prediction's
//   stage `tube_stage` (capped at `tube_max_radius`, on its own InflatedViewChecker of the
//   current map); when that finds no path (a start or goal that close to an obstacle, a
//   forest with no wider gap) it searches at the check radius as before. The map check of
//   the current path stays at the check radius: the tube is a preference, the check radius
//   the rule. `tube_stage` 0 (the default) turns it off.
// Rates: one tick every 1 / `tick_rate_hz` (20 Hz default) runs the state machine; a
//   search it asks for runs inline in that tick. The path is checked against a new map at
//   most replan.map_check_rate_hz, from the sample at now on: every
//   replan.map_check_stride-th sample (1 by default: every one) and, between them, points
//   at most max_check_spacing() apart (clearance.hpp), so with stride 1 the check refuses
//   every path the corridor's seed check would (the check radius includes no sag for the
//   chords of a larger stride).
// Time budget: one search is capped at search.time_budget_ms (50 ms default, one tick at
//   20 Hz) of wall time; building the checker for a new map costs ~ occupied voxels x
//   the ball's voxels (a few ms for a 12 x 12 x 6 m window at 0.1 m).
// Parameters: FrontendComponentConfig (config/frontend.yaml). Malformed messages (NaN /
//   inf fields, wrong sizes, bad maps) are dropped, counted (counters()) and warned about
//   at most once a second; no handler throws.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/frontend/frontend_config.hpp"
#include "gust/frontend/geofence.hpp"
#include "gust/frontend/kinodynamic_astar.hpp"
#include "gust/frontend/replan_state_machine.hpp"
#include "gust/frontend/search_result.hpp"
#include "gust/mapping/occupancy_view.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/msgs/validate.hpp"

namespace gust::frontend {

struct FrontendComponentConfig {
  FrontendConfig frontend;  // `reference_dt`, `search`, `replan` (frontend_config.hpp)
  double tick_rate_hz = 20.0;  // `tick_rate_hz`, in [1, 200]: state machine rate
  // true: no search before the first occupancy_map (the safe default). false: plan in an
  // empty unbounded world until a map arrives (bench / bring-up without mapping).
  bool require_map = true;  // `require_map`
  double odometry_timeout_s = 0.5;  // `odometry_timeout_s`, in [0.01, 10]
  // m/s^2, per axis of the fastest axis, braking of the HOLD path; `hold_deceleration`,
  // in (0, 30]. Below search.max_acc so the input stays feasible against a force.
  double hold_deceleration = 1.5;
  double hold_duration_s = 2.0;  // `hold_duration_s`, in [0.1, 60]: rest part of the HOLD path
  // Section `map_policy` (occupancy_view.hpp). Unknown voxels up to 0.5 m behind a seen
  // surface (from the vehicle) count as occupied: an obstacle's unseen back is solid, so a
  // path never passes just behind a surface the camera saw from the front (issue 16).
  mapping::OccupancyPolicy map_policy{mapping::UnknownPolicy::kFree, mapping::UnknownPolicy::kOccupied, 0.5};
  // false: external_force is ignored and the search plans with zero nominal force (the
  // force-unaware baseline of the paper's Table II). `use_force_estimate`.
  bool use_force_estimate = true;
  // m/s^2, per world axis: the physical envelope of an external force estimate
  // (gust::msgs::envelope_from_thrust of the vehicle's 2 g max thrust: 9.81). Larger
  // estimates are faults. `force_envelope`, in (0, 100].
  double force_envelope = 9.81;
  // m, the corridor's polytope.inflation_radius (config/corridor.yaml): the clearance rule
  // (clearance.hpp) keeps every accepted path coverable by the corridor. Keep both equal.
  // `corridor_inflation_radius`, in [0, 5].
  double corridor_inflation_radius = 0.12;
  // Section `geofence` (geofence.hpp): default +-1e4 m on every axis.
  Geofence geofence;
  // Tube clearance (file comment): the nmpc_prediction stage whose safe ellipsoid the
  // search prefers to fit, in [0, 100] (0: off; 10 = 0.5 s at the NMPC's 50 ms stages),
  // and the largest radius it asks for, m, in [0, 5]. `tube_stage`, `tube_max_radius`.
  // Off by default: in the turbulent forest it did not cut the NMPC's replan requests
  // enough to pay for the detours (docs/results.md, Table III notes).
  int tube_stage = 0;
  double tube_max_radius = 0.8;

  // Empty when valid, else "field = value: must be rule" (frontend.validate() included).
  std::string validate() const;
  // Reads the whole file (top-level keys above); does not call finish(). Throws
  // ConfigError naming the key.
  static FrontendComponentConfig load(const ConfigNode& root);
  static FrontendComponentConfig load_file(const std::string& path);  // load + finish
};

// Messages dropped or not used, per input.
struct FrontendCounters {
  uint64_t rejected_goals = 0;        // check_goal failed (non-finite, negative tolerance)
  uint64_t refused_goals = 0;         // outside the geofence (reported in planner_status)
  uint64_t rejected_odometry = 0;     // check_odometry failed (non-unit quaternion, ...)
  uint64_t unusable_odometry = 0;     // status INITIALIZING / INVALID
  uint64_t rejected_forces = 0;       // check_external_force failed (envelope, non-finite)
  uint64_t unusable_forces = 0;       // valid = false or status not OK / DEGRADED
  uint64_t gated_forces = 0;          // refused by the ForceGate (unconfirmed jump)
  uint64_t forces_without_nominal = 0;  // usable, but nominal_valid = false
  uint64_t rejected_maps = 0;         // parse failure (previous view kept)
  uint64_t rejected_nmpc_status = 0;  // non-finite tracking error
  uint64_t rejected_predictions = 0;  // < 2 stages, non-increasing times, non-finite
  uint64_t maps = 0;                  // maps in use so far
  uint64_t searches = 0;
  uint64_t failed_searches = 0;
  uint64_t paths = 0;                 // reference_path messages published (incl. HOLD paths)
  uint64_t map_hits = 0;              // new maps that blocked the path ahead
  uint64_t tube_searches = 0;         // searches at the tube clearance
  uint64_t tube_fallbacks = 0;        // ... that found no path, so the check radius was used
};

class FrontendComponent {
 public:
  // Throws std::invalid_argument when config.validate() fails.
  FrontendComponent(Bus& bus, const FrontendComponentConfig& config);
  FrontendComponent(Bus& bus, const FrontendConfig& config);

  PlannerState state() const { return fsm_.state(); }
  const PlannerStatusView& status() const { return fsm_.status(); }
  const FrontendCounters& counters() const { return counters_; }
  uint32_t published_path_id() const { return path_id_; }
  // The latest published path (empty before the first).
  const SampledPath& current_path() const { return path_; }
  const SearchSummary& last_search() const { return last_summary_; }
  const FrontendComponentConfig& config() const { return config_; }
  // m, the radius the search and the map check use on the current map (clearance.hpp).
  double check_radius() const { return astar_.options().inflation_radius; }
  // m, the tube clearance the next search prefers (0: none, or not above check_radius()).
  double tube_radius() const;

 private:
  void on_goal(const msg::Goal& m);
  void on_odometry(const msg::Odometry& m);
  void on_force(const msg::ExternalForce& m);
  void on_map(const msg::OccupancyMap& m);
  void on_nmpc_status(const msg::NmpcStatus& m);
  void on_prediction(const msg::NmpcPrediction& m);
  void on_tick();

  // Prediction at `now`, when the stored prediction covers it.
  bool predict(TimeNs now, VehicleState* state, Eigen::Vector3d* end) const;
  bool map_hits_path(TimeNs now);
  void run_search(const PlanRequest& request, TimeNs now);
  void publish_path(const SampledPath& path, TimeNs now);
  void publish_hold(TimeNs now, const VehicleState& from);
  void publish_status(const Transition& t, bool initial = false);
  void warn(const std::string& what);

  Bus& bus_;
  FrontendComponentConfig config_;
  KinodynamicAstar astar_;
  // At the tube clearance, with its checker of the current map (rebuilt on a new map or
  // radius; null when off).
  std::unique_ptr<KinodynamicAstar> tube_astar_;
  std::unique_ptr<CollisionChecker> tube_checker_;
  std::unique_ptr<FencedChecker> tube_fenced_;
  bool tube_checker_stale_ = true;
  ReplanStateMachine fsm_;
  Publisher<msg::ReferencePath> path_pub_;
  Publisher<msg::PlannerStatus> status_pub_;

  // Map: the view and the checker that points into it, replaced together.
  std::unique_ptr<mapping::OccupancyView> view_;
  std::unique_ptr<CollisionChecker> checker_;
  std::unique_ptr<FencedChecker> fenced_;  // checker_ inside the geofence
  AnalyticCollisionChecker empty_world_;  // require_map = false and no map yet
  FencedChecker fenced_empty_world_{empty_world_, config_.geofence};
  double map_check_spacing_ = 0.0;         // m, between map-check points (clearance.hpp)
  bool map_unchecked_ = false;            // a map arrived since the last path check
  TimeNs last_map_check_ = 0;
  bool map_checked_before_ = false;

  // Newest inputs.
  std::optional<GoalInput> pending_goal_;
  bool have_odometry_ = false;
  TimeNs odometry_received_ = 0;
  VehicleState odometry_;
  double odometry_yaw_ = 0.0;
  bool force_pending_ = false;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
  bool nominal_pending_ = false;
  Eigen::Vector3d nominal_force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d residual_bound_ = Eigen::Vector3d::Zero();
  std::optional<std::string> force_refusal_;  // an implausible estimate since the last tick
  msgs::ForceGate force_gate_;
  bool nmpc_replan_request_ = false;
  uint32_t nmpc_failures_ = 0;
  std::string nmpc_reason_;
  std::optional<msg::NmpcPrediction> prediction_;

  // Outputs.
  SearchResult result_;  // scratch of the last search
  SearchSummary last_summary_;
  SampledPath path_;     // latest published (planned or HOLD) path
  uint32_t path_id_ = 0;
  uint32_t path_seq_ = 0, status_seq_ = 0;
  FrontendCounters counters_;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::frontend
