#include <gtest/gtest.h>

#include <fstream>

#include "gust/core/config.hpp"
#include "gust/frontend/frontend_config.hpp"
#include "gust/frontend/replan_state_machine.hpp"

namespace gust::frontend {
namespace {

using S = PlannerState;
using R = TransitionReason;

constexpr TimeNs kTick = 50 * kNsPerMs;

// Drives the machine tick by tick with a scripted world; searches are faked by the test.
class Fsm : public ::testing::Test {
 protected:
  ReplanStateMachine fsm{ReplanOptions{}};
  PlannerInputs in;
  StepOutput last;

  StepOutput tick() {
    in.now += kTick;
    last = fsm.step(in);
    in.new_goal.reset();
    in.force_valid = false;
    in.nominal_valid = false;
    in.force_refused = false;
    return last;
  }
  // An estimate whose raw force and nominal are both f (residual bound `bound` per axis).
  void set_force(const Eigen::Vector3d& f, double bound = 0.0) {
    in.force_valid = true;
    in.force = f;
    in.nominal_valid = true;
    in.nominal_force = f;
    in.residual_bound = Eigen::Vector3d::Constant(bound);
  }
  void set_goal(const Eigen::Vector3d& p, uint32_t id = 1) { in.new_goal = GoalInput{id, p, 0.0}; }
  // A path from the request's start to `end`, duration `d`, with the request's force.
  static SearchResult path_to(const PlanRequest& r, const Eigen::Vector3d& end, double d) {
    SearchResult res;
    res.start_time = r.problem.start_time;
    res.nominal_force = r.problem.nominal_force;
    PathSegment s;
    s.duration = d;
    s.coeffs.col(0) = r.problem.start_p;
    s.coeffs.col(1) = (end - r.problem.start_p) / d;  // straight, constant velocity
    res.segments.push_back(s);
    return res;
  }
  StepOutput succeed(const Eigen::Vector3d& end, double d = 4.0, bool partial = false) {
    EXPECT_TRUE(last.plan.has_value());
    SearchSummary sum;
    sum.status = partial ? SearchStatus::kPartial : SearchStatus::kSuccess;
    sum.usable = true;
    sum.partial = partial;
    sum.search_time_us = 1500;
    sum.message = "ok";
    return fsm.report(in.now, sum, path_to(*last.plan, end, d));
  }
  StepOutput fail(SearchStatus status = SearchStatus::kNoPath) {
    EXPECT_TRUE(last.plan.has_value());
    SearchSummary sum;
    sum.status = status;
    sum.message = "no path: every reachable state was expanded";
    return fsm.report(in.now, sum, SearchResult{});
  }
  // Predicted and measured state at p, moving.
  void at(const Eigen::Vector3d& p, const Eigen::Vector3d& v = {1, 0, 0}) {
    in.odometry.p = p;
    in.odometry.v = v;
    in.prediction_valid = true;
    in.prediction_now = {p, v, Eigen::Vector3d(0.2, 0, 0)};
    in.prediction_end = p + v;
  }
  // WAIT_GOAL -> PLAN -> EXECUTE toward (5, 0, 1) from the origin.
  void to_execute() {
    at({0, 0, 1}, {0, 0, 0});
    set_goal({5, 0, 1});
    tick();
    ASSERT_EQ(last.state, S::kPlan);
    const StepOutput r = succeed({5, 0, 1});
    ASSERT_EQ(r.state, S::kExecute);
    at({0.2, 0, 1});
    tick();
    ASSERT_EQ(last.state, S::kExecute);
    ASSERT_FALSE(last.transition);
  }
  void expect_transition(const StepOutput& o, S from, S to, R reason) {
    ASSERT_TRUE(o.transition.has_value()) << "expected " << to_string(reason);
    EXPECT_EQ(o.transition->from, from);
    EXPECT_EQ(o.transition->to, to);
    EXPECT_EQ(o.transition->reason, reason) << to_string(o.transition->reason) << ": "
                                            << o.transition->message;
    EXPECT_EQ(o.state, to);
    EXPECT_EQ(fsm.status().state, to);
    EXPECT_EQ(fsm.status().previous, from);
    EXPECT_EQ(fsm.status().reason.rfind(to_string(reason), 0), 0u) << fsm.status().reason;
  }
};

TEST_F(Fsm, WaitsForAGoalThenPlansFromOdometryAndExecutes) {
  tick();
  EXPECT_EQ(last.state, S::kWaitGoal);
  EXPECT_FALSE(last.plan);
  EXPECT_FALSE(last.transition);
  at({1, 2, 1}, {0.1, 0, 0});
  set_force({0.3, 2.0, -0.1});  // x and z inside the dead band
  set_goal({6, 2, 1.5}, 7);
  tick();
  expect_transition(last, S::kWaitGoal, S::kPlan, R::kNewGoal);
  ASSERT_TRUE(last.plan);
  EXPECT_FALSE(last.plan->replan);
  EXPECT_EQ(last.plan->source, StartSource::kOdometry);
  EXPECT_EQ(last.plan->problem.start_p, Eigen::Vector3d(1, 2, 1));
  EXPECT_EQ(last.plan->problem.goal_p, Eigen::Vector3d(6, 2, 1.5));
  EXPECT_EQ(last.plan->problem.nominal_force, Eigen::Vector3d(0, 2, 0));
  EXPECT_EQ(last.plan->problem.start_a, Eigen::Vector3d(0, 2, 0));  // hovering: zero input
  EXPECT_EQ(last.plan->problem.start_time, in.now);
  EXPECT_EQ(fsm.status().goal_id, 7u);
  const StepOutput r = succeed({6, 2, 1.5});
  expect_transition(r, S::kPlan, S::kExecute, R::kPathFound);
  EXPECT_EQ(fsm.status().path_id, 1u);
  EXPECT_EQ(fsm.status().replans, 0u);
  EXPECT_DOUBLE_EQ(fsm.status().search_ms, 1.5);
  // A report without an outstanding request changes nothing.
  EXPECT_FALSE(succeed({6, 2, 1.5}).transition);
}

TEST_F(Fsm, ForceBeyondTheBoundTriggersAReplanFromThePrediction) {
  to_execute();
  set_force({0.45, 0, 0});  // dead band: still zero
  tick();
  EXPECT_FALSE(last.transition);
  EXPECT_EQ(fsm.accepted_force(), Eigen::Vector3d::Zero());
  at({0.5, 0, 1}, {1.2, 0.1, 0});
  set_force({0, 0.7, 0});
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kForceChanged);
  EXPECT_NE(last.transition->message.find("0.7 m/s^2 on y"), std::string::npos)
      << last.transition->message;
  ASSERT_TRUE(last.plan);
  EXPECT_TRUE(last.plan->replan);
  EXPECT_EQ(last.plan->source, StartSource::kPrediction);
  EXPECT_EQ(last.plan->problem.start_p, in.prediction_now.p);
  EXPECT_EQ(last.plan->problem.start_v, in.prediction_now.v);
  EXPECT_EQ(last.plan->problem.start_a, in.prediction_now.a);
  EXPECT_EQ(last.plan->problem.nominal_force, Eigen::Vector3d(0, 0.7, 0));
  const StepOutput r = succeed({5, 0, 1});
  expect_transition(r, S::kReplan, S::kExecute, R::kPathFound);
  EXPECT_EQ(fsm.status().replans, 1u);
  EXPECT_EQ(fsm.status().path_id, 2u);
  // The new path assumed 0.7: the same force no longer triggers.
  for (int i = 0; i < 10; ++i) {
    set_force({0, 0.9, 0});
    tick();
    EXPECT_FALSE(last.transition);
  }
}

// A 0.5 m/s^2 wind read as 0.5 +- 0.06: the accepted force turns on once and stays on
// (hysteresis), so one replan, not one per crossing of the band edge.
TEST_F(Fsm, ForceFlickeringAtTheDeadBandEdgeReplansOnce) {
  to_execute();
  int replans = 0;
  for (int i = 0; i < 60; ++i) {
    set_force({0, i % 2 ? 0.44 : 0.56, 0});
    at({0.2 + 0.01 * i, 0, 1});
    tick();
    if (last.transition && last.transition->to == S::kReplan) {
      ++replans;
      EXPECT_EQ(last.transition->reason, R::kForceChanged);
      succeed({5, 0, 1});
    }
  }
  EXPECT_EQ(replans, 1);
  EXPECT_EQ(fsm.accepted_force(), Eigen::Vector3d(0, 0.44, 0));
  // Well below the release (0.5 - 0.25): off again, and the 0.44 path force changed by
  // 0.44 <= 0.5: no replan for that.
  set_force({0, 0.1, 0});
  tick();
  EXPECT_EQ(fsm.accepted_force(), Eigen::Vector3d::Zero());
}

TEST_F(Fsm, ReplanFallsBackToOdometryWithoutAPrediction) {
  to_execute();
  in.prediction_valid = false;
  in.nmpc_replan_request = true;
  in.nmpc_reason = "corridor infeasible";
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kNmpcReplanRequest);
  EXPECT_NE(last.transition->message.find("corridor infeasible"), std::string::npos);
  ASSERT_TRUE(last.plan);
  EXPECT_EQ(last.plan->source, StartSource::kOdometry);
  EXPECT_EQ(last.plan->problem.start_p, in.odometry.p);
}

