// FrontendComponent on a LockstepBus with hand-made inputs: a real occupancy_map (MapBuilder
// insertion of synthetic tree points, serialize_window) and scripted goal / odometry /
// external_force / nmpc_* messages; checks the published reference_path and the
// planner_status transitions with their reasons.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "forest_map.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/frontend/clearance.hpp"
#include "gust/frontend/frontend_component.hpp"

namespace gust::frontend {
namespace {

using test_worlds::Tree;

const Eigen::Vector3d kStart(0.0, 0.0, 1.0);
const Eigen::Vector3d kGoal(5.0, 0.0, 1.0);
const Tree kTree{{2.5, 0.0}, 0.3, 4.0};  // on the straight line start -> goal
const Eigen::Vector3d kWindowCenter(2.5, 0.0, 1.5), kWindowHalf(4.5, 3.5, 2.0);

// The map the mapping component would publish after one scan of `trees` (+ ground).
msg::OccupancyMap make_map(const std::vector<Tree>& trees, uint64_t revision) {
  std::string error;
  const auto snapshot = test_worlds::scan_snapshot(
      test_worlds::forest_surface_points(trees, kWindowCenter, kWindowHalf), kWindowCenter, kWindowHalf, 0.1,
      &error);
  EXPECT_TRUE(snapshot) << error;
  const mapping::MapSnapshot& s = *snapshot;
  msg::OccupancyMap m;
  m.header(msgs::make_header(s.stamp, 0, "world"));
  m.revision(revision);
  m.resolution(s.resolution);
  m.min_bound(msgs::to_msg(s.min_bound));
  m.max_bound(msgs::to_msg(s.max_bound));
  m.center(msgs::to_msg(s.center));
  m.octomap_binary(s.octomap_binary);
  return m;
}

const msg::OccupancyMap& one_tree_map() {
  static const msg::OccupancyMap m = make_map({kTree}, 1);
  return m;
}

Eigen::Vector3d pos(const msg::PathSample& s) { return msgs::to_eigen(s.position()); }

// Smallest horizontal distance from the path's samples to the tree's surface.
double clearance(const msg::ReferencePath& path, const Tree& tree) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& s : path.samples())
    d = std::min(d, (pos(s).head<2>() - tree.center).norm() - tree.radius);
  return d;
}

class FrontendOnBus : public ::testing::Test {
 protected:
  LockstepBus bus;
  std::unique_ptr<FrontendComponent> fe;
  std::vector<msg::ReferencePath> paths;
  std::vector<msg::PlannerStatus> statuses;
  Publisher<msg::Goal> goal_pub;
  Publisher<msg::Odometry> odom_pub;
  Publisher<msg::ExternalForce> force_pub;
  Publisher<msg::OccupancyMap> map_pub;
  Publisher<msg::NmpcStatus> nmpc_status_pub;
  Publisher<msg::NmpcPrediction> prediction_pub;
  Eigen::Vector3d odom_p = kStart;
  double odom_x_override = 0.0;
  bool odom_nan = false;
  double odom_qw = 1.0;

  void SetUp() override { start(FrontendComponentConfig{}); }

