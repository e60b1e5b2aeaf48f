#include "gust/frontend/replan_state_machine.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "gust/core/config.hpp"

namespace gust::frontend {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

const char* axis_name(int a) { return a == 0 ? "x" : (a == 1 ? "y" : "z"); }

// Largest per-axis |a - b| and its axis.
double max_axis_diff(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int* axis) {
  const Eigen::Vector3d d = (a - b).cwiseAbs();
  return d.maxCoeff(axis);
}

struct Issue {
  std::string key, message;
};

std::optional<Issue> first_issue(const ReplanOptions& o) {
  auto bad = [](const std::string& key, double v, const std::string& rule) {
    return Issue{key, num(v) + ": must be " + rule};
  };
  auto fin = [](double v) { return std::isfinite(v); };
  if (!(fin(o.force_dead_band) && o.force_dead_band >= 0))
    return bad("force_dead_band", o.force_dead_band, ">= 0 m/s^2");
  if (!(fin(o.force_dead_band_hysteresis) && o.force_dead_band_hysteresis >= 0 &&
        o.force_dead_band_hysteresis <= o.force_dead_band))
    return bad("force_dead_band_hysteresis", o.force_dead_band_hysteresis,
               "in [0, force_dead_band (" + num(o.force_dead_band) + ")] m/s^2");
  if (!(fin(o.force_replan_threshold) && o.force_replan_threshold > 0))
    return bad("force_replan_threshold", o.force_replan_threshold, "> 0 m/s^2");
  if (!(fin(o.force_jump_stop) && o.force_jump_stop > o.force_replan_threshold))
    return bad("force_jump_stop", o.force_jump_stop,
               "> force_replan_threshold (" + num(o.force_replan_threshold) + ") m/s^2");
  if (!(fin(o.tracking_replan_distance) && o.tracking_replan_distance > 0))
    return bad("tracking_replan_distance", o.tracking_replan_distance, "> 0 m");
  if (!(fin(o.odometry_stop_distance) && o.odometry_stop_distance > 0))
    return bad("odometry_stop_distance", o.odometry_stop_distance, "> 0 m");
  if (!(fin(o.consumed_fraction) && o.consumed_fraction > 0 && o.consumed_fraction <= 1))
    return bad("consumed_fraction", o.consumed_fraction, "in (0, 1]");
  if (!(fin(o.consumed_end_goal_distance) && o.consumed_end_goal_distance > 0))
    return bad("consumed_end_goal_distance", o.consumed_end_goal_distance, "> 0 m");
  if (o.max_nmpc_failures < 0) return bad("max_nmpc_failures", o.max_nmpc_failures, ">= 0");
  if (!(fin(o.goal_tolerance) && o.goal_tolerance > 0))
    return bad("goal_tolerance", o.goal_tolerance, "> 0 m");
  if (o.max_plan_failures < 1) return bad("max_plan_failures", o.max_plan_failures, ">= 1");
  if (!(fin(o.hold_retry_s) && o.hold_retry_s > 0))
    return bad("hold_retry_s", o.hold_retry_s, "> 0 s");
  if (!(fin(o.min_replan_interval_s) && o.min_replan_interval_s >= 0))
    return bad("min_replan_interval_s", o.min_replan_interval_s, ">= 0 s");
  if (!(fin(o.min_force_replan_interval_s) && o.min_force_replan_interval_s >= 0))
    return bad("min_force_replan_interval_s", o.min_force_replan_interval_s, ">= 0 s");
  if (!(fin(o.stall_replan_s) && o.stall_replan_s > 0))
    return bad("stall_replan_s", o.stall_replan_s, "> 0 s");
  if (o.map_check_stride < 1) return bad("map_check_stride", o.map_check_stride, ">= 1");
  if (!(fin(o.map_check_rate_hz) && o.map_check_rate_hz > 0))
    return bad("map_check_rate_hz", o.map_check_rate_hz, "> 0 Hz");
  return std::nullopt;
}

bool finite_state(const VehicleState& s) {
  return s.p.allFinite() && s.v.allFinite() && s.a.allFinite();
}

}  // namespace

std::string ReplanOptions::validate() const {
  const auto bad = first_issue(*this);
  return bad ? bad->key + " = " + bad->message : std::string();
}