TEST_F(Fsm, MapHitReplansAtOnceAndAFailedReplanHolds) {
  to_execute();
  in.path_hit_by_map = true;
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kPathHitByMap);
  in.path_hit_by_map = false;
  const StepOutput r = fail();
  expect_transition(r, S::kReplan, S::kHold, R::kUnsafeReplanFailed);
  EXPECT_TRUE(r.hold);
  EXPECT_NE(fsm.status().reason.find("kNoPath"), std::string::npos) << fsm.status().reason;
}

TEST_F(Fsm, NmpcFailuresReplanImmediately) {
  to_execute();
  in.nmpc_consecutive_failures = 2;  // not more than max_nmpc_failures
  tick();
  EXPECT_FALSE(last.transition);
  in.nmpc_consecutive_failures = 3;
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kNmpcFailures);
  EXPECT_NE(last.transition->message.find("3 consecutive"), std::string::npos);
}

TEST_F(Fsm, TrackingErrorTriggersAReplanRateLimited) {
  to_execute();
  in.tracking_error = 0.9;
  tick();
  EXPECT_FALSE(last.transition);
  in.tracking_error = std::nan("");
  tick();
  EXPECT_FALSE(last.transition);
  in.tracking_error = 1.3;
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kTrackingError);
  succeed({5, 0, 1});
  // Still off: soft triggers wait min_replan_interval_s (0.2 s = 4 ticks) after a replan.
  int ticks = 0;
  do {
    tick();
    ++ticks;
  } while (!last.transition && ticks < 20);
  expect_transition(last, S::kExecute, S::kReplan, R::kTrackingError);
  EXPECT_EQ(ticks, 4);
}

