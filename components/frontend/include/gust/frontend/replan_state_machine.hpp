// Event-triggered replanning (REFERENCE.md §Replanning) as a plain algorithm: no bus, no
// clock, no search inside. The frontend component feeds it one PlannerInputs per tick
// (from `goal`, `external_force`, `occupancy_map`, `nmpc_status`, `nmpc_prediction`,
// `odometry`), runs the search it asks for, and reports the outcome back.
//
//   WAIT_GOAL --goal--> PLAN --path--> EXECUTE --trigger--> REPLAN --path--> EXECUTE
//   EXECUTE / REPLAN --goal reached--> DONE;  any active state --stop condition--> HOLD
//   HOLD --hold_retry_s / new goal--> PLAN;  DONE --new goal--> PLAN
//   refuse_goal(): WAIT_GOAL / DONE --> WAIT_GOAL; PLAN / EXECUTE / REPLAN / HOLD --> HOLD
//     without a goal (the vehicle brakes and waits for the next goal; nothing retries)
//
// Protocol, once per tick:
//   StepOutput out = fsm.step(inputs);
//   if (out.transition) publish planner_status (fsm.status());
//   if (out.plan) {                       // PLAN or REPLAN wants a search now
//     summary = astar.search(problem_from(*out.plan), checker, &result);
//     StepOutput r = fsm.report(inputs.now, summary, result);
//     if (summary.usable) publish reference_path;     // r.transition: -> EXECUTE
//     if (r.transition) publish planner_status;       // or -> HOLD after too many failures
//   }
//   if (out.hold / fsm.state() == kHold) command a hold at the current position.
// A request is issued once per tick while in PLAN / REPLAN until a search succeeds, so a
// failed search is retried on the next tick (at most max_plan_failures in a row).
//
// Triggers (EXECUTE -> REPLAN), each with a reason in the transition:
//  - new goal; the newest map hits the path ahead (`path_hit_by_map`, see
//    first_blocked_sample()); more than max_nmpc_failures consecutive NMPC failures:
//    immediate.
//  - the accepted force moved, on some axis i, by more than
//    max(force_replan_threshold, residual_bound_i) from the force the current path assumed
//    (a change inside the published residual bound is covered by the NMPC's reachable set),
//    at most one such replan per min_force_replan_interval_s; NMPC replan_request; tracking error above
//    tracking_replan_distance; more than consumed_fraction of a path consumed while its end
//    is farther than consumed_end_goal_distance from the goal (partial paths); stalled: the
//    current path reaches the goal, its end time has passed and the goal is still not
//    reached stall_replan_s later (kStalled; Table II's timeouts): at most one per
//    min_replan_interval_s.
// Stop conditions (-> HOLD): a force estimate jumping by more than force_jump_stop on an
// axis from the previous one (the raw estimate, not the nominal); an implausible estimate
// (PlannerInputs::force_refused: outside the physical envelope, the component's
// gust::msgs::check_external_force; in HOLD it restarts the hold_retry_s wait); odometry farther than odometry_stop_distance from the NMPC
// prediction; max_plan_failures consecutive failed searches; a failed replan after the
// path was hit by the map or the NMPC failed (the old path is not safe to keep).
//
// Accepted force: the estimator's NOMINAL force (ExternalForce.nominal_force, a robust
// median), when nominal_valid, passed through a per-axis dead band with hysteresis (an axis
// turns on at |F_i| >= force_dead_band and off below force_dead_band -
// force_dead_band_hysteresis) so estimator noise around zero or around the band edge does
// not trigger replans. Estimates without nominal_valid leave it unchanged. Searches use the
// accepted force as the nominal force.
//
// Start state of a search: PLAN starts from odometry (the vehicle holds or hovers; input
// zero, so start_a = the accepted force); REPLAN starts from the NMPC's predicted state at
// `now` (position, velocity, total acceleration), falling back to odometry when no
// prediction is valid (the request says which).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "gust/core/dead_band.hpp"
#include "gust/core/time.hpp"
#include "gust/frontend/collision_checker.hpp"
#include "gust/frontend/kinodynamic_astar.hpp"
#include "gust/frontend/search_result.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::frontend {