ReplanOptions ReplanOptions::load(const ConfigNode& node) {
  ReplanOptions o;
  o.force_dead_band = node.get<double>("force_dead_band", o.force_dead_band);
  o.force_dead_band_hysteresis =
      node.get<double>("force_dead_band_hysteresis", o.force_dead_band_hysteresis);
  o.force_replan_threshold = node.get<double>("force_replan_threshold", o.force_replan_threshold);
  o.force_jump_stop = node.get<double>("force_jump_stop", o.force_jump_stop);
  o.tracking_replan_distance =
      node.get<double>("tracking_replan_distance", o.tracking_replan_distance);
  o.odometry_stop_distance = node.get<double>("odometry_stop_distance", o.odometry_stop_distance);
  o.consumed_fraction = node.get<double>("consumed_fraction", o.consumed_fraction);
  o.consumed_end_goal_distance =
      node.get<double>("consumed_end_goal_distance", o.consumed_end_goal_distance);
  o.max_nmpc_failures = node.get<int>("max_nmpc_failures", o.max_nmpc_failures);
  o.goal_tolerance = node.get<double>("goal_tolerance", o.goal_tolerance);
  o.max_plan_failures = node.get<int>("max_plan_failures", o.max_plan_failures);
  o.hold_retry_s = node.get<double>("hold_retry_s", o.hold_retry_s);
  o.min_replan_interval_s = node.get<double>("min_replan_interval_s", o.min_replan_interval_s);
  o.min_force_replan_interval_s =
      node.get<double>("min_force_replan_interval_s", o.min_force_replan_interval_s);
  o.stall_replan_s = node.get<double>("stall_replan_s", o.stall_replan_s);
  o.map_check_stride = node.get<int>("map_check_stride", o.map_check_stride);
  o.map_check_rate_hz = node.get<double>("map_check_rate_hz", o.map_check_rate_hz);
  if (const auto bad = first_issue(o)) node.fail(bad->key, bad->message);
  return o;
}

const char* to_string(PlannerState s) {
  switch (s) {
    case PlannerState::kWaitGoal: return "WAIT_GOAL";
    case PlannerState::kPlan: return "PLAN";
    case PlannerState::kExecute: return "EXECUTE";
    case PlannerState::kReplan: return "REPLAN";
    case PlannerState::kHold: return "HOLD";
    case PlannerState::kDone: return "DONE";
  }
  return "unknown";
}

const char* to_string(TransitionReason r) {
  switch (r) {
    case TransitionReason::kNewGoal: return "new_goal";
    case TransitionReason::kPathFound: return "path_found";
    case TransitionReason::kPlanFailedTooOften: return "plan_failed_too_often";
    case TransitionReason::kUnsafeReplanFailed: return "unsafe_replan_failed";
    case TransitionReason::kForceChanged: return "force_changed";
    case TransitionReason::kForceJump: return "force_jump";
    case TransitionReason::kPathHitByMap: return "path_hit_by_map";
    case TransitionReason::kNmpcReplanRequest: return "nmpc_replan_request";
    case TransitionReason::kNmpcFailures: return "nmpc_failures";
    case TransitionReason::kTrackingError: return "tracking_error";
    case TransitionReason::kOdometryDiverged: return "odometry_diverged";
    case TransitionReason::kPathConsumed: return "path_consumed";
    case TransitionReason::kGoalReached: return "goal_reached";
    case TransitionReason::kHoldRetry: return "hold_retry";
    case TransitionReason::kForceImplausible: return "force_implausible";
    case TransitionReason::kStalled: return "stalled";
    case TransitionReason::kGoalRefused: return "goal_refused";
  }
  return "unknown";
}

ReplanStateMachine::ReplanStateMachine(const ReplanOptions& options)
    : options_(options), dead_band_(options.force_dead_band, options.force_dead_band_hysteresis) {
  if (const std::string bad = options_.validate(); !bad.empty())
    throw std::invalid_argument("ReplanOptions: " + bad);
}

Transition ReplanStateMachine::go(PlannerState to, TransitionReason reason, std::string message,
                                  TimeNs now) {
  Transition t{now, state_, to, reason, std::move(message)};
  status_.previous = state_;
  status_.state = to;
  status_.reason = std::string(to_string(reason)) + ": " + t.message;
  if (to == PlannerState::kPlan || to == PlannerState::kReplan) {
    // A fresh episode of searching: retry budget restored, no stale request.
    if (state_ != PlannerState::kPlan && state_ != PlannerState::kReplan) plan_failures_ = 0;
    awaiting_report_ = false;
  }
  if (to == PlannerState::kReplan) {
    last_replan_at_ = now;
    replanned_before_ = true;
  }
  state_ = to;
  entered_at_ = now;
  return t;
}