TEST_F(Fsm, MostlyFlownPartialPathIsExtended) {
  at({0, 0, 1}, {0, 0, 0});
  set_goal({20, 0, 1});
  tick();
  succeed({7.5, 0, 1}, 4.0, true);  // partial: ends 12.5 m from the goal
  ASSERT_EQ(fsm.state(), S::kExecute);
  int ticks = 0;
  while (fsm.state() == S::kExecute && ticks < 100) {
    at({0.05 * ticks, 0, 1});
    tick();
    ++ticks;
  }
  expect_transition(last, S::kExecute, S::kReplan, R::kPathConsumed);
  EXPECT_EQ(ticks, 41);  // > 2.0 s of the 4 s path: the 41st tick (2.05 s)
}

// Seen in the closed loop: a partial path ending 0.54 m short of the goal. Its predicted
// end passed within a loose goal tolerance (DONE, then nothing replans: stuck short), and
// the released 0.7 m end-gap rule never replaced it. Now DONE needs the path to end at the
// goal, and a consumed path that does not is always replaced.
TEST_F(Fsm, APartialPathEndingShortOfTheGoalIsReplacedNotDone) {
  at({0, 0, 1}, {0, 0, 0});
  set_goal({5.5, 0.2, 1});
  tick();
  succeed({5, 0, 1}, 4.0, true);  // partial: ends 0.54 m from the goal
  ASSERT_EQ(fsm.state(), S::kExecute);
  in.prediction_end = {5.45, 0.15, 1.0};  // the prediction overshoots toward the goal
  int ticks = 0;
  while (fsm.state() == S::kExecute && ticks < 100) {
    at({0.05 * ticks, 0, 1});
    tick();
    ++ticks;
  }
  expect_transition(last, S::kExecute, S::kReplan, R::kPathConsumed);
  EXPECT_EQ(ticks, 41);
}