  void start(const FrontendComponentConfig& config) {
    fe = std::make_unique<FrontendComponent>(bus, config);
    bus.subscribe<msg::ReferencePath>("reference_path", [this](const msg::ReferencePath& m) { paths.push_back(m); });
    bus.subscribe<msg::PlannerStatus>("planner_status", [this](const msg::PlannerStatus& m) { statuses.push_back(m); });
    goal_pub = bus.advertise<msg::Goal>("goal");
    odom_pub = bus.advertise<msg::Odometry>("odometry");
    force_pub = bus.advertise<msg::ExternalForce>("external_force");
    map_pub = bus.advertise<msg::OccupancyMap>("occupancy_map");
    nmpc_status_pub = bus.advertise<msg::NmpcStatus>("nmpc_status");
    prediction_pub = bus.advertise<msg::NmpcPrediction>("nmpc_prediction");
    bus.timer(20 * kNsPerMs, [this] {  // 50 Hz odometry of a vehicle standing at odom_p
      msg::Odometry o;
      o.header(msgs::make_header(bus.now(), 0, "world"));
      o.position(msgs::to_msg(odom_p));
      if (odom_nan) o.position().x(std::nan(""));
      o.orientation().w(odom_qw);
      o.status(msg::ESTIMATE_OK);
      odom_pub.publish(o);
    });
  }
  void run(double s) { bus.run_for(from_sec(s)); }
  void send_goal(const Eigen::Vector3d& p, uint32_t id = 3) {
    msg::Goal g;
    g.header(msgs::make_header(bus.now(), 0, "world"));
    g.id(id);
    g.x(p.x());
    g.y(p.y());
    g.z(p.z());
    goal_pub.publish(g);
  }
  // An estimate f; with nominal_valid its nominal is f too (residual bound `bound`).
  void send_force(const Eigen::Vector3d& f, bool valid = true, bool nominal_valid = true, double bound = 0.0) {
    msg::ExternalForce m;
    m.header(msgs::make_header(bus.now(), 0, "world"));
    m.force(msgs::to_msg(f));
    m.nominal_force(msgs::to_msg(f));
    m.nominal_valid(nominal_valid);
    m.residual_bound(msgs::to_msg(Eigen::Vector3d::Constant(bound)));
    m.valid(valid);
    m.status(valid ? msg::ESTIMATE_OK : msg::ESTIMATE_INVALID);
    force_pub.publish(m);
  }
  void send_nmpc_status(uint32_t path_id, bool replan, const std::string& reason) {
    msg::NmpcStatus m;
    m.header(msgs::make_header(bus.now(), 0, "world"));
    m.health(msg::NMPC_OK);
    m.path_id(path_id);
    m.replan_request(replan);
    m.reason(reason);
    nmpc_status_pub.publish(m);
  }
  std::vector<msg::PlannerState> states() const {
    std::vector<msg::PlannerState> s;
    for (const auto& m : statuses) s.push_back(m.state());
    return s;
  }
  // Goal + odometry + the one-tree map -> the first path, state EXECUTE.
  void to_execute() {
    map_pub.publish(one_tree_map());
    send_goal(kGoal);
    run(0.3);
    ASSERT_EQ(paths.size(), 1u);
    ASSERT_EQ(fe->state(), PlannerState::kExecute);
  }
};

TEST_F(FrontendOnBus, PlansAroundTheTreeToTheGoalOnceAMapArrives) {
  send_goal(kGoal);
  run(0.5);
  EXPECT_TRUE(paths.empty()) << "require_map: no search before the first map";
  EXPECT_EQ(fe->state(), PlannerState::kWaitGoal);

  map_pub.publish(one_tree_map());
  run(0.3);
  ASSERT_EQ(paths.size(), 1u);
  const msg::ReferencePath& p = paths.front();
  EXPECT_EQ(p.path_id(), 1u);
  EXPECT_EQ(p.goal_id(), 3u);
  EXPECT_TRUE(p.reaches_goal());
  EXPECT_DOUBLE_EQ(p.dt(), 0.05);
  EXPECT_EQ(msgs::to_eigen(p.nominal_force()), Eigen::Vector3d::Zero());
  ASSERT_GT(p.samples().size(), 20u);
  EXPECT_LT((pos(p.samples().front()) - kStart).norm(), 1e-9);
  EXPECT_LT((pos(p.samples().back()) - kGoal).norm(), 0.02);
  EXPECT_EQ(p.samples().front().t_ns(), p.header().stamp_ns());
  for (size_t k = 1; k < p.samples().size(); ++k)
    EXPECT_EQ(p.samples()[k].t_ns() - p.samples()[k - 1].t_ns(), 50 * kNsPerMs) << k;
  // The straight line runs through the tree; the path keeps the 0.3 m body clear of it
  // (less the spacing between checked points, 0.058 m).
  EXPECT_GT(clearance(p, kTree), 0.3 - 0.06) << "closest approach to the tree surface";
  for (const auto& s : p.samples()) {
    EXPECT_LE(std::abs(s.velocity().x()), 2.0 + 1e-9);
    EXPECT_LE(std::abs(s.velocity().y()), 2.0 + 1e-9);
  }

  EXPECT_EQ(states(), (std::vector<msg::PlannerState>{msg::PLANNER_WAIT_GOAL, msg::PLANNER_PLAN,
                                                      msg::PLANNER_EXECUTE}));
  EXPECT_EQ(statuses[1].reason(), "new_goal: goal 3 at (5, 0, 1)");
  EXPECT_EQ(statuses[1].previous(), msg::PLANNER_WAIT_GOAL);
  EXPECT_EQ(statuses[2].reason().rfind("path_found: path of ", 0), 0u) << statuses[2].reason();
  EXPECT_EQ(statuses[2].path_id(), 1u);
  EXPECT_EQ(statuses[2].goal_id(), 3u);
  EXPECT_GT(statuses[2].search_ms(), 0.0);
  EXPECT_EQ(fe->counters().searches, 1u);
  EXPECT_EQ(fe->counters().maps, 1u);
}