bool ReplanStateMachine::goal_reached(const PlannerInputs& in, double* distance) const {
  if (!goal_) return false;
  const Eigen::Vector3d p = in.prediction_valid && in.prediction_end.allFinite()
                                ? in.prediction_end
                                : in.odometry.p;
  if (!p.allFinite()) return false;
  const double tol = goal_->tolerance > 0 ? goal_->tolerance : options_.goal_tolerance;
  *distance = (p - goal_->position).norm();
  // The current path must end at the goal too: the prediction of a partial path that
  // stops short can pass within the tolerance, and after DONE nothing replans.
  if (has_path_ && (path_end_ - goal_->position).norm() > tol) return false;
  return *distance <= tol;
}

PlanRequest ReplanStateMachine::make_request(const PlannerInputs& in) const {
  PlanRequest r;
  r.replan = state_ == PlannerState::kReplan;
  const bool use_prediction = r.replan && in.prediction_valid && finite_state(in.prediction_now);
  r.source = use_prediction ? StartSource::kPrediction : StartSource::kOdometry;
  SearchProblem& p = r.problem;
  if (use_prediction) {
    p.start_p = in.prediction_now.p;
    p.start_v = in.prediction_now.v;
    p.start_a = in.prediction_now.a;
  } else {
    p.start_p = in.odometry.p;
    p.start_v = in.odometry.v;
    p.start_a = accepted_force_;  // holding: zero input, the force acting
  }
  p.goal_p = goal_ ? goal_->position : p.start_p;
  p.nominal_force = accepted_force_;
  p.start_time = in.now;
  return r;
}

std::optional<Transition> ReplanStateMachine::check_execute(const PlannerInputs& in) {
  const TimeNs now = in.now;
  // Urgent triggers first: the path or the controller is no longer trustworthy.
  if (in.path_hit_by_map) {
    unsafe_trigger_ = true;
    return go(PlannerState::kReplan, TransitionReason::kPathHitByMap,
              "the newest map blocks the path ahead", now);
  }
  if (static_cast<int>(in.nmpc_consecutive_failures) > options_.max_nmpc_failures) {
    unsafe_trigger_ = true;
    return go(PlannerState::kReplan, TransitionReason::kNmpcFailures,
              std::to_string(in.nmpc_consecutive_failures) + " consecutive NMPC failures (> " +
                  std::to_string(options_.max_nmpc_failures) + ")" +
                  (in.nmpc_reason.empty() ? "" : ": " + in.nmpc_reason),
              now);
  }
  // Soft triggers, at most one replan per min_replan_interval_s.
  if (replanned_before_ && to_sec(now - last_replan_at_) < options_.min_replan_interval_s)
    return std::nullopt;
  unsafe_trigger_ = false;
  // Force: beyond the residual bound on some axis (inside it the NMPC's reachable set
  // covers the change), at most once per min_force_replan_interval_s.
  const bool force_interval_ok =
      !force_replanned_before_ ||
      to_sec(now - last_force_replan_at_) >= options_.min_force_replan_interval_s;
  if (force_interval_ok) {
    int axis = -1;
    double excess = 0.0, change = 0.0, bound = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = std::abs(accepted_force_[a] - path_force_[a]);
      const double b = std::max(options_.force_replan_threshold, residual_bound_[a]);
      if (d > b && d - b > excess) {
        excess = d - b;
        axis = a;
        change = d;
        bound = b;
      }
    }
    if (axis >= 0) {
      last_force_replan_at_ = now;
      force_replanned_before_ = true;
      return go(PlannerState::kReplan, TransitionReason::kForceChanged,
                "force changed by " + num(change) + " m/s^2 on " + axis_name(axis) + " (> " +
                    num(bound) + ", max of force_replan_threshold " +
                    num(options_.force_replan_threshold) + " and the residual bound " +
                    num(residual_bound_[axis]) + ")",
                now);
    }
  }
  if (in.nmpc_replan_request)
    return go(PlannerState::kReplan, TransitionReason::kNmpcReplanRequest,
              "NMPC asked for a replan" + (in.nmpc_reason.empty() ? "" : ": " + in.nmpc_reason),
              now);
  if (std::isfinite(in.tracking_error) && in.tracking_error > options_.tracking_replan_distance)
    return go(PlannerState::kReplan, TransitionReason::kTrackingError,
              "reference " + num(in.tracking_error) + " m from the prediction (> " +
                  num(options_.tracking_replan_distance) + ")",
              now);
  if (has_path_ && goal_) {
    const double flown = to_sec(now - path_start_);
    const double end_gap = (path_end_ - goal_->position).norm();
    // A path that does not end at the goal (within its tolerance) is always replaced once
    // consumed: with the released 0.7 m alone, a partial path ending 0.5 m short would
    // never be replaced, and DONE needs the path to end at the goal.
    const double tol = goal_->tolerance > 0 ? goal_->tolerance : options_.goal_tolerance;
    if (flown > options_.consumed_fraction * path_duration_ &&
        end_gap > std::min(options_.consumed_end_goal_distance, tol))
      return go(PlannerState::kReplan, TransitionReason::kPathConsumed,
                num(flown) + " s of a " + num(path_duration_) + " s path flown, its end " +
                    num(end_gap) + " m from the goal",
                now);
  }
  // Stalled: a goal-reaching path flown out (or its end near) and the goal still not reached.
  if (has_path_ && goal_) {
    const Eigen::Vector3d here =
        in.prediction_valid && in.prediction_now.p.allFinite() ? in.prediction_now.p : in.odometry.p;
    const bool ended = to_sec(now - path_start_) >= path_duration_;
    const double tol = goal_->tolerance > 0 ? goal_->tolerance : options_.goal_tolerance;
    const bool to_goal = (path_end_ - goal_->position).norm() <= tol;
    if (to_goal && ended) {
      if (!stalling_) {
        stalling_ = true;
        stall_since_ = now;
      } else if (to_sec(now - stall_since_) >= options_.stall_replan_s) {
        const double left = here.allFinite() ? (here - goal_->position).norm() : -1.0;
        const double stalled = to_sec(now - stall_since_);
        stalling_ = false;
        return go(PlannerState::kReplan, TransitionReason::kStalled,
                  "goal " + std::to_string(goal_->id) + " not reached " + num(stalled) +
                      " s after the path ended: vehicle " +
                      num(left) + " m from it (tolerance " + num(tol) + ")",
                  now);
      }
    } else {
      stalling_ = false;
    }
  }
  return std::nullopt;
}