TEST_F(Fsm, GoalReachedWhenThePredictedEndIsWithinTolerance) {
  to_execute();
  at({4.8, 0, 1}, {0.1, 0, 0});
  in.prediction_end = {5.0, 0.2, 1.0};  // 0.2 m: not yet
  tick();
  EXPECT_EQ(last.state, S::kExecute);
  in.prediction_end = {5.05, 0.1, 1.0};
  tick();
  expect_transition(last, S::kExecute, S::kDone, R::kGoalReached);
  for (int i = 0; i < 5; ++i) {
    tick();
    EXPECT_EQ(last.state, S::kDone);
    EXPECT_FALSE(last.plan);
  }
  // The goal's own tolerance wins over the default.
  in.new_goal = GoalInput{2, {6, 0, 1}, 0.5};
  tick();
  expect_transition(last, S::kDone, S::kPlan, R::kNewGoal);
  succeed({6, 0, 1});
  in.prediction_end = {5.6, 0, 1};
  tick();
  expect_transition(last, S::kExecute, S::kDone, R::kGoalReached);
}

TEST_F(Fsm, NewGoalWhileFlyingReplansFromThePrediction) {
  to_execute();
  set_goal({0, 5, 1}, 2);
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kNewGoal);
  ASSERT_TRUE(last.plan);
  EXPECT_EQ(last.plan->source, StartSource::kPrediction);
  EXPECT_EQ(last.plan->problem.goal_p, Eigen::Vector3d(0, 5, 1));
  EXPECT_EQ(fsm.status().goal_id, 2u);
  EXPECT_EQ(fsm.status().replans, 0u);
  // A newer goal while replanning: replan again, toward it.
  set_goal({-3, 5, 1}, 3);
  tick();
  expect_transition(last, S::kReplan, S::kReplan, R::kNewGoal);
  ASSERT_TRUE(last.plan);
  EXPECT_EQ(last.plan->problem.goal_p, Eigen::Vector3d(-3, 5, 1));
}

TEST_F(Fsm, GoalReachedWhileReplanning) {
  to_execute();
  in.nmpc_replan_request = true;
  tick();
  ASSERT_EQ(last.state, S::kReplan);
  fail();  // soft trigger: retried
  ASSERT_EQ(fsm.state(), S::kReplan);
  in.nmpc_replan_request = false;
  at({5, 0, 1}, {0, 0, 0});
  tick();
  expect_transition(last, S::kReplan, S::kDone, R::kGoalReached);
}