TEST_F(FrontendOnBus, ForceBeyondTheBoundReplansWithThatForce) {
  to_execute();
  send_force({0.0, 0.3, 0.0});  // inside the 0.5 m/s^2 dead band: accepted as 0
  run(0.2);
  send_force({0.0, 4.0, 0.0}, /*valid=*/false);  // the estimator says do not use
  run(0.2);
  EXPECT_EQ(paths.size(), 1u);
  EXPECT_EQ(fe->state(), PlannerState::kExecute);
  EXPECT_EQ(fe->counters().unusable_forces, 1u);

  send_force({0.0, 1.2, 0.0});
  run(0.2);
  ASSERT_EQ(paths.size(), 2u);
  ASSERT_GE(statuses.size(), 5u);
  const msg::PlannerStatus& replan = statuses[statuses.size() - 2];
  EXPECT_EQ(replan.state(), msg::PLANNER_REPLAN);
  EXPECT_EQ(replan.previous(), msg::PLANNER_EXECUTE);
  EXPECT_EQ(replan.reason(),
            "force_changed: force changed by 1.2 m/s^2 on y (> 0.5, max of force_replan_threshold 0.5 "
            "and the residual bound 0)");
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_EXECUTE);
  EXPECT_EQ(statuses.back().replans(), 1u);
  const msg::ReferencePath& p = paths.back();
  EXPECT_EQ(p.path_id(), 2u);
  EXPECT_EQ(msgs::to_eigen(p.nominal_force()), Eigen::Vector3d(0.0, 1.2, 0.0));
  EXPECT_LT((pos(p.samples().back()) - kGoal).norm(), 0.02);
  EXPECT_GT(clearance(p, kTree), 0.3 - 0.06);
  // The vehicle stood still (no prediction): the replan starts at the odometry.
  EXPECT_LT((pos(p.samples().front()) - kStart).norm(), 1e-9);
}

// The Table II baseline: the front-end plans as if there were no force.
class ForceUnawareFrontendOnBus : public FrontendOnBus {
 protected:
  void SetUp() override {
    FrontendComponentConfig c;
    c.use_force_estimate = false;
    start(c);
  }
};

TEST_F(ForceUnawareFrontendOnBus, IgnoresTheEstimate) {
  to_execute();
  send_force({0.0, 1.2, 0.0});
  run(0.2);
  EXPECT_EQ(paths.size(), 1u);
  EXPECT_EQ(fe->state(), PlannerState::kExecute);
  EXPECT_EQ(msgs::to_eigen(paths.back().nominal_force()), Eigen::Vector3d::Zero());
}

TEST_F(FrontendOnBus, NewObstacleOnThePathReplansAroundIt) {
  to_execute();
  map_pub.publish(one_tree_map());  // the same map again: the path stays free
  run(0.2);
  EXPECT_EQ(paths.size(), 1u);
  EXPECT_EQ(fe->counters().map_hits, 0u);

  // A second tree where the path will be in ~1.5 s.
  const auto& samples = paths.front().samples();
  const Eigen::Vector3d block = pos(samples[std::min<size_t>(samples.size() / 3, 30)]);
  ASSERT_GT((block - kStart).norm(), 1.0);
  const Tree second{block.head<2>(), 0.25, 4.0};
  map_pub.publish(make_map({kTree, second}, 2));
  run(0.2);
  EXPECT_EQ(fe->counters().map_hits, 1u);
  ASSERT_EQ(paths.size(), 2u);
  const msg::PlannerStatus& replan = statuses[statuses.size() - 2];
  EXPECT_EQ(replan.state(), msg::PLANNER_REPLAN);
  EXPECT_EQ(replan.reason(), "path_hit_by_map: the newest map blocks the path ahead");
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_EXECUTE);
  EXPECT_GT(clearance(paths.back(), second), 0.3 - 0.06);
  EXPECT_GT(clearance(paths.back(), kTree), 0.3 - 0.06);
  EXPECT_LT(clearance(paths.front(), second), 0.0) << "the old path ran through the new tree";
}

TEST_F(FrontendOnBus, NmpcReplanRequestReplansFromThePredictedState) {
  to_execute();
  send_nmpc_status(99, true, "about another path");  // not the latest path: ignored
  run(0.2);
  EXPECT_EQ(paths.size(), 1u);

  // The NMPC predicts the vehicle at x = 0.6 m moving at 1 m/s along x.
  msg::NmpcPrediction pred;
  const TimeNs t0 = bus.now();
  pred.header(msgs::make_header(t0, 0, "world"));
  pred.path_id(1);
  pred.dt(0.05);
  for (int k = 0; k <= 20; ++k) {
    msg::NmpcStage s;
    s.t_ns(t0 + k * 50 * kNsPerMs);
    s.position(msgs::to_msg(Eigen::Vector3d(0.6 + 0.05 * k, 0.0, 1.0)));
    s.velocity(msgs::to_msg(Eigen::Vector3d(1.0, 0.0, 0.0)));
    pred.stages().push_back(s);
  }
  prediction_pub.publish(pred);
  send_nmpc_status(1, true, "corridor infeasible");
  run(0.06);
  ASSERT_EQ(paths.size(), 2u);
  const msg::PlannerStatus& replan = statuses[statuses.size() - 2];
  EXPECT_EQ(replan.state(), msg::PLANNER_REPLAN);
  EXPECT_EQ(replan.reason(), "nmpc_replan_request: NMPC asked for a replan: corridor infeasible");
  const msg::PathSample& first = paths.back().samples().front();
  const double dt = to_sec(first.t_ns() - t0);
  EXPECT_GT(dt, 0.0);
  EXPECT_NEAR(first.position().x(), 0.6 + dt, 1e-6);
  EXPECT_NEAR(first.position().y(), 0.0, 1e-9);
  EXPECT_NEAR(first.velocity().x(), 1.0, 1e-9);
  EXPECT_LT((pos(paths.back().samples().back()) - kGoal).norm(), 0.02);
}