StepOutput ReplanStateMachine::step(const PlannerInputs& in) {
  StepOutput out;
  const TimeNs now = in.now;

  // Force: jump check against the previous estimate, then the dead band.
  bool force_jump = false;
  int jump_axis = 0;
  double jump = 0.0;
  if (in.force_valid && in.force.allFinite()) {
    if (last_raw_force_) {
      jump = max_axis_diff(in.force, *last_raw_force_, &jump_axis);
      force_jump = jump > options_.force_jump_stop;
    }
    last_raw_force_ = in.force;
  }
  // The nominal (not the raw estimate) is what plans use.
  if (in.nominal_valid && in.nominal_force.allFinite() && in.residual_bound.allFinite() &&
      (in.residual_bound.array() >= 0).all()) {
    accepted_force_ = dead_band_.apply(in.nominal_force);
    residual_bound_ = in.residual_bound;
    status_.accepted_force = accepted_force_;
  }

  std::optional<Transition> t;
  const bool active = state_ == PlannerState::kPlan || state_ == PlannerState::kExecute ||
                      state_ == PlannerState::kReplan;
  if (in.new_goal && in.new_goal->position.allFinite()) {
    goal_ = in.new_goal;
    status_.goal_id = goal_->id;
    status_.replans = 0;
    // A moving vehicle replans from its prediction; a resting one plans from odometry.
    const bool moving = state_ == PlannerState::kExecute || state_ == PlannerState::kReplan;
    unsafe_trigger_ = false;
    t = go(moving ? PlannerState::kReplan : PlannerState::kPlan, TransitionReason::kNewGoal,
           "goal " + std::to_string(goal_->id) + " at (" + num(goal_->position.x()) + ", " +
               num(goal_->position.y()) + ", " + num(goal_->position.z()) + ")",
           now);
    plan_failures_ = 0;  // a new goal gets the full retry budget
  } else if (state_ == PlannerState::kHold && in.force_refused) {
    entered_at_ = now;  // stay stopped: the hold retry waits for plausible estimates
  } else if (active && in.force_refused) {
    // Implausible estimate: the force model is not trustworthy. Stop.
    t = go(PlannerState::kHold, TransitionReason::kForceImplausible,
           "external_force refused: " + in.force_refusal, now);
  } else if (active && force_jump) {
    t = go(PlannerState::kHold, TransitionReason::kForceJump,
           "force estimate jumped by " + num(jump) + " m/s^2 on " + axis_name(jump_axis) + " (> " +
               num(options_.force_jump_stop) + ")",
           now);
  } else if ((state_ == PlannerState::kExecute || state_ == PlannerState::kReplan) &&
             in.prediction_valid && in.prediction_now.p.allFinite() && in.odometry.p.allFinite() &&
             (in.odometry.p - in.prediction_now.p).norm() > options_.odometry_stop_distance) {
    t = go(PlannerState::kHold, TransitionReason::kOdometryDiverged,
           "odometry " + num((in.odometry.p - in.prediction_now.p).norm()) +
               " m from the prediction (> " + num(options_.odometry_stop_distance) + ")",
           now);
  } else {
    double d = 0.0;
    switch (state_) {
      case PlannerState::kExecute:
        if (goal_reached(in, &d))
          t = go(PlannerState::kDone, TransitionReason::kGoalReached,
                 "predicted end " + num(d) + " m from goal " + std::to_string(goal_->id), now);
        else
          t = check_execute(in);
        break;
      case PlannerState::kReplan:
        if (goal_reached(in, &d))
          t = go(PlannerState::kDone, TransitionReason::kGoalReached,
                 "predicted end " + num(d) + " m from goal " + std::to_string(goal_->id), now);
        break;
      case PlannerState::kHold:
        if (goal_ && to_sec(now - entered_at_) >= options_.hold_retry_s)
          t = go(PlannerState::kPlan, TransitionReason::kHoldRetry,
                 "planning again after " + num(to_sec(now - entered_at_)) + " s in HOLD", now);
        break;
      default:
        break;
    }
  }
  out.transition = std::move(t);

  if ((state_ == PlannerState::kPlan || state_ == PlannerState::kReplan) && goal_ &&
      !awaiting_report_) {
    out.plan = make_request(in);
    awaiting_report_ = true;
  }
  out.state = state_;
  out.hold = state_ == PlannerState::kHold;
  return out;
}