TEST_F(Fsm, RepeatedPlanFailuresHoldThenRetryAfterTheHoldTime) {
  at({0, 0, 1}, {0, 0, 0});
  set_goal({5, 0, 1});
  tick();
  EXPECT_FALSE(fail().transition);  // 1 of 3
  EXPECT_EQ(fsm.state(), S::kPlan);
  tick();
  ASSERT_TRUE(last.plan);  // retried on the next tick
  EXPECT_FALSE(last.transition);
  EXPECT_FALSE(fail().transition);  // 2 of 3
  tick();
  const StepOutput r = fail(SearchStatus::kTimeBudgetExceeded);
  expect_transition(r, S::kPlan, S::kHold, R::kPlanFailedTooOften);
  EXPECT_NE(r.transition->message.find("3 searches failed"), std::string::npos);
  EXPECT_NE(r.transition->message.find("kTimeBudgetExceeded"), std::string::npos);
  // HOLD for hold_retry_s (1 s = 20 ticks), no searches, then PLAN again.
  int ticks = 0;
  do {
    tick();
    ++ticks;
    if (!last.transition) {
      EXPECT_TRUE(last.hold);
      EXPECT_FALSE(last.plan);
    }
  } while (!last.transition && ticks < 100);
  expect_transition(last, S::kHold, S::kPlan, R::kHoldRetry);
  EXPECT_EQ(ticks, 20);
  ASSERT_TRUE(last.plan);
  EXPECT_EQ(last.plan->source, StartSource::kOdometry);
  // The retry budget is back: one failure does not hold.
  EXPECT_FALSE(fail().transition);
  tick();
  expect_transition(succeed({5, 0, 1}), S::kPlan, S::kExecute, R::kPathFound);
}

TEST_F(Fsm, ForceJumpStops) {
  set_force({0, 1, 0});
  tick();
  to_execute();
  set_force({0, 12, 0});  // +11 on y
  tick();
  expect_transition(last, S::kExecute, S::kHold, R::kForceJump);
  EXPECT_TRUE(last.hold);
  EXPECT_NE(last.transition->message.find("11 m/s^2 on y"), std::string::npos)
      << last.transition->message;
  // A new goal leaves HOLD.
  set_goal({1, 1, 1}, 4);
  tick();
  expect_transition(last, S::kHold, S::kPlan, R::kNewGoal);
}

TEST_F(Fsm, OdometryFarFromThePredictionStops) {
  to_execute();
  in.odometry.p = in.prediction_now.p + Eigen::Vector3d(0, 1.9, 0);
  tick();
  EXPECT_EQ(last.state, S::kExecute);
  in.odometry.p = in.prediction_now.p + Eigen::Vector3d(0, 2.1, 0);
  tick();
  expect_transition(last, S::kExecute, S::kHold, R::kOdometryDiverged);
}

TEST_F(Fsm, NonFiniteInputsAreIgnored) {
  to_execute();
  set_force({std::nan(""), 5, 0});
  tick();
  EXPECT_FALSE(last.transition);
  EXPECT_EQ(fsm.accepted_force(), Eigen::Vector3d::Zero());
  in.new_goal = GoalInput{9, {std::nan(""), 0, 0}, 0};
  tick();
  EXPECT_FALSE(last.transition);
  EXPECT_EQ(fsm.status().goal_id, 1u);
}