// Stages every 50 ms for 1 s from now, from p at constant velocity v.
msg::NmpcPrediction straight_prediction(TimeNs t0, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  msg::NmpcPrediction pred;
  pred.header(msgs::make_header(t0, 0, "world"));
  pred.path_id(1);
  pred.dt(0.05);
  for (int k = 0; k <= 20; ++k) {
    msg::NmpcStage s;
    s.t_ns(t0 + k * 50 * kNsPerMs);
    s.position(msgs::to_msg(p + v * 0.05 * k));
    s.velocity(msgs::to_msg(v));
    pred.stages().push_back(s);
  }
  return pred;
}

TEST_F(FrontendOnBus, NmpcFailuresAndTrackingErrorReplan) {
  to_execute();
  msg::NmpcStatus failing;
  failing.path_id(1);
  failing.health(msg::NMPC_FAILED);
  failing.consecutive_failures(2);  // not more than max_nmpc_failures (2)
  failing.reason("QP infeasible");
  nmpc_status_pub.publish(failing);
  run(0.1);
  EXPECT_EQ(fe->state(), PlannerState::kExecute);
  failing.consecutive_failures(3);
  nmpc_status_pub.publish(failing);
  run(0.06);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(statuses[statuses.size() - 2].reason(), "nmpc_failures: 3 consecutive NMPC failures (> 2): QP infeasible");
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_EXECUTE);

  // The prediction 1.3 m to the side of the reference (and of the odometry, < 2 m).
  run(0.3);  // past min_replan_interval_s after the last replan
  const Eigen::Vector3d side(0.0, 1.3, 1.0);
  prediction_pub.publish(straight_prediction(bus.now(), side, Eigen::Vector3d::Zero()));
  run(0.06);
  ASSERT_EQ(paths.size(), 3u);
  const std::string reason = statuses[statuses.size() - 2].reason();
  EXPECT_EQ(reason.rfind("tracking_error: reference 1.", 0), 0u) << reason;
  EXPECT_LT((pos(paths.back().samples().front()) - side).norm(), 1e-9) << "replans from the prediction";
}

TEST_F(FrontendOnBus, FailedReplanAfterAMapHitBrakesToAHold) {
  to_execute();
  // The NMPC predicts the vehicle moving at 1 m/s along x; a new tree right ahead of it
  // blocks the path and leaves no free start.
  const TimeNs t0 = bus.now();
  prediction_pub.publish(straight_prediction(t0, {0.0, 0.0, 1.0}, {1.0, 0.0, 0.0}));
  map_pub.publish(make_map({kTree, Tree{{0.45, 0.0}, 0.3, 4.0}}, 2));
  run(0.06);
  EXPECT_EQ(fe->state(), PlannerState::kHold);
  ASSERT_GE(statuses.size(), 5u);
  EXPECT_EQ(statuses[statuses.size() - 2].reason(), "path_hit_by_map: the newest map blocks the path ahead");
  EXPECT_EQ(statuses.back().reason().rfind("unsafe_replan_failed: current path unsafe and the replan failed "
                                           "(kStartInCollision",
                                           0),
            0u)
      << statuses.back().reason();
  ASSERT_EQ(paths.size(), 2u);
  const msg::ReferencePath& hold = paths.back();
  EXPECT_FALSE(hold.reaches_goal());
  EXPECT_EQ(statuses.back().path_id(), hold.path_id());
  // Braking at hold_deceleration (1.5 m/s^2) from 1 m/s: 2/3 s, 1/3 m, then at rest.
  const double dt0 = to_sec(hold.samples().front().t_ns() - t0);
  const Eigen::Vector3d p0(dt0, 0.0, 1.0);
  EXPECT_LT((pos(hold.samples().front()) - p0).norm(), 1e-9);
  EXPECT_NEAR(hold.samples().front().velocity().x(), 1.0, 1e-9);
  EXPECT_NEAR(hold.samples().front().acceleration().x(), -1.5, 1e-9);
  EXPECT_LT((pos(hold.samples().back()) - (p0 + Eigen::Vector3d(1.0 / 3.0, 0, 0))).norm(), 1e-9);
  EXPECT_EQ(msgs::to_eigen(hold.samples().back().velocity()), Eigen::Vector3d::Zero());
  for (size_t k = 1; k < hold.samples().size(); ++k)
    EXPECT_LE(hold.samples()[k].velocity().x(), hold.samples()[k - 1].velocity().x());
}