// Thresholds of the state machine; defaults are the released values (REFERENCE.md).
// Loaded from the frontend YAML (node `replan`) by ReplanOptions::load.
struct ReplanOptions {
  double force_dead_band = 0.5;         // m/s^2 per axis; key `force_dead_band`, >= 0
  // m/s^2; an axis once past the band drops back to 0 only below force_dead_band minus
  // this (gust/core/dead_band.hpp); key `force_dead_band_hysteresis`, in [0, force_dead_band]
  double force_dead_band_hysteresis = 0.25;
  double force_replan_threshold = 0.5;  // m/s^2 per axis; key `force_replan_threshold`, > 0
  double force_jump_stop = 10.0;        // m/s^2 per axis; key `force_jump_stop`, > threshold
  double tracking_replan_distance = 1.0;  // m; key `tracking_replan_distance`, > 0
  double odometry_stop_distance = 2.0;    // m; key `odometry_stop_distance`, > 0
  double consumed_fraction = 0.5;         // of the path duration; key `consumed_fraction`, (0, 1]
  double consumed_end_goal_distance = 0.7;  // m; key `consumed_end_goal_distance`, > 0
  int max_nmpc_failures = 2;       // replan when consecutive failures exceed it; >= 0
  double goal_tolerance = 0.15;    // m, used when the goal's own tolerance is 0; > 0
  int max_plan_failures = 3;       // consecutive failed searches before HOLD; >= 1
  double hold_retry_s = 1.0;       // s in HOLD before planning again; > 0
  double min_replan_interval_s = 0.2;  // s between soft-triggered replans; >= 0
  // s between force-triggered replans (kForceChanged), on top of min_replan_interval_s:
  // unsteady wind moves the nominal often, each replan costs a search and a new corridor.
  // Key `min_force_replan_interval_s`, >= 0.
  double min_force_replan_interval_s = 2.0;
  // s the goal may stay unreached after the current (goal-reaching) path ended before a
  // replan (kStalled). Key `stall_replan_s`, > 0.
  double stall_replan_s = 2.0;
  // The component checks the path against each new map (at most map_check_rate_hz) on
  // every map_check_stride-th sample ahead of now and the chords between them at
  // max_check_spacing() (clearance.hpp). Only 1 (the default) checks the polyline the
  // corridor sees; a larger stride checks chords that cut the path's curves (faster, but
  // the corridor may then refuse a path the check passed).
  int map_check_stride = 1;         // key `map_check_stride`, >= 1
  double map_check_rate_hz = 20.0;  // key `map_check_rate_hz`, > 0

  // Empty when valid, else "field = value: must be rule".
  std::string validate() const;
  // Keys above, all optional; throws gust::ConfigError naming file, key, value and rule.
  static ReplanOptions load(const ConfigNode& node);
};

enum class PlannerState : uint8_t { kWaitGoal, kPlan, kExecute, kReplan, kHold, kDone };
const char* to_string(PlannerState s);

enum class TransitionReason : uint8_t {
  kNewGoal,            // a goal arrived
  kPathFound,          // the search returned a usable path
  kPlanFailedTooOften, // max_plan_failures consecutive failed searches
  kUnsafeReplanFailed, // replan after a map hit / NMPC failure found no path
  kForceChanged,       // accepted force moved beyond force_replan_threshold
  kForceJump,          // estimate jumped beyond force_jump_stop
  kPathHitByMap,       // the newest map blocks the path ahead
  kNmpcReplanRequest,  // nmpc_status.replan_request
  kNmpcFailures,       // more than max_nmpc_failures consecutive NMPC failures
  kTrackingError,      // reference vs prediction beyond tracking_replan_distance
  kOdometryDiverged,   // odometry vs prediction beyond odometry_stop_distance
  kPathConsumed,       // partial path mostly flown, its end still far from the goal
  kGoalReached,        // predicted end within the goal tolerance
  kHoldRetry,          // hold_retry_s elapsed in HOLD
  kForceImplausible,   // an external_force estimate outside the physical envelope
  kStalled,            // the path ended, the goal not reached for stall_replan_s
  kGoalRefused,        // refuse_goal(): outside the geofence, or otherwise unusable
};
const char* to_string(TransitionReason r);

struct GoalInput {
  uint32_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world
  double tolerance = 0.0;  // m; 0: ReplanOptions::goal_tolerance
};

struct VehicleState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s, world
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m/s^2, world, total (input + force), no gravity
};

// Everything the state machine looks at in one tick. Plain data: the component fills it
// from the newest messages.
struct PlannerInputs {
  TimeNs now = 0;  // ns, bus time of this tick
  std::optional<GoalInput> new_goal;  // set on the tick a goal arrives

  bool force_valid = false;  // a new valid external_force estimate this tick
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // m/s^2, world, mass-normalised (raw)
  // The estimate's statistics (ExternalForce.nominal_force / residual_bound), used only when
  // nominal_valid: the accepted force follows the nominal, a change inside residual_bound
  // does not replan.
  bool nominal_valid = false;
  Eigen::Vector3d nominal_force = Eigen::Vector3d::Zero();   // m/s^2, world
  Eigen::Vector3d residual_bound = Eigen::Vector3d::Zero();  // m/s^2, world, per axis, >= 0
  // An estimate this tick was refused as implausible (never planned with); the reason is
  // quoted in the transition (HOLD from an active state).
  bool force_refused = false;
  std::string force_refusal;

  bool path_hit_by_map = false;  // the newest map blocks the current path ahead of now

  bool nmpc_replan_request = false;    // nmpc_status.replan_request
  uint32_t nmpc_consecutive_failures = 0;
  std::string nmpc_reason;             // nmpc_status.reason, quoted in the transition