// Issue 16: the accepted force follows the estimator's nominal, not the raw estimate.
TEST_F(Fsm, PlansWithTheNominalForceNotTheRawEstimate) {
  at({0, 0, 1}, {0, 0, 0});
  in.force_valid = true;
  in.force = {0, 3.1, 0};  // a turbulent sample
  in.nominal_valid = true;
  in.nominal_force = {0, 1.6, 0.2};
  in.residual_bound = {0.5, 1.5, 0.5};
  set_goal({5, 0, 1});
  tick();
  ASSERT_TRUE(last.plan);
  EXPECT_EQ(last.plan->problem.nominal_force, Eigen::Vector3d(0, 1.6, 0));  // z in the dead band
  EXPECT_EQ(fsm.status().accepted_force, Eigen::Vector3d(0, 1.6, 0));
  succeed({5, 0, 1});
  // Estimates without nominal_valid leave the accepted force alone.
  in.force_valid = true;
  in.force = {0, -4, 0};
  tick();
  EXPECT_EQ(fsm.accepted_force(), Eigen::Vector3d(0, 1.6, 0));
  EXPECT_FALSE(last.transition);
}

TEST_F(Fsm, ForceChangeInsideTheResidualBoundDoesNotReplan) {
  to_execute();  // path force 0
  for (int i = 0; i < 40; ++i) {
    set_force({0, 1.2, 0}, /*bound=*/1.5);  // |1.2 - 0| <= max(0.5, 1.5)
    tick();
    ASSERT_FALSE(last.transition) << last.transition->message;
  }
  set_force({0, 1.2, 0}, /*bound=*/0.8);  // beyond the bound now
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kForceChanged);
  EXPECT_NE(last.transition->message.find("1.2 m/s^2 on y (> 0.8"), std::string::npos)
      << last.transition->message;
  EXPECT_NE(last.transition->message.find("residual bound 0.8"), std::string::npos);
}

TEST_F(Fsm, ForceReplansAtMostOncePerMinForceReplanInterval) {
  to_execute();
  set_force({0, 1.0, 0});
  tick();
  expect_transition(last, S::kExecute, S::kReplan, R::kForceChanged);
  const TimeNs first = in.now;
  succeed({5, 0, 1});
  // The nominal keeps moving (unsteady wind): no force replan for 2 s.
  int replans = 0;
  TimeNs second = 0;
  for (int i = 0; i < 60; ++i) {
    set_force({0, i % 2 ? 2.0 : 3.0, 0});
    at({0.2 + 0.01 * i, 0, 1});
    tick();
    if (last.transition && last.transition->to == S::kReplan) {
      EXPECT_EQ(last.transition->reason, R::kForceChanged);
      if (replans++ == 0) second = in.now;
      succeed({5, 0, 1});
    }
  }
  EXPECT_EQ(replans, 1);
  EXPECT_GE(to_sec(second - first), 2.0);
  EXPECT_LT(to_sec(second - first), 2.0 + to_sec(kTick) + 1e-9);
  // Other soft triggers keep their own shorter interval.
  in.nmpc_replan_request = true;
  tick();
  in.nmpc_replan_request = false;
  EXPECT_TRUE(last.transition && last.transition->reason == R::kNmpcReplanRequest);
}

TEST_F(Fsm, ImplausibleForceHoldsAndKeepsHolding) {
  to_execute();
  in.force_refused = true;
  in.force_refusal = "force (0, 1e+06, 0) outside the physical envelope +-9.81 m/s^2";
  tick();
  expect_transition(last, S::kExecute, S::kHold, R::kForceImplausible);
  EXPECT_NE(fsm.status().reason.find("external_force refused: force (0, 1e+06, 0)"), std::string::npos)
      << fsm.status().reason;
  EXPECT_EQ(fsm.accepted_force(), Eigen::Vector3d::Zero());  // never planned with
  // Refusals go on: no retry while they last.
  for (int i = 0; i < 40; ++i) {
    in.force_refused = true;
    in.force_refusal = "force (0, 1e+06, 0) outside the physical envelope +-9.81 m/s^2";
    tick();
    ASSERT_FALSE(last.transition);
    ASSERT_EQ(last.state, S::kHold);
  }
  for (int i = 0; i < 20 && !last.transition; ++i) tick();
  expect_transition(last, S::kHold, S::kPlan, R::kHoldRetry);
}