TEST_F(FrontendOnBus, GoalReachedGoesToDoneAndANewGoalPlansAgain) {
  to_execute();
  odom_p = kGoal + Eigen::Vector3d(0.05, 0.0, 0.0);  // within the 0.15 m default tolerance
  run(0.2);
  EXPECT_EQ(fe->state(), PlannerState::kDone);
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_DONE);
  EXPECT_EQ(statuses.back().reason(), "goal_reached: predicted end 0.05 m from goal 3");
  EXPECT_EQ(paths.size(), 1u);

  send_goal(kStart, 4);
  run(0.2);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths.back().goal_id(), 4u);
  EXPECT_EQ(statuses[statuses.size() - 2].previous(), msg::PLANNER_DONE);
  EXPECT_EQ(statuses[statuses.size() - 2].state(), msg::PLANNER_PLAN);
  EXPECT_LT((pos(paths.back().samples().back()) - kStart).norm(), 0.02);
}

TEST_F(FrontendOnBus, ForceJumpHoldsWithABrakingPath) {
  to_execute();
  // Raw estimates (no nominal yet): the jump stop looks at them, within the envelope.
  send_force({-5.0, 0.0, 0.0}, true, /*nominal_valid=*/false);
  run(0.1);
  send_force({6.0, 0.0, 0.0}, true, /*nominal_valid=*/false);
  run(0.1);
  EXPECT_EQ(fe->counters().forces_without_nominal, 1u);  // the 6 was gated (an 11 m/s^2 jump)
  EXPECT_EQ(fe->counters().gated_forces, 1u);
  EXPECT_EQ(fe->state(), PlannerState::kHold);
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_HOLD);
  EXPECT_EQ(statuses.back().reason(), "force_jump: force estimate jumped by 11 m/s^2 on x (> 10)");
  ASSERT_EQ(paths.size(), 2u);
  const msg::ReferencePath& hold = paths.back();
  EXPECT_EQ(hold.path_id(), 2u);
  EXPECT_EQ(statuses.back().path_id(), 2u);
  EXPECT_FALSE(hold.reaches_goal());
  // At rest already: the whole HOLD path stays at the vehicle, hold_duration_s long.
  EXPECT_EQ(hold.samples().size(), 41u);
  for (const auto& s : hold.samples()) {
    EXPECT_LT((pos(s) - kStart).norm(), 1e-12);
    EXPECT_EQ(msgs::to_eigen(s.velocity()), Eigen::Vector3d::Zero());
  }
}

TEST_F(FrontendOnBus, MalformedInputsAreDroppedAndCounted) {
  map_pub.publish(one_tree_map());
  run(0.1);
  send_goal(Eigen::Vector3d(std::nan(""), 0.0, 1.0));
  msg::Goal bad_tol;
  bad_tol.x(1.0);
  bad_tol.tolerance(-1.0);
  goal_pub.publish(bad_tol);
  run(0.2);
  EXPECT_EQ(fe->counters().rejected_goals, 2u);
  EXPECT_EQ(fe->state(), PlannerState::kWaitGoal);
  EXPECT_EQ(statuses.size(), 1u) << "only the initial WAIT_GOAL";

  odom_nan = true;
  run(0.1);
  EXPECT_GE(fe->counters().rejected_odometry, 4u);
  odom_nan = false;

  msg::OccupancyMap broken = one_tree_map();
  broken.octomap_binary().resize(broken.octomap_binary().size() / 2);  // truncated stream
  map_pub.publish(broken);
  msg::NmpcPrediction one_stage;
  one_stage.stages().resize(1);
  prediction_pub.publish(one_stage);
  send_force({std::nan(""), 0.0, 0.0});
  run(0.1);
  EXPECT_EQ(fe->counters().rejected_maps, 1u);
  EXPECT_EQ(fe->counters().maps, 1u);
  EXPECT_EQ(fe->counters().rejected_predictions, 1u);
  EXPECT_EQ(fe->counters().rejected_forces, 1u);

  // The previous map is still in use: the path avoids its tree.
  send_goal(kGoal);
  run(0.2);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_GT(clearance(paths.front(), kTree), 0.3 - 0.06);
}