StepOutput ReplanStateMachine::report(TimeNs now, const SearchSummary& summary,
                                      const SearchResult& result) {
  StepOutput out;
  if (awaiting_report_ && (state_ == PlannerState::kPlan || state_ == PlannerState::kReplan)) {
    awaiting_report_ = false;
    status_.search_ms = static_cast<double>(summary.search_time_us) * 1e-3;
    if (summary.usable && !result.empty()) {
      const bool was_replan = state_ == PlannerState::kReplan;
      has_path_ = true;
      path_start_ = result.start_time;
      path_duration_ = result.duration();
      path_end_ = result.sample(path_duration_).p;
      path_force_ = result.nominal_force;
      stalling_ = false;
      plan_failures_ = 0;
      ++status_.path_id;
      if (was_replan) ++status_.replans;
      out.transition = go(PlannerState::kExecute, TransitionReason::kPathFound,
                          std::string(summary.partial ? "partial path" : "path") + " of " +
                              num(path_duration_) + " s (" + summary.message + ")",
                          now);
    } else {
      ++plan_failures_;
      const std::string why = std::string(to_string(summary.status)) + ": " + summary.message;
      if (state_ == PlannerState::kReplan && unsafe_trigger_)
        out.transition = go(PlannerState::kHold, TransitionReason::kUnsafeReplanFailed,
                            "current path unsafe and the replan failed (" + why + ")", now);
      else if (plan_failures_ >= options_.max_plan_failures)
        out.transition = go(PlannerState::kHold, TransitionReason::kPlanFailedTooOften,
                            std::to_string(plan_failures_) + " searches failed in a row, last " +
                                why,
                            now);
    }
  }
  out.state = state_;
  out.hold = state_ == PlannerState::kHold;
  return out;
}

StepOutput ReplanStateMachine::refuse_goal(TimeNs now, uint32_t goal_id, const std::string& why) {
  StepOutput out;
  const bool idle = state_ == PlannerState::kWaitGoal || state_ == PlannerState::kDone;
  goal_.reset();
  has_path_ = false;
  stalling_ = false;
  awaiting_report_ = false;
  unsafe_trigger_ = false;
  status_.goal_id = goal_id;
  out.transition = go(idle ? PlannerState::kWaitGoal : PlannerState::kHold,
                      TransitionReason::kGoalRefused,
                      "goal " + std::to_string(goal_id) + " refused: " + why, now);
  out.state = state_;
  out.hold = state_ == PlannerState::kHold;
  return out;
}

int first_blocked_sample(const SampledPath& path, const CollisionChecker& checker, double radius,
                         TimeNs from, int stride) {
  if (stride < 1) stride = 1;
  size_t k = 0;
  while (k < path.points.size() && path.points[k].stamp < from) ++k;
  for (; k < path.points.size(); k += static_cast<size_t>(stride))
    if (!checker.is_free(path.points[k].p, radius)) return static_cast<int>(k);
  return -1;
}

}  // namespace gust::frontend