// Table II (0, 2, 0) seed 3: the path ended, the vehicle stuck short of the goal.
TEST_F(Fsm, StalledShortOfTheGoalReplans) {
  to_execute();  // a 4 s path to (5, 0, 1)
  const TimeNs path_start = in.now - kTick;
  at({4.6, 0, 1}, {0, 0, 0});
  in.prediction_end = {4.6, 0, 1};  // 0.4 m short, the prediction not moving on
  TimeNs fired = 0;
  while (in.now < path_start + from_sec(10.0)) {
    tick();
    if (last.transition) {
      fired = in.now;
      break;
    }
  }
  ASSERT_TRUE(last.transition);
  expect_transition(last, S::kExecute, S::kReplan, R::kStalled);
  EXPECT_NE(last.transition->message.find("goal 1 not reached"), std::string::npos) << last.transition->message;
  EXPECT_NE(last.transition->message.find("0.4 m from it (tolerance 0.15)"), std::string::npos);
  // 4 s path, then stall_replan_s = 2 s.
  EXPECT_NEAR(to_sec(fired - path_start), 6.0, 2 * to_sec(kTick));
}

TEST_F(Fsm, RefusedGoalWaitsWhenIdleAndHoldsWhenFlying) {
  StepOutput r = fsm.refuse_goal(in.now, 9, "(2e+04, 0, 1) is outside the geofence");
  ASSERT_TRUE(r.transition);
  EXPECT_EQ(r.transition->to, S::kWaitGoal);
  EXPECT_EQ(r.transition->reason, R::kGoalRefused);
  EXPECT_EQ(fsm.status().goal_id, 9u);
  EXPECT_EQ(fsm.status().reason, "goal_refused: goal 9 refused: (2e+04, 0, 1) is outside the geofence");
  to_execute();
  r = fsm.refuse_goal(in.now, 10, "outside");
  EXPECT_EQ(r.state, S::kHold);
  EXPECT_TRUE(r.hold);
  EXPECT_FALSE(fsm.goal());
  // No goal: HOLD does not retry.
  for (int i = 0; i < 60; ++i) {
    tick();
    ASSERT_FALSE(last.transition);
    ASSERT_FALSE(last.plan);
  }
  set_goal({1, 1, 1}, 11);
  tick();
  expect_transition(last, S::kHold, S::kPlan, R::kNewGoal);
}

TEST(ReplanStateMachine, NamesEveryStateAndReason) {
  for (S s : {S::kWaitGoal, S::kPlan, S::kExecute, S::kReplan, S::kHold, S::kDone})
    EXPECT_STRNE(to_string(s), "unknown");
  EXPECT_STREQ(to_string(S::kWaitGoal), "WAIT_GOAL");
  for (int r = 0; r <= static_cast<int>(R::kGoalRefused); ++r)
    EXPECT_STRNE(to_string(static_cast<R>(r)), "unknown");
}

TEST(FirstBlockedSample, ChecksEveryStrideSampleFromNow) {
  SampledPath path;
  for (int k = 0; k < 20; ++k) {
    PathPoint q;
    q.t = 0.1 * k;
    q.stamp = k * 100 * kNsPerMs;
    q.p = Eigen::Vector3d(0.1 * k, 0, 1);
    path.points.push_back(q);
  }
  AnalyticCollisionChecker world;
  world.add_sphere({1.2, 0, 1}, 0.05);  // blocks samples 10..14 at radius 0.2
  EXPECT_EQ(first_blocked_sample(path, world, 0.2, 0, 5), 10);
  EXPECT_EQ(first_blocked_sample(path, world, 0.2, 0, 1), 10);
  EXPECT_EQ(first_blocked_sample(path, world, 0.2, 0, 3), 12);  // 0, 3, 6, 9, 12
  EXPECT_EQ(first_blocked_sample(path, world, 0.2, 1500 * kNsPerMs, 5), -1);  // passed it
  EXPECT_EQ(first_blocked_sample(path, world, 0.2, 0, 7), 14);  // 0, 7, 14
}