// Issue 16 item 2: a valid-marked 1e6 m/s^2 estimate is refused, reported, never planned with.
TEST_F(FrontendOnBus, ImplausibleForceIsRefusedReportedAndNeverPlannedWith) {
  to_execute();
  send_force({0.0, 1.0e6, 0.0});
  run(0.1);
  EXPECT_EQ(fe->counters().rejected_forces, 1u);
  EXPECT_EQ(fe->state(), PlannerState::kHold);
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_HOLD);
  EXPECT_EQ(statuses.back().reason().rfind("force_implausible: external_force refused: force (0, 1e+06, 0) "
                                           "outside the physical envelope +-9.81 m/s^2", 0),
            0u)
      << statuses.back().reason();
  EXPECT_EQ(fe->status().accepted_force, Eigen::Vector3d::Zero());
  ASSERT_EQ(paths.size(), 2u);  // the braking path
  EXPECT_EQ(msgs::to_eigen(paths.back().nominal_force()), Eigen::Vector3d::Zero());
  // Once estimates are plausible again, the hold retry plans with them.
  send_force({0.0, 1.0, 0.0});
  run(1.5);
  EXPECT_EQ(fe->state(), PlannerState::kExecute);
  EXPECT_EQ(msgs::to_eigen(paths.back().nominal_force()), Eigen::Vector3d(0.0, 1.0, 0.0));
}

TEST_F(FrontendOnBus, ForceChangeInsideTheResidualBoundKeepsThePath) {
  to_execute();
  send_force({0.0, 1.2, 0.0}, true, true, /*bound=*/1.5);
  run(0.5);
  EXPECT_EQ(paths.size(), 1u);
  EXPECT_EQ(fe->state(), PlannerState::kExecute);
  EXPECT_EQ(fe->status().accepted_force, Eigen::Vector3d(0.0, 1.2, 0.0));
}

TEST_F(FrontendOnBus, NonUnitQuaternionOdometryIsRefused) {
  map_pub.publish(one_tree_map());
  odom_qw = 1.3;
  send_goal(kGoal);
  run(0.5);
  EXPECT_GE(fe->counters().rejected_odometry, 20u);
  EXPECT_EQ(fe->state(), PlannerState::kWaitGoal);  // no usable odometry: nothing planned
  EXPECT_TRUE(paths.empty());
  odom_qw = 1.0;
  send_goal(kGoal);
  run(0.3);
  EXPECT_EQ(fe->state(), PlannerState::kExecute);
}

class FencedFrontendOnBus : public FrontendOnBus {
 protected:
  void SetUp() override {
    FrontendComponentConfig c;
    c.geofence.min = {-10, -10, -1};
    c.geofence.max = {10, 10, 5};
    start(c);
  }
};

TEST_F(FencedFrontendOnBus, GoalOutsideTheGeofenceIsRefusedWithItsId) {
  map_pub.publish(one_tree_map());
  send_goal({20, 0, 1}, 5);
  run(0.3);
  EXPECT_EQ(fe->counters().refused_goals, 1u);
  EXPECT_TRUE(paths.empty());
  ASSERT_FALSE(statuses.empty());
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_WAIT_GOAL);
  EXPECT_EQ(statuses.back().goal_id(), 5u);
  EXPECT_EQ(statuses.back().reason(),
            "goal_refused: goal 5 refused: (20, 0, 1) is outside the geofence (-10, -10, -1) .. (10, 10, 5)");
  // While flying: the mission ends with a braking path, and nothing retries.
  send_goal(kGoal, 6);
  run(0.3);
  ASSERT_EQ(fe->state(), PlannerState::kExecute);
  send_goal({0, 0, 7}, 7);
  run(2.0);
  EXPECT_EQ(fe->state(), PlannerState::kHold);
  EXPECT_EQ(statuses.back().reason().rfind("goal_refused: goal 7 refused", 0), 0u);
  EXPECT_FALSE(paths.back().reaches_goal());
  EXPECT_EQ(fe->counters().refused_goals, 2u);
}

// Table II (0, 2, 0) seed 3: the path is flown out, the vehicle stays short of the goal.
TEST_F(FrontendOnBus, StalledShortOfTheGoalReplans) {
  to_execute();
  const double duration = to_sec(paths.back().samples().back().t_ns() - paths.back().samples().front().t_ns());
  odom_p = kGoal - Eigen::Vector3d(0.4, 0.0, 0.0);
  run(duration + 1.5);
  EXPECT_EQ(paths.size(), 1u) << "not before stall_replan_s";
  run(1.0);
  ASSERT_GE(paths.size(), 2u);
  bool stalled = false;
  for (const auto& st : statuses)
    if (st.reason().rfind("stalled: goal 3 not reached", 0) == 0) stalled = true;
  EXPECT_TRUE(stalled) << statuses.back().reason();
  EXPECT_LT((pos(paths.back().samples().front()) - odom_p).norm(), 1e-9);  // from where it stands
}