  bool prediction_valid = false;  // nmpc_prediction covers `now`
  VehicleState prediction_now;    // the NMPC's predicted state at now
  Eigen::Vector3d prediction_end = Eigen::Vector3d::Zero();  // m, last predicted stage
  VehicleState odometry;          // latest odometry (its a may be zero)
  // m, |reference(now) - prediction(now)|; NaN when unknown (no trigger).
  double tracking_error = std::numeric_limits<double>::quiet_NaN();
};

enum class StartSource : uint8_t { kOdometry, kPrediction };

// Run a search for this, then report() the outcome.
struct PlanRequest {
  bool replan = false;   // from REPLAN (true) or PLAN
  StartSource source = StartSource::kOdometry;
  SearchProblem problem;  // start, goal, nominal force (the accepted force), start_time = now
};

struct Transition {
  TimeNs time = 0;
  PlannerState from = PlannerState::kWaitGoal;
  PlannerState to = PlannerState::kWaitGoal;
  TransitionReason reason = TransitionReason::kNewGoal;
  std::string message;  // one line with the numbers ("force changed by 0.7 m/s^2 on y")
};

struct StepOutput {
  PlannerState state = PlannerState::kWaitGoal;  // after this call
  std::optional<Transition> transition;          // when the state (or goal) changed
  std::optional<PlanRequest> plan;                // PLAN / REPLAN: search now
  bool hold = false;                              // state is HOLD: stop where you are
};

// The fields of `planner_status`.
struct PlannerStatusView {
  PlannerState state = PlannerState::kWaitGoal;
  PlannerState previous = PlannerState::kWaitGoal;
  std::string reason;        // message of the last transition
  uint32_t goal_id = 0;
  uint32_t path_id = 0;      // paths accepted so far (the latest published path)
  uint32_t replans = 0;      // successful replans since the goal was set
  double search_ms = 0.0;    // last search
  Eigen::Vector3d accepted_force = Eigen::Vector3d::Zero();  // m/s^2
};

class ReplanStateMachine {
 public:
  // Throws std::invalid_argument with ReplanOptions::validate()'s message when invalid.
  explicit ReplanStateMachine(const ReplanOptions& options);

  // One tick. Never throws; non-finite inputs are ignored field by field (a NaN force is
  // not accepted, a NaN tracking error does not trigger).
  StepOutput step(const PlannerInputs& in);
  // Outcome of the search asked for by the last step's PlanRequest. Ignored (no
  // transition) when no request is outstanding.
  StepOutput report(TimeNs now, const SearchSummary& summary, const SearchResult& result);
  // A goal the component refuses (e.g. outside the geofence): the status names its id and
  // `why`. Idle (WAIT_GOAL / DONE): WAIT_GOAL. Otherwise HOLD with no goal: the current
  // mission ends (the component publishes the braking path), nothing retries until a new
  // goal. Never throws.
  StepOutput refuse_goal(TimeNs now, uint32_t goal_id, const std::string& why);

  PlannerState state() const { return state_; }
  const PlannerStatusView& status() const { return status_; }
  const Eigen::Vector3d& accepted_force() const { return accepted_force_; }
  const std::optional<GoalInput>& goal() const { return goal_; }
  const ReplanOptions& options() const { return options_; }

 private:
  Transition go(PlannerState to, TransitionReason reason, std::string message, TimeNs now);
  std::optional<Transition> check_execute(const PlannerInputs& in);
  bool goal_reached(const PlannerInputs& in, double* distance) const;
  PlanRequest make_request(const PlannerInputs& in) const;

  ReplanOptions options_;
  PlannerState state_ = PlannerState::kWaitGoal;
  PlannerStatusView status_;
  std::optional<GoalInput> goal_;
  ForceDeadBand dead_band_;
  Eigen::Vector3d accepted_force_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> last_raw_force_;
  bool awaiting_report_ = false;
  bool unsafe_trigger_ = false;  // the current REPLAN was triggered by map hit / NMPC failure
  int plan_failures_ = 0;
  TimeNs entered_at_ = 0;         // time of the last transition
  TimeNs last_replan_at_ = 0;
  bool replanned_before_ = false;
  TimeNs last_force_replan_at_ = 0;
  bool force_replanned_before_ = false;
  Eigen::Vector3d residual_bound_ = Eigen::Vector3d::Zero();  // latest valid one
  bool stalling_ = false;       // the stall condition holds since stall_since_
  TimeNs stall_since_ = 0;
  // Current path.
  bool has_path_ = false;
  TimeNs path_start_ = 0;
  double path_duration_ = 0.0;
  Eigen::Vector3d path_end_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d path_force_ = Eigen::Vector3d::Zero();
};

// Index of the first of every `stride`-th sample at or after `from` (ns) that is not free
// at `radius`, or -1 when all are free. For the component's map check of the published
// path (stride = map_check_stride).
int first_blocked_sample(const SampledPath& path, const CollisionChecker& checker, double radius,
                         TimeNs from, int stride);

}  // namespace gust::frontend