TEST(ReplanOptions, ValidateAndLoadStrictly) {
  ReplanOptions o;
  EXPECT_EQ(o.validate(), "");
  o.force_jump_stop = 0.3;
  EXPECT_EQ(o.validate(), "force_jump_stop = 0.3: must be > force_replan_threshold (0.5) m/s^2");
  o = ReplanOptions{};
  o.force_dead_band_hysteresis = 0.6;
  EXPECT_EQ(o.validate(), "force_dead_band_hysteresis = 0.6: must be in [0, force_dead_band (0.5)] m/s^2");
  o = ReplanOptions{};
  o.max_plan_failures = 0;
  EXPECT_EQ(o.validate(), "max_plan_failures = 0: must be >= 1");
  o = ReplanOptions{};
  o.min_force_replan_interval_s = -1;
  EXPECT_EQ(o.validate(), "min_force_replan_interval_s = -1: must be >= 0 s");
  o = ReplanOptions{};
  o.stall_replan_s = 0;
  EXPECT_EQ(o.validate(), "stall_replan_s = 0: must be > 0 s");
  EXPECT_THROW(ReplanStateMachine{o}, std::invalid_argument);
  const FrontendConfig c = FrontendConfig::load_string(
      "reference_dt: 0.02\nreplan:\n  hold_retry_s: 2.5\nsearch:\n  horizon: 6\n", "frontend.yaml");
  EXPECT_DOUBLE_EQ(c.reference_dt, 0.02);
  EXPECT_DOUBLE_EQ(c.replan.hold_retry_s, 2.5);
  EXPECT_DOUBLE_EQ(c.search.horizon, 6.0);
  EXPECT_EQ(c.validate(), "");
  auto error = [](const std::string& yaml) {
    try {
      FrontendConfig::load_string(yaml, "frontend.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("replan:\n  hold_retry: 1\n").find("hold_retry"), std::string::npos);
  EXPECT_NE(error("replan:\n  goal_tolerance: -1\n").find("replan.goal_tolerance"), std::string::npos);
  EXPECT_NE(error("reference_dt: 2\n").find("reference_dt"), std::string::npos);
  EXPECT_NE(error("planner: {}\n").find("planner"), std::string::npos);
}

TEST(FrontendConfig, ShippedFileLoadsWithTheDefaults) {
  // The file also holds the component's keys (tick_rate_hz, ...), so no finish() here:
  // tests/frontend/component_test.cpp loads the whole file strictly.
  const ConfigNode root = ConfigNode::load_file(GUST_SOURCE_DIR "/config/frontend.yaml");
  const FrontendConfig c = FrontendConfig::load(root);
  const FrontendConfig d;
  EXPECT_EQ(c.validate(), "");
  EXPECT_DOUBLE_EQ(c.reference_dt, d.reference_dt);
  EXPECT_EQ(c.search.input_levels, d.search.input_levels);
  EXPECT_DOUBLE_EQ(c.search.horizon, d.search.horizon);
  EXPECT_DOUBLE_EQ(c.search.velocity_resolution, d.search.velocity_resolution);
  EXPECT_EQ(c.search.max_expansions, d.search.max_expansions);
  EXPECT_DOUBLE_EQ(c.replan.force_jump_stop, d.replan.force_jump_stop);
  EXPECT_EQ(c.replan.map_check_stride, d.replan.map_check_stride);
  EXPECT_DOUBLE_EQ(c.replan.min_replan_interval_s, d.replan.min_replan_interval_s);
  EXPECT_DOUBLE_EQ(c.replan.min_force_replan_interval_s, d.replan.min_force_replan_interval_s);
  EXPECT_DOUBLE_EQ(c.replan.stall_replan_s, d.replan.stall_replan_s);
}

}  // namespace
}  // namespace gust::frontend