// The clearance rule raises the check radius when the sub-steps are too coarse for the
// corridor's radius (clearance.hpp); the shipped options keep 0.3 m.
TEST_F(FrontendOnBus, ShippedOptionsKeepTheConfiguredCheckRadius) {
  map_pub.publish(one_tree_map());
  run(0.1);
  EXPECT_DOUBLE_EQ(fe->check_radius(), 0.3);
}

// Tube clearance (frontend_component.hpp): with the NMPC's safe ellipsoids grown to 0.5 m
// (turbulence), the replanned path keeps the corridor radius + 0.5 m from the tree, so
// the ellipsoid fits the corridor when centred on it; a tube no path fits falls back to
// the check radius instead of failing.
msg::NmpcPrediction tube_prediction(TimeNs t0, const Eigen::Vector3d& p, double safe_radius) {
  msg::NmpcPrediction pred = straight_prediction(t0, p, Eigen::Vector3d::Zero());
  for (auto& s : pred.stages()) s.safe_ellipsoid({safe_radius * safe_radius, 0, 0, safe_radius * safe_radius, 0,
                                                  safe_radius * safe_radius});
  return pred;
}

class TubeFrontendOnBus : public FrontendOnBus {
 protected:
  void SetUp() override {
    FrontendComponentConfig c;
    c.tube_stage = 10;
    start(c);
  }
};

TEST_F(TubeFrontendOnBus, TurbulentTubeKeepsThePathWiderOfTheTree) {
  to_execute();
  EXPECT_EQ(fe->tube_radius(), 0.0);  // no prediction yet
  const double first = clearance(paths.back(), kTree);
  prediction_pub.publish(tube_prediction(bus.now(), kStart, 0.5));
  run(0.01);
  const double tube = fe->tube_radius();
  // corridor radius + semi-axis, less the half voxel the cube distance gives (clearance.hpp)
  EXPECT_GE(tube, 0.12 + 0.5 - 0.05);
  EXPECT_LT(first, tube - 0.06) << "the first path passes closer than the tube asks";
  EXPECT_LE(tube, fe->config().tube_max_radius);
  EXPECT_NEAR(std::remainder(tube, 0.05), 0.0, 1e-9);
  send_nmpc_status(1, true, "prediction 1.2 m from the reference at stage 20");
  run(0.06);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(fe->counters().tube_searches, 1u);
  EXPECT_EQ(fe->counters().tube_fallbacks, 0u);
  EXPECT_GT(clearance(paths.back(), kTree), tube - 0.06);
  EXPECT_LT((pos(paths.back().samples().back()) - kGoal).norm(), 0.02);
}

class TallTubeFrontendOnBus : public FrontendOnBus {
 protected:
  void SetUp() override {
    FrontendComponentConfig c;
    c.tube_stage = 10;
    c.tube_max_radius = 1.5;  // above the start's 1 m height over the ground
    start(c);
  }
};

TEST_F(TallTubeFrontendOnBus, ATubeNoPathFitsFallsBackToTheCheckRadius) {
  to_execute();
  prediction_pub.publish(tube_prediction(bus.now(), kStart, 1.2));
  run(0.01);
  EXPECT_GT(fe->tube_radius(), 1.0);
  send_nmpc_status(1, true, "prediction 1.2 m from the reference at stage 20");
  run(0.06);
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(statuses.back().state(), msg::PLANNER_EXECUTE);
  EXPECT_EQ(fe->counters().tube_searches, 1u);
  EXPECT_EQ(fe->counters().tube_fallbacks, 1u);
  EXPECT_GT(clearance(paths.back(), kTree), 0.3 - 0.06);
}

class CoarseFrontendOnBus : public FrontendOnBus {
 protected:
  void SetUp() override {
    FrontendComponentConfig c;
    c.frontend.search.collision_substeps = 4;  // 0.43 m between checks at 2 m/s per axis
    c.corridor_inflation_radius = 0.3;          // a corridor as strict as the search's own radius
    start(c);
  }
};

TEST_F(CoarseFrontendOnBus, CoarseSubstepsRaiseTheCheckRadius) {
  EXPECT_DOUBLE_EQ(fe->check_radius(), 0.3);  // no map yet
  to_execute();
  const double expected = search_check_radius(fe->config().frontend.search, 0.3, 0.1, 9.81, 0.05);
  EXPECT_GT(expected, 0.33);
  EXPECT_DOUBLE_EQ(fe->check_radius(), expected);
  // Between its coarse checks the path keeps the corridor's 0.3 m from voxel centres.
  EXPECT_GT(clearance(paths.back(), kTree), 0.3 - 0.1);
}

TEST(FrontendComponentConfig, ShippedFileLoadsStrictlyWithTheDefaults) {
  const auto c = FrontendComponentConfig::load_file(GUST_SOURCE_DIR "/config/frontend.yaml");
  const FrontendComponentConfig d;
  EXPECT_EQ(c.validate(), "");
  EXPECT_DOUBLE_EQ(c.tick_rate_hz, d.tick_rate_hz);
  EXPECT_EQ(c.require_map, d.require_map);
  EXPECT_DOUBLE_EQ(c.odometry_timeout_s, d.odometry_timeout_s);
  EXPECT_DOUBLE_EQ(c.hold_deceleration, d.hold_deceleration);
  EXPECT_DOUBLE_EQ(c.hold_duration_s, d.hold_duration_s);
  EXPECT_EQ(c.map_policy.unknown_in_window, d.map_policy.unknown_in_window);
  EXPECT_EQ(c.map_policy.outside_window, d.map_policy.outside_window);
  EXPECT_DOUBLE_EQ(c.map_policy.hidden_depth, d.map_policy.hidden_depth);
  EXPECT_DOUBLE_EQ(d.map_policy.hidden_depth, 0.5);
  EXPECT_DOUBLE_EQ(c.frontend.search.time_budget_ms, d.frontend.search.time_budget_ms);
  EXPECT_DOUBLE_EQ(c.force_envelope, d.force_envelope);
  EXPECT_DOUBLE_EQ(c.corridor_inflation_radius, d.corridor_inflation_radius);
  EXPECT_EQ(c.geofence.min, d.geofence.min);
  EXPECT_EQ(c.geofence.max, d.geofence.max);
  EXPECT_DOUBLE_EQ(c.frontend.replan.min_force_replan_interval_s, d.frontend.replan.min_force_replan_interval_s);
  EXPECT_DOUBLE_EQ(c.frontend.replan.stall_replan_s, d.frontend.replan.stall_replan_s);
  EXPECT_EQ(c.tube_stage, d.tube_stage);
  EXPECT_DOUBLE_EQ(c.tube_max_radius, d.tube_max_radius);
  // One clearance rule: the frontend's idea of the corridor radius is the corridor's.
  const ConfigNode corridor = ConfigNode::load_file(GUST_SOURCE_DIR "/config/corridor.yaml");
  EXPECT_DOUBLE_EQ(corridor.child("polytope").get<double>("inflation_radius", -1.0), c.corridor_inflation_radius);
  // ... and the frontend reads an obstacle's unseen back at least as solid as the corridor.
  EXPECT_GE(c.map_policy.hidden_depth,
            corridor.child("map_policy").get<double>("hidden_depth", -1.0));
}

TEST(FrontendComponentConfig, BadValuesNameTheKey) {
  auto error = [](const std::string& yaml) {
    try {
      const ConfigNode root = ConfigNode::load_string(yaml, "frontend.yaml");
      FrontendComponentConfig::load(root);
      root.finish();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("tick_rate_hz: 0.5\n").find("key 'tick_rate_hz'"), std::string::npos);
  EXPECT_NE(error("hold_deceleration: 0\n").find("key 'hold_deceleration'"), std::string::npos);
  EXPECT_NE(error("map_policy:\n  outside_window: maybe\n").find("map_policy.outside_window"), std::string::npos);
  EXPECT_NE(error("map_policy:\n  hidden_depth: 2.5\n").find("map_policy.hidden_depth"), std::string::npos);
  EXPECT_NE(error("tick_rate: 20\n").find("tick_rate"), std::string::npos);
  EXPECT_NE(error("force_envelope: 0\n").find("key 'force_envelope'"), std::string::npos);
  EXPECT_NE(error("geofence:\n  min: [0, 0, 0]\n  max: [1, -1, 1]\n").find("geofence.max"), std::string::npos);
  EXPECT_NE(error("replan:\n  stall_replan_s: 0\n").find("replan.stall_replan_s"), std::string::npos);
  EXPECT_NE(error("tube_stage: -1\n").find("key 'tube_stage'"), std::string::npos);
  EXPECT_NE(error("tube_max_radius: 9\n").find("key 'tube_max_radius'"), std::string::npos);
  FrontendComponentConfig c;
  c.hold_duration_s = 0.0;
  EXPECT_EQ(c.validate(), "hold_duration_s = 0: must be in [0.1, 60] s");
  LockstepBus bus;
  EXPECT_THROW((FrontendComponent{bus, c}), std::invalid_argument);
}

}  // namespace
}  // namespace gust::frontend
