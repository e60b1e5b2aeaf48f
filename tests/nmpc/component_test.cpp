// NmpcComponent on a LockstepBus, closed loop with the simulator (SimComponent: physics +
// its tracking autopilot, which takes the NMPC's trajectory_setpoint). A small adapter
// republishes the sim's ground_truth as odometry (and, where a test says so, its true
// external force as a perfect external_force estimate). Checks position hold without a
// reference, following a straight path inside a box corridor, staying inside the corridor
// in a wind zone, rates, bad input, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <array>
#include <limits>

#include <Eigen/Eigenvalues>

#include "gust/core/lockstep_bus.hpp"
#include "gust/nmpc/nmpc_component.hpp"
#include "gust/sim/autopilot.hpp"
#include "gust/sim/sim_component.hpp"

namespace gust::nmpc {
namespace {

template <class T>
struct Recorder {
  std::vector<T> samples;
  Recorder(Bus& bus, const std::string& topic) {
    bus.subscribe<T>(topic, [this](const T& m) { samples.push_back(m); });
  }
};

Eigen::Vector3d vec(const msg::Vector3& v) { return msgs::to_eigen(v); }

sim::Scenario scenario(const std::string& file) {
  sim::Scenario s = sim::load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/" + file);
  s.sensors.depth.enabled = false;  // not needed here; keeps the test fast
  s.time_limit_s = 1000.0;
  return s;
}

// An axis-aligned box as a polytope message.
msg::Polytope box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  msg::Polytope p;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[i] = 1.0;
    msg::Halfspace up, down;
    up.normal(msgs::to_msg(n));
    up.offset(hi[i]);
    down.normal(msgs::to_msg(Eigen::Vector3d(-n)));
    down.offset(-lo[i]);
    p.halfspaces().push_back(up);
    p.halfspaces().push_back(down);
  }
  return p;
}

// Straight line from a to b: rest, accelerate at `acc` to `speed`, cruise, brake, rest;
// sampled every 0.05 s from t_start (bus time).
msg::ReferencePath straight_path(uint32_t id, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed,
                                 double acc, TimeNs t_start) {
  const double len = (b - a).norm();
  const Eigen::Vector3d dir = (b - a) / len;
  const double t_acc = speed / acc, d_acc = 0.5 * acc * t_acc * t_acc;
  const double t_cruise = (len - 2 * d_acc) / speed, total = 2 * t_acc + t_cruise;
  msg::ReferencePath p;
  p.header(msgs::make_header(t_start, 0, "world"));
  p.path_id(id);
  p.goal_id(1);
  p.reaches_goal(true);
  p.dt(0.05);
  const int n = static_cast<int>(std::ceil(total / 0.05));
  for (int i = 0; i <= n; ++i) {
    const double t = std::min(i * 0.05, total);
    double s, v, ac;
    if (t < t_acc) {
      s = 0.5 * acc * t * t, v = acc * t, ac = acc;
    } else if (t < t_acc + t_cruise) {
      s = d_acc + speed * (t - t_acc), v = speed, ac = 0;
    } else {
      const double tb = std::min(t - t_acc - t_cruise, t_acc);
      s = d_acc + speed * t_cruise + speed * tb - 0.5 * acc * tb * tb, v = speed - acc * tb, ac = -acc;
    }
    msg::PathSample smp;
    smp.t_ns(t_start + from_sec(i * 0.05));
    smp.position(msgs::to_msg(Eigen::Vector3d(a + s * dir)));
    smp.velocity(msgs::to_msg(Eigen::Vector3d(v * dir)));
    smp.acceleration(msgs::to_msg(Eigen::Vector3d(ac * dir)));
    smp.yaw(0.0);
    p.samples().push_back(smp);
  }
  return p;
}

// Linear interpolation of a path's position at t (held beyond its ends).
Eigen::Vector3d path_at(const msg::ReferencePath& p, TimeNs t) {
  const auto& s = p.samples();
  if (t <= s.front().t_ns()) return vec(s.front().position());
  for (size_t i = 1; i < s.size(); ++i)
    if (t <= s[i].t_ns()) {
      const double w = static_cast<double>(t - s[i - 1].t_ns()) / static_cast<double>(s[i].t_ns() - s[i - 1].t_ns());
      return (1 - w) * vec(s[i - 1].position()) + w * vec(s[i].position());
    }
  return vec(s.back().position());
}

msg::Corridor one_box_corridor(const msg::ReferencePath& path, const msg::Polytope& poly) {
  msg::Corridor c;
  c.path_id(path.path_id());
  c.revision(1);
  c.polytopes().push_back(poly);
  c.sample_polytope().assign(path.samples().size(), 0);
  return c;
}

// Sim + NMPC on one lockstep bus, odometry = ground truth.
// The cycle's wall-time budget is not what these tests check: on a loaded machine a
// preempted cycle passes 25 ms and the status turns DEGRADED.
NmpcComponentConfig untimed(NmpcComponentConfig c) {
  c.cycle_budget_ms = 1000.0;
  return c;
}

struct Loop {
  LockstepBus bus;
  sim::SimComponent sim;
  NmpcComponent nmpc;
  Publisher<msg::Odometry> odom_pub;
  Publisher<msg::ExternalForce> force_pub;
  Publisher<msg::ReferencePath> path_pub;
  Publisher<msg::Corridor> corridor_pub;
  Recorder<msg::TrajectorySetpoint> setpoints{bus, "trajectory_setpoint"};
  Recorder<msg::NmpcStatus> statuses{bus, "nmpc_status"};
  Recorder<msg::NmpcPrediction> predictions{bus, "nmpc_prediction"};
  Recorder<msg::GroundTruth> truth{bus, "ground_truth"};
  bool forward_force = false;
  bool forward_odometry = true;  // false: the estimator is gone
  TimeNs last_force = -kNsPerSec;

  explicit Loop(const sim::Scenario& s, const NmpcComponentConfig& config = {})
      : sim(bus, s, sim::SimComponentConfig{}), nmpc(bus, untimed(config)) {
    odom_pub = bus.advertise<msg::Odometry>("odometry");
    force_pub = bus.advertise<msg::ExternalForce>("external_force");
    path_pub = bus.advertise<msg::ReferencePath>("reference_path");
    corridor_pub = bus.advertise<msg::Corridor>("corridor");
    bus.subscribe<msg::GroundTruth>("ground_truth", [this](const msg::GroundTruth& g) { on_truth(g); });
  }
  void on_truth(const msg::GroundTruth& g) {
    msg::Odometry o;
    o.header(g.header());
    o.position(g.position());
    o.velocity(g.velocity());
    o.orientation(g.orientation());
    o.angular_velocity(g.angular_velocity());
    o.status(msg::ESTIMATE_OK);
    if (forward_odometry) odom_pub.publish(o);
    if (forward_force && g.header().stamp_ns() - last_force >= 50 * kNsPerMs) {
      last_force = g.header().stamp_ns();
      msg::ExternalForce f;
      f.header(g.header());
      f.force(g.external_force());
      f.status(msg::ESTIMATE_OK);
      f.valid(true);
      force_pub.publish(f);
    }
  }
};

double rate_hz(const std::vector<TimeNs>& stamps, TimeNs from, TimeNs to) {
  size_t n = 0;
  for (TimeNs t : stamps) n += t >= from && t < to;
  return static_cast<double>(n) / to_sec(to - from);
}

template <class T>
std::vector<TimeNs> stamps_of(const std::vector<T>& v) {
  std::vector<TimeNs> out;
  for (const auto& m : v) out.push_back(m.header().stamp_ns());
  return out;
}

TEST(NmpcComponent, WithoutAReferenceHoldsPosition) {
  Loop loop(scenario("hover.yaml"));
  const Eigen::Vector3d start = loop.sim.simulator().scenario().start_position;
  loop.bus.run_until(5 * kNsPerSec);
  double worst = 0;
  for (const auto& g : loop.truth.samples) worst = std::max(worst, (vec(g.position()) - start).norm());
  EXPECT_LT(worst, 0.03) << "m from the start";
  ASSERT_FALSE(loop.statuses.samples.empty());
  for (const auto& s : loop.statuses.samples) {
    EXPECT_EQ(s.health(), msg::NMPC_IDLE) << s.reason();
    EXPECT_FALSE(s.replan_request());
  }
  EXPECT_NEAR(rate_hz(stamps_of(loop.setpoints.samples), kNsPerSec, 5 * kNsPerSec), 100.0, 0.5);
  EXPECT_NEAR(rate_hz(stamps_of(loop.statuses.samples), kNsPerSec, 5 * kNsPerSec), 20.0, 0.5);
  // At hover the commanded acceleration (gravity excluded) is ~0 and the thrust ~g.
  const auto& sp = loop.setpoints.samples.back();
  EXPECT_LT(vec(sp.acceleration()).norm(), 0.05);
  EXPECT_NEAR(sp.thrust(), 9.81, 0.05);
  EXPECT_TRUE(sp.attitude_valid());
  EXPECT_EQ(loop.nmpc.counters().failed_solves, 0u);
}

TEST(NmpcComponent, FollowsAStraightPathInsideItsCorridor) {
  Loop loop(scenario("hover.yaml"));
  loop.forward_force = true;  // still air, known: the reachable set of frs.disturbance_bound
  const Eigen::Vector3d a(0, 0, 1.2), b(4, 0, 1.2);
  const msg::ReferencePath path = straight_path(3, a, b, 1.0, 1.0, kNsPerSec);
  const Eigen::Vector3d lo(-1.0, -0.6, 0.7), hi(5.0, 0.6, 1.8);
  loop.bus.run_until(kNsPerSec - 100 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(one_box_corridor(path, box(lo, hi)));
  const TimeNs end = path.samples().back().t_ns();
  loop.bus.run_until(end + 2 * kNsPerSec);

  double worst_tracking = 0, worst_margin = std::numeric_limits<double>::infinity();
  for (const auto& g : loop.truth.samples) {
    const TimeNs t = g.header().stamp_ns();
    if (t < kNsPerSec) continue;
    const Eigen::Vector3d p = vec(g.position());
    worst_tracking = std::max(worst_tracking, (p - path_at(path, t)).norm());
    worst_margin = std::min({worst_margin, (p - lo).minCoeff(), (hi - p).minCoeff()});
  }
  std::printf("straight path: worst tracking error %.3f m, worst box margin %.3f m\n", worst_tracking, worst_margin);
  EXPECT_LT(worst_tracking, 0.35);
  EXPECT_GT(worst_margin, 0.22) << "the body radius stays inside the box";
  EXPECT_LT((vec(loop.truth.samples.back().position()) - b).norm(), 0.05);
  EXPECT_LT(vec(loop.truth.samples.back().velocity()).norm(), 0.05);

  // Rates and status while tracking.
  EXPECT_NEAR(rate_hz(stamps_of(loop.setpoints.samples), kNsPerSec, end), 100.0, 0.5);
  EXPECT_NEAR(rate_hz(stamps_of(loop.statuses.samples), kNsPerSec, end), 20.0, 0.5);
  int tracked = 0;
  for (const auto& s : loop.statuses.samples) {
    if (s.header().stamp_ns() < kNsPerSec) continue;
    ++tracked;
    EXPECT_EQ(s.health(), msg::NMPC_OK) << s.reason();
    EXPECT_EQ(s.path_id(), 3u);
    EXPECT_GT(s.solve_ms(), 0.0);
    EXPECT_GE(s.cycle_ms(), s.solve_ms());
    EXPECT_GE(s.qp_iterations(), 1u);
    EXPECT_EQ(s.sqp_iterations(), 1u);
    EXPECT_LT(s.max_violation(), 1e-3);
    EXPECT_LT(s.tracking_error(), 0.35);
    EXPECT_FALSE(s.replan_request()) << s.reason();
  }
  EXPECT_GT(tracked, 80);
  // Predictions: N + 1 stages at ts, positive definite safe ellipsoids, polytope 0.
  const auto& pr = loop.predictions.samples.at(loop.predictions.samples.size() / 2);
  ASSERT_EQ(pr.stages().size(), static_cast<size_t>(kN + 1));
  EXPECT_EQ(pr.path_id(), 3u);
  EXPECT_EQ(pr.corridor_revision(), 1u);
  EXPECT_DOUBLE_EQ(pr.dt(), 0.05);
  for (size_t k = 0; k < pr.stages().size(); ++k) {
    const auto& st = pr.stages()[k];
    EXPECT_EQ(st.t_ns(), pr.header().stamp_ns() + static_cast<TimeNs>(k) * 50 * kNsPerMs);
    const auto& q = st.safe_ellipsoid();
    Eigen::Matrix3d m;
    m << q[0], q[1], q[2], q[1], q[3], q[4], q[2], q[4], q[5];
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();
    EXPECT_GE(ev.minCoeff(), 0.13 * 0.13 * 0.9) << "contains the body, stage " << k;
    EXPECT_EQ(st.polytope(), 0u);
  }
  // The ellipsoids grow along the horizon (disturbance accumulates).
  EXPECT_GT(pr.stages().back().safe_ellipsoid()[3], pr.stages()[1].safe_ellipsoid()[3]);
}

// Flies the straight 4 m path at 1.5 m/s through `corridor` (samples on polytope 0 while
// x <= switch_x): the worst distance to the reference, and the polytope each prediction
// stage with a reference in x_probe had (max over the run).
struct SwitchRun {
  double worst_tracking = 0;
  uint32_t probe_polytope = 0;
};
SwitchRun fly_two_boxes(const std::vector<msg::Polytope>& boxes, double switch_x, double x_probe_lo,
                        double x_probe_hi) {
  Loop loop(scenario("hover.yaml"));
  loop.forward_force = true;
  const msg::ReferencePath path = straight_path(3, {0, 0, 1.2}, {4, 0, 1.2}, 1.5, 1.5, kNsPerSec);
  msg::Corridor c;
  c.path_id(3);
  c.revision(1);
  c.polytopes(boxes);
  for (const auto& smp : path.samples())
    c.sample_polytope().push_back(boxes.size() > 1 && vec(smp.position()).x() > switch_x ? 1 : 0);
  loop.bus.run_until(kNsPerSec - 100 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(c);
  loop.bus.run_until(path.samples().back().t_ns() + kNsPerSec);
  SwitchRun run;
  for (const auto& g : loop.truth.samples)
    if (g.header().stamp_ns() >= kNsPerSec)
      run.worst_tracking = std::max(run.worst_tracking, (vec(g.position()) - path_at(path, g.header().stamp_ns())).norm());
  for (const auto& pr : loop.predictions.samples)
    for (const auto& st : pr.stages()) {
      const double x = path_at(path, st.t_ns()).x();
      if (x > x_probe_lo && x < x_probe_hi) run.probe_polytope = std::max(run.probe_polytope, st.polytope());
    }
  return run;
}

TEST(NmpcComponent, AReferenceBeyondItsPolytopesTightenedFaceTakesTheNextPolytope) {
  // Box 0 ends at x = 2.3, box 1 starts at 1.7; the samples stay on box 0 up to x = 2.2 (the
  // corridor keeps a sample on a polytope while it is inside it). The safe ellipsoid
  // (body 0.22 m + reachable set) keeps the stage 0.3 m or more inside box 0's end face, so
  // references at x in (2.0, 2.2) lie beyond box 0's tightened interior: a stage held in
  // box 0 stopped at that face and the vehicle fell behind at every such switch (issue 22).
  const msg::Polytope box0 = box({-1.0, -0.6, 0.7}, {2.3, 0.6, 1.8});
  const msg::Polytope box1 = box({1.7, -0.6, 0.7}, {5.0, 0.6, 1.8});
  const SwitchRun two = fly_two_boxes({box0, box1}, 2.2, 2.0, 2.2);
  const SwitchRun one = fly_two_boxes({box({-1.0, -0.6, 0.7}, {5.0, 0.6, 1.8})}, 10.0, 2.0, 2.2);
  std::printf("worst tracking: two boxes %.3f m, one box %.3f m\n", two.worst_tracking, one.worst_tracking);
  EXPECT_EQ(two.probe_polytope, 1u) << "stages with a reference beyond box 0's tightened face fly in box 1";
  EXPECT_LT(two.worst_tracking, one.worst_tracking + 0.03) << "the switch costs no lag";
}

TEST(NmpcComponent, StaysInsideTheCorridorInAWindZoneWithTheNominalForce) {
  sim::Scenario s = scenario("wind_corridor.yaml");
  Loop loop(s);
  loop.forward_force = true;
  // Between the walls (inner faces at y = +-1.0 for x in [5.5, 11.5]) the wind pushes +y
  // at 1 m/s^2; the corridor leaves 0.8 m each side.
  const Eigen::Vector3d a(0, 0, 1.2), b(12.5, 0, 1.2);
  const msg::ReferencePath path = straight_path(1, a, b, 1.5, 1.5, 500 * kNsPerMs);
  const Eigen::Vector3d lo(-1.0, -0.8, 0.6), hi(13.5, 0.8, 2.0);
  loop.bus.run_until(400 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(one_box_corridor(path, box(lo, hi)));
  const TimeNs end = path.samples().back().t_ns();
  loop.bus.run_until(end + kNsPerSec);

  const double body_radius = NmpcComponentConfig{}.nmpc.frs.body_radius;
  double worst_margin = std::numeric_limits<double>::infinity(), worst_clearance = worst_margin, max_force = 0;
  for (const auto& g : loop.truth.samples) {
    const Eigen::Vector3d p = vec(g.position());
    worst_margin = std::min({worst_margin, (p - lo).minCoeff() - body_radius, (hi - p).minCoeff() - body_radius});
    worst_clearance = std::min(worst_clearance, g.clearance());
    max_force = std::max(max_force, vec(g.external_force()).y());
  }
  std::printf("wind corridor: worst body margin to the box %.3f m, worst obstacle clearance %.3f m\n", worst_margin,
              worst_clearance);
  EXPECT_GT(max_force, 0.99) << "the vehicle flew through the wind zone";
  EXPECT_GE(worst_margin, 0.0);
  EXPECT_GT(worst_clearance, 0.3);
  EXPECT_FALSE(loop.sim.finished()) << "no collision";
  EXPECT_LT((vec(loop.truth.samples.back().position()) - b).norm(), 0.15);
  EXPECT_EQ(loop.nmpc.counters().failed_solves, 0u);
  EXPECT_EQ(loop.nmpc.counters().replan_requests, 0u);
}

TEST(NmpcComponent, DropsAndCountsBadInputsAndNeverPublishesNonFiniteSetpoints) {
  LockstepBus bus;
  NmpcComponent nmpc(bus, untimed(NmpcComponentConfig{}));
  Recorder<msg::TrajectorySetpoint> setpoints(bus, "trajectory_setpoint");
  Recorder<msg::NmpcStatus> statuses(bus, "nmpc_status");
  auto odom_pub = bus.advertise<msg::Odometry>("odometry");
  auto force_pub = bus.advertise<msg::ExternalForce>("external_force");
  auto path_pub = bus.advertise<msg::ReferencePath>("reference_path");
  auto corridor_pub = bus.advertise<msg::Corridor>("corridor");
  int tick = 0;
  bus.timer(10 * kNsPerMs, [&] {
    msg::Odometry o;
    o.header(msgs::make_header(bus.now(), 0, "world"));
    o.position(msgs::to_msg(Eigen::Vector3d(1, 2, 1.5)));
    o.orientation(msgs::to_msg(Eigen::Quaterniond::Identity()));
    o.status(msg::ESTIMATE_OK);
    ++tick;
    if (tick % 3 == 0) o.position().y(std::nan(""));
    if (tick % 7 == 0) o.orientation().w(0.2);          // not a rotation
    if (tick % 11 == 0) o.status(msg::ESTIMATE_INVALID);
    odom_pub.publish(o);
  });
  bus.run_until(kNsPerSec);
  msg::ExternalForce f;
  f.force().x(std::numeric_limits<double>::infinity());
  f.valid(true);
  f.status(msg::ESTIMATE_OK);
  force_pub.publish(f);
  msg::ReferencePath bad_path = straight_path(5, {1, 2, 1.5}, {2, 2, 1.5}, 1.0, 1.0, bus.now());
  bad_path.samples()[3].position().z(std::nan(""));
  path_pub.publish(bad_path);
  msg::ReferencePath back_in_time = straight_path(6, {1, 2, 1.5}, {2, 2, 1.5}, 1.0, 1.0, bus.now());
  back_in_time.samples()[4].t_ns(back_in_time.samples()[2].t_ns());
  path_pub.publish(back_in_time);
  msg::Corridor too_many;
  too_many.path_id(5);
  msg::Polytope big;
  for (int i = 0; i < 40; ++i) big.halfspaces().push_back(box({0, 0, 0}, {1, 1, 1}).halfspaces()[0]);
  too_many.polytopes().push_back(big);
  corridor_pub.publish(too_many);
  msg::Corridor bad_index = one_box_corridor(bad_path, box({0, 0, 0}, {3, 3, 3}));
  bad_index.sample_polytope()[2] = 4;
  corridor_pub.publish(bad_index);
  bus.run_until(2 * kNsPerSec);

  const NmpcCounters& c = nmpc.counters();
  int nan = 0, non_unit = 0, invalid = 0;
  for (int t = 1; t <= tick; ++t) {
    if (t % 3 == 0) ++nan;
    else if (t % 7 == 0) ++non_unit;
    else if (t % 11 == 0) ++invalid;
  }
  EXPECT_EQ(c.rejected_odometry, static_cast<uint64_t>(nan + non_unit));
  EXPECT_EQ(c.unusable_odometry, static_cast<uint64_t>(invalid));
  EXPECT_EQ(c.rejected_forces, 1u);
  EXPECT_EQ(c.rejected_paths, 2u);
  EXPECT_EQ(c.rejected_corridors, 2u);
  EXPECT_EQ(c.failed_solves, 0u);
  EXPECT_GE(c.solves, 38u);
  ASSERT_GT(setpoints.samples.size(), 150u);
  for (const auto& sp : setpoints.samples) {
    ASSERT_TRUE(vec(sp.position()).allFinite() && vec(sp.velocity()).allFinite() &&
                vec(sp.acceleration()).allFinite() && std::isfinite(sp.yaw()));
    EXPECT_LT((vec(sp.position()) - Eigen::Vector3d(1, 2, 1.5)).norm(), 1e-3);
  }
  // The refused force is reported for force_timeout_s (1 s), then the hold is IDLE again.
  for (const auto& s : statuses.samples) {
    if (s.header().stamp_ns() > kNsPerSec && s.header().stamp_ns() < 1900 * kNsPerMs) {
      EXPECT_EQ(s.health(), msg::NMPC_DEGRADED);
      EXPECT_NE(s.reason().find("external_force refused: force: non-finite"), std::string::npos) << s.reason();
      EXPECT_EQ(s.refused_forces(), 1u);
    } else if (s.header().stamp_ns() < kNsPerSec) {
      EXPECT_EQ(s.health(), msg::NMPC_IDLE) << s.reason();
    }
  }
  EXPECT_EQ(statuses.samples.back().rejected_corridors(), 2u);
}

TEST(NmpcComponent, LostOdometryIsReportedAndTheSetpointHoldsTheLastPrediction) {
  LockstepBus bus;
  NmpcComponent nmpc(bus, untimed(NmpcComponentConfig{}));
  Recorder<msg::TrajectorySetpoint> setpoints(bus, "trajectory_setpoint");
  Recorder<msg::NmpcStatus> statuses(bus, "nmpc_status");
  auto odom_pub = bus.advertise<msg::Odometry>("odometry");
  bool alive = true;
  bus.timer(10 * kNsPerMs, [&] {
    if (!alive) return;
    msg::Odometry o;
    o.header(msgs::make_header(bus.now(), 0, "world"));
    o.position(msgs::to_msg(Eigen::Vector3d(0, 0, 1)));
    o.orientation(msgs::to_msg(Eigen::Quaterniond::Identity()));
    o.status(msg::ESTIMATE_OK);
    odom_pub.publish(o);
  });
  bus.run_until(kNsPerSec);
  alive = false;
  const uint64_t solves = nmpc.counters().solves;
  bus.run_until(3 * kNsPerSec);
  EXPECT_LE(nmpc.counters().solves, solves + 4) << "no solve beyond the odometry timeout";
  EXPECT_GE(nmpc.counters().skipped_cycles, 35u);
  EXPECT_EQ(statuses.samples.back().health(), msg::NMPC_FAILED);
  EXPECT_EQ(statuses.samples.back().reason(), "no fresh odometry");
  const auto& sp = setpoints.samples.back();
  EXPECT_LT((vec(sp.position()) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-3);
  EXPECT_EQ(vec(sp.velocity()).norm(), 0.0);
  EXPECT_FALSE(sp.attitude_valid());
}

// The estimator dies at 1.5 m/s: the setpoints stop along the last prediction at the
// 2 m/s^2 braking rate and stay there, instead of flying the prediction's tail open loop
// for its 1 s horizon and then jumping to rest at its end.
TEST(NmpcComponent, OdometryLostMidFlightStopsAlongTheLastPrediction) {
  Loop loop(scenario("hover.yaml"));
  loop.forward_force = true;
  const Eigen::Vector3d a(0, 0, 1.2), b(8, 0, 1.2);
  const msg::ReferencePath path = straight_path(3, a, b, 1.5, 1.0, kNsPerSec);
  const Eigen::Vector3d lo(-1.0, -0.6, 0.7), hi(9.0, 0.6, 1.8);
  loop.bus.run_until(kNsPerSec - 100 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(one_box_corridor(path, box(lo, hi)));
  const TimeNs lost = 4 * kNsPerSec;  // cruising at 1.5 m/s
  loop.bus.run_until(lost);
  const Eigen::Vector3d p_lost = vec(loop.truth.samples.back().position());
  const double v_lost = vec(loop.truth.samples.back().velocity()).norm();
  ASSERT_GT(v_lost, 1.3);
  loop.forward_odometry = false;
  loop.bus.run_until(lost + 4 * kNsPerSec);

  // The setpoints after the odometry timeout: slowing down, then still.
  const TimeNs stop_began = lost + from_sec(loop.nmpc.config().odometry_timeout_s) + 60 * kNsPerMs;
  double previous_speed = std::numeric_limits<double>::infinity();
  size_t n = 0;
  for (const auto& sp : loop.setpoints.samples) {
    if (sp.header().stamp_ns() < stop_began) continue;
    ++n;
    const double speed = vec(sp.velocity()).norm();
    EXPECT_LE(speed, previous_speed + 1e-3) << "at " << to_sec(sp.header().stamp_ns()) << " s";
    EXPECT_LT(vec(sp.acceleration()).norm(), 2.5) << "at " << to_sec(sp.header().stamp_ns()) << " s";
    EXPECT_FALSE(sp.attitude_valid());
    previous_speed = speed;
  }
  ASSERT_GT(n, 300u);
  const auto& last = loop.setpoints.samples.back();
  EXPECT_EQ(vec(last.velocity()).norm(), 0.0);
  // It stops within the braking distance from where the odometry stopped (plus the
  // odometry timeout flown at speed), on the path, and the vehicle with it.
  const Eigen::Vector3d stop = vec(last.position());
  const double travel = (stop - p_lost).norm();
  std::printf("odometry lost at %.2f m/s: the setpoints stop %.2f m further on\n", v_lost, travel);
  EXPECT_LT(travel, v_lost * v_lost / (2 * 2.0) + v_lost * 0.3 + 0.1);
  EXPECT_LT(std::abs(stop.y()), 0.05);
  EXPECT_NEAR(stop.z(), 1.2, 0.05);
  const Eigen::Vector3d p_end = vec(loop.truth.samples.back().position());
  EXPECT_LT((p_end - stop).norm(), 0.05);
  EXPECT_LT(vec(loop.truth.samples.back().velocity()).norm(), 0.05);
  for (const auto& g : loop.truth.samples) {
    const Eigen::Vector3d p = vec(g.position());
    EXPECT_GT(std::min((p - lo).minCoeff(), (hi - p).minCoeff()), 0.3) << "at " << to_sec(g.header().stamp_ns());
  }
  EXPECT_EQ(loop.statuses.samples.back().reason(), "no fresh odometry");
}

// A vehicle standing at (0, 0, 1) (odometry every 10 ms) gets `path` (made at 0.2 s) in
// the corridor `poly`; the NMPC's last status at 0.4 s and its replan-request counter.
struct StandingVehicleRun {
  msg::ReferencePath path;
  msg::NmpcStatus last;
  uint64_t replan_requests = 0;
};
StandingVehicleRun fly_standing_vehicle(const NmpcComponentConfig& config,
                                        const std::function<msg::ReferencePath(TimeNs)>& make_path,
                                        const msg::Polytope& poly) {
  LockstepBus bus;
  NmpcComponent nmpc(bus, config);
  Recorder<msg::NmpcStatus> statuses(bus, "nmpc_status");
  auto odom_pub = bus.advertise<msg::Odometry>("odometry");
  auto path_pub = bus.advertise<msg::ReferencePath>("reference_path");
  auto corridor_pub = bus.advertise<msg::Corridor>("corridor");
  bus.timer(10 * kNsPerMs, [&] {
    msg::Odometry o;
    o.header(msgs::make_header(bus.now(), 0, "world"));
    o.position(msgs::to_msg(Eigen::Vector3d(0, 0, 1)));
    o.orientation(msgs::to_msg(Eigen::Quaterniond::Identity()));
    o.status(msg::ESTIMATE_OK);
    odom_pub.publish(o);
  });
  bus.run_until(200 * kNsPerMs);
  StandingVehicleRun run;
  run.path = make_path(bus.now());
  path_pub.publish(run.path);
  corridor_pub.publish(one_box_corridor(run.path, poly));
  bus.run_until(400 * kNsPerMs);
  EXPECT_FALSE(statuses.samples.empty());
  if (!statuses.samples.empty()) run.last = statuses.samples.back();
  run.replan_requests = nmpc.counters().replan_requests;
  return run;
}

TEST(NmpcComponent, ReplanRequestWhenTheReferenceIsOutOfReach) {
  // A reference 3 m away that starts now: the prediction cannot get within 1 m of it.
  const StandingVehicleRun run = fly_standing_vehicle(
      NmpcComponentConfig{}, [](TimeNs now) { return straight_path(9, {3, 0, 1}, {5, 0, 1}, 1.0, 1.0, now); },
      box({-1, -1, 0}, {6, 1, 2}));
  const msg::NmpcStatus& s = run.last;
  const Eigen::Vector3d ref = path_at(run.path, s.header().stamp_ns());
  EXPECT_EQ(s.path_id(), 9u);
  EXPECT_TRUE(s.replan_request());
  EXPECT_NE(s.reason().find("from the reference at stage"), std::string::npos) << s.reason();
  EXPECT_NEAR(s.tracking_error(), (ref - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
  EXPECT_GT(s.tracking_error(), 3.0);
  EXPECT_GE(run.replan_requests, 1u);
}

// A reference that runs away at `speed` from the standing vehicle, with the reachable set
// at its maximum bound (no force estimate yet): the status of the last cycle.
msg::NmpcStatus status_with_reference_ahead(double speed, bool covers_tube) {
  NmpcComponentConfig config;
  config.replan_distance_covers_tube = covers_tube;
  return fly_standing_vehicle(
             config, [speed](TimeNs now) { return straight_path(9, {0, 0, 1}, {12, 0, 1}, speed, 20.0, now); },
             box({-1, -2, 0}, {13, 2, 2}))
      .last;
}

TEST(NmpcComponent, ALagTheReachableSetExplainsAsksForNoReplan) {
  // At 2.1 m/s the prediction ends 1.0-1.5 m behind: within 1 m + the ~0.56 m the
  // reachable set explains at stage 20, beyond the 1 m alone.
  const msg::NmpcStatus covered = status_with_reference_ahead(2.1, true);
  const msg::NmpcStatus plain = status_with_reference_ahead(2.1, false);
  EXPECT_FALSE(covered.replan_request()) << covered.reason();
  ASSERT_TRUE(plain.replan_request());
  EXPECT_NE(plain.reason().find("at stage 20 (> 1.00 m)"), std::string::npos) << plain.reason();
  // Far beyond the tube: requested either way, the reason says what the tube explained.
  const msg::NmpcStatus far = status_with_reference_ahead(3.0, true);
  ASSERT_TRUE(far.replan_request());
  EXPECT_NE(far.reason().find("its reachable set explains)"), std::string::npos) << far.reason();
}

// ---- never unconstrained (issues 16 and 20) ------------------------------------------

// Worst margin of the body (radius r) to the inside of the box [lo, hi] over the truth
// samples from t_from on.
double worst_box_margin(const std::vector<msg::GroundTruth>& truth, const Eigen::Vector3d& lo,
                        const Eigen::Vector3d& hi, TimeNs t_from, double r) {
  double worst = std::numeric_limits<double>::infinity();
  for (const auto& g : truth) {
    if (g.header().stamp_ns() < t_from) continue;
    const Eigen::Vector3d p = vec(g.position());
    worst = std::min({worst, (p - lo).minCoeff() - r, (hi - p).minCoeff() - r});
  }
  return worst;
}

TEST(NmpcComponent, APathWithoutACorridorIsNotFlownFromRest) {
  Loop loop(scenario("hover.yaml"));
  const Eigen::Vector3d start = loop.sim.simulator().scenario().start_position;
  loop.bus.run_until(500 * kNsPerMs);
  loop.path_pub.publish(straight_path(1, start, start + Eigen::Vector3d(3, 0, 0), 1.0, 1.0, loop.bus.now()));
  loop.bus.run_until(3 * kNsPerSec);
  double worst = 0;
  for (const auto& g : loop.truth.samples) worst = std::max(worst, (vec(g.position()) - start).norm());
  EXPECT_LT(worst, 0.05) << "m from the start: the vehicle moved without constraints";
  const auto& st = loop.statuses.samples.back();
  EXPECT_EQ(st.health(), msg::NMPC_DEGRADED);
  EXPECT_EQ(st.constraint_source(), msg::CONSTRAINT_NONE);
  EXPECT_NE(st.reason().find("braking to a hold: no corridor for path 1 yet"), std::string::npos) << st.reason();
  EXPECT_TRUE(st.braking());
  EXPECT_EQ(st.brake_events(), 1u);
}

TEST(NmpcComponent, StrayAndInvalidCorridorsAreNotAdopted) {
  Loop loop(scenario("hover.yaml"));
  const Eigen::Vector3d a(0, 0, 1.2), b(4, 0, 1.2);
  const msg::ReferencePath path = straight_path(3, a, b, 1.0, 1.0, kNsPerSec);
  const Eigen::Vector3d lo(-1.0, -0.6, 0.7), hi(5.0, 0.6, 1.8);
  loop.bus.run_until(kNsPerSec - 100 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(one_box_corridor(path, box(lo, hi)));
  loop.bus.run_until(2 * kNsPerSec);
  // While it flies: a corridor of an earlier path (stray / a restarted corridor process's
  // stale one), an empty one for a path not known yet, one with normals of 1e6, one with
  // 0 halfspaces, one whose polytope does not hold the path. None may replace the box.
  msg::ReferencePath old_path = straight_path(2, a, b, 1.0, 1.0, kNsPerSec);
  loop.corridor_pub.publish(one_box_corridor(old_path, box({-9, -9, -9}, {9, 9, 9})));
  msg::Corridor huge = one_box_corridor(path, box(lo, hi));
  for (auto& h : huge.polytopes()[0].halfspaces()) h.normal(msgs::to_msg(Eigen::Vector3d(1e6 * vec(h.normal()))));
  loop.corridor_pub.publish(huge);
  msg::Corridor none = one_box_corridor(path, msg::Polytope{});
  loop.corridor_pub.publish(none);
  loop.bus.run_until(2500 * kNsPerMs);
  const NmpcCounters& c = loop.nmpc.counters();
  EXPECT_EQ(c.rejected_corridors, 3u);
  // The current path's corridor was refused (invalid): braking inside the box.
  const auto& st = loop.statuses.samples.back();
  EXPECT_EQ(st.health(), msg::NMPC_DEGRADED);
  EXPECT_EQ(st.constraint_source(), msg::CONSTRAINT_PREVIOUS_CORRIDOR);
  EXPECT_NE(st.reason().find("braking to a hold"), std::string::npos) << st.reason();
  loop.bus.run_until(5 * kNsPerSec);
  EXPECT_GE(worst_box_margin(loop.truth.samples, lo, hi, kNsPerSec, 0.22), 0.0);
  EXPECT_LT(vec(loop.truth.samples.back().velocity()).norm(), 0.1) << "braked to a hold";
  EXPECT_EQ(c.brake_events, 1u);
  // A valid corridor for the path again: tracking resumes to the end; the same path
  // delivered again keeps it.
  loop.corridor_pub.publish(one_box_corridor(path, box(lo, hi)));
  loop.bus.run_for(100 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.bus.run_until(path.samples().back().t_ns() + 4 * kNsPerSec);
  EXPECT_EQ(c.brake_events, 1u) << "a re-delivered path keeps its corridor";
  EXPECT_EQ(loop.statuses.samples.back().health(), msg::NMPC_OK) << loop.statuses.samples.back().reason();
  EXPECT_LT((vec(loop.truth.samples.back().position()) - b).norm(), 0.1);
  EXPECT_GE(worst_box_margin(loop.truth.samples, lo, hi, kNsPerSec, 0.22), 0.0);
}

TEST(NmpcComponent, ANewPathFliesInsideThePreviousPolytopesUntilItsCorridorComes) {
  Loop loop(scenario("hover.yaml"));
  const Eigen::Vector3d a(0, 0, 1.2), b(6, 0, 1.2);
  const msg::ReferencePath path = straight_path(1, a, b, 1.5, 1.5, 500 * kNsPerMs);
  const Eigen::Vector3d lo(-1.0, -0.6, 0.7), hi(7.0, 0.6, 1.8);
  loop.bus.run_until(400 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(one_box_corridor(path, box(lo, hi)));
  loop.bus.run_until(2500 * kNsPerMs);
  // A new path that turns out of the box at once (toward y = 3); its corridor never comes.
  const Eigen::Vector3d p_now = vec(loop.truth.samples.back().position());
  const msg::ReferencePath turn = straight_path(2, p_now, p_now + Eigen::Vector3d(0.5, 3, 0), 1.5, 3.0, loop.bus.now());
  loop.path_pub.publish(turn);
  loop.bus.run_until(2600 * kNsPerMs);
  EXPECT_EQ(loop.statuses.samples.back().constraint_source(), msg::CONSTRAINT_PREVIOUS_CORRIDOR);
  EXPECT_EQ(loop.statuses.samples.back().health(), msg::NMPC_DEGRADED);
  loop.bus.run_until(6 * kNsPerSec);
  EXPECT_GE(worst_box_margin(loop.truth.samples, lo, hi, 0, 0.22), -0.02) << "left the last valid polytope";
  const auto& st = loop.statuses.samples.back();
  EXPECT_NE(st.reason().find("braking to a hold: no corridor for path 2 within 0.30 s"), std::string::npos)
      << st.reason();
  EXPECT_GT(st.corridor_fallbacks(), 50u);
  EXPECT_EQ(st.brake_events(), 1u);
  EXPECT_LT(vec(loop.truth.samples.back().velocity()).norm(), 0.1);
  EXPECT_FALSE(loop.sim.finished());
}

TEST(NmpcComponent, AForceOutsideTheEnvelopeIsRefusedAndNotFlownAgainst) {
  Loop loop(scenario("hover.yaml"));
  const Eigen::Vector3d start = loop.sim.simulator().scenario().start_position;
  int sent = 0;
  loop.bus.timer(50 * kNsPerMs, [&] {
    if (loop.bus.now() < 500 * kNsPerMs) return;
    msg::ExternalForce f;
    f.header(msgs::make_header(loop.bus.now(), static_cast<uint32_t>(sent++), "world"));
    f.force(msgs::to_msg(Eigen::Vector3d(0, 0, 1e6)));
    f.nominal_force(f.force());
    f.nominal_valid(true);
    f.valid(true);
    f.status(msg::ESTIMATE_OK);
    loop.force_pub.publish(f);
  });
  loop.bus.run_until(3 * kNsPerSec);
  double worst = 0;
  for (const auto& g : loop.truth.samples) worst = std::max(worst, (vec(g.position()) - start).norm());
  EXPECT_LT(worst, 0.03);
  EXPECT_EQ(loop.nmpc.counters().rejected_forces, static_cast<uint64_t>(sent));
  const auto& st = loop.statuses.samples.back();
  EXPECT_EQ(st.health(), msg::NMPC_DEGRADED);
  EXPECT_NE(st.reason().find("outside the physical envelope +-9.81"), std::string::npos) << st.reason();
  // The force is unknown: the reachable set covers the most it may.
  EXPECT_EQ(vec(st.disturbance_bound()), Eigen::Vector3d::Constant(1.5));
}

// A valid estimate with statistics (sigma 0.1 m/s^2 per axis).
msg::ExternalForce estimate(TimeNs t, const Eigen::Vector3d& force, const Eigen::Vector3d& nominal,
                            const Eigen::Vector3d& residual_bound) {
  msg::ExternalForce f;
  f.header(msgs::make_header(t, 0, "world"));
  f.force(msgs::to_msg(force));
  f.nominal_force(msgs::to_msg(nominal));
  f.residual_bound(msgs::to_msg(residual_bound));
  f.nominal_valid(true);
  f.valid(true);
  f.status(msg::ESTIMATE_OK);
  f.sigma(msgs::to_msg(Eigen::Vector3d::Constant(0.1)));
  return f;
}

TEST(NmpcComponent, TheReachableSetUsesThePublishedResidualBound) {
  const auto final_status = [](const Eigen::Vector3d& residual, std::array<double, 6>* q_end) {
    Loop loop(scenario("hover.yaml"));
    loop.bus.timer(50 * kNsPerMs, [&] {
      // The nominal is inside the dead band.
      loop.force_pub.publish(estimate(loop.bus.now(), {0.0, 0.7, 0.0}, {0.0, 0.2, 0.0}, residual));
    });
    loop.bus.run_until(2 * kNsPerSec);
    *q_end = loop.predictions.samples.back().stages().back().safe_ellipsoid();
    return loop.statuses.samples.back();
  };
  std::array<double, 6> q_small{}, q_large{};
  const msg::NmpcStatus small = final_status({0.1, 0.1, 0.1}, &q_small);
  const msg::NmpcStatus large = final_status({1.0, 0.2, 4.0}, &q_large);
  // Clamped to [0.3, 1.5]; y carries the 0.2 m/s^2 the dead band left out of the model.
  EXPECT_TRUE(vec(small.disturbance_bound()).isApprox(Eigen::Vector3d(0.3, 0.3, 0.3), 1e-12))
      << vec(small.disturbance_bound()).transpose();
  EXPECT_TRUE(vec(large.disturbance_bound()).isApprox(Eigen::Vector3d(1.0, 0.4, 1.5), 1e-12))
      << vec(large.disturbance_bound()).transpose();
  EXPECT_EQ(small.health(), msg::NMPC_IDLE) << small.reason();
  // The safe ellipsoid at the horizon's end grows with the bound on each axis.
  EXPECT_GT(q_large[0], 2.0 * q_small[0]);  // xx
  EXPECT_GT(q_large[5], 3.0 * q_small[5]);  // zz
}

// A force estimate the gate refuses (a jump beyond its uncertainty) leaves the force in
// doubt: the reachable set covers the most the bound allows until estimates are accepted
// again (here: once the jump has persisted as a step).
TEST(NmpcComponent, WhileForcesAreRefusedTheReachableSetUsesItsMaximumBound) {
  Loop loop(scenario("hover.yaml"));
  double force_y = 0.0;
  loop.bus.timer(50 * kNsPerMs, [&] {
    const Eigen::Vector3d force(0.0, force_y, 0.0);
    loop.force_pub.publish(estimate(loop.bus.now(), force, force, Eigen::Vector3d::Constant(0.1)));
  });
  loop.bus.run_until(1000 * kNsPerMs);
  ASSERT_FALSE(loop.statuses.samples.empty());
  EXPECT_TRUE(vec(loop.statuses.samples.back().disturbance_bound()).isApprox(Eigen::Vector3d::Constant(0.3), 1e-12));
  force_y = 3.6;  // beyond the gate's 3 m/s^2 jump floor: refused until it persists
  loop.bus.run_until(1110 * kNsPerMs);
  EXPECT_GE(loop.statuses.samples.back().refused_forces(), 1u);
  EXPECT_TRUE(vec(loop.statuses.samples.back().disturbance_bound()).isApprox(Eigen::Vector3d::Constant(1.5), 1e-12))
      << vec(loop.statuses.samples.back().disturbance_bound()).transpose();
  loop.bus.run_until(2000 * kNsPerMs);  // confirmed as a step and accepted
  EXPECT_TRUE(vec(loop.statuses.samples.back().disturbance_bound()).isApprox(Eigen::Vector3d::Constant(0.3), 1e-12))
      << vec(loop.statuses.samples.back().disturbance_bound()).transpose();
}

// An estimate outside nominal +- bound (a force step before the statistics confirm it):
// the model force moves to the band's edge, so the reachable set covers the rest, instead
// of the lagging nominal leaving a force error beyond anything it covers.
double commanded_side_acceleration(bool nominal_within_bound, double model_force_band) {
  NmpcComponentConfig config;
  config.nominal_within_bound = nominal_within_bound;
  config.model_force_band = model_force_band;
  Loop loop(scenario("hover.yaml"), config);
  loop.bus.timer(50 * kNsPerMs, [&] {
    if (loop.bus.now() < 500 * kNsPerMs) return;
    // Estimated 2 m/s^2 on y, nominal still 0 (dead band), residual bound 0.1 -> 0.3.
    loop.force_pub.publish(estimate(loop.bus.now(), {0, 2.0, 0}, {0, 0, 0}, Eigen::Vector3d::Constant(0.1)));
  });
  loop.bus.run_until(900 * kNsPerMs);
  EXPECT_FALSE(loop.setpoints.samples.empty());
  return loop.setpoints.samples.empty() ? 0.0 : loop.setpoints.samples.back().acceleration().y();
}

TEST(NmpcComponent, AnEstimateOutsideTheBoundMovesTheModelForceToTheBandsEdge) {
  const double within = commanded_side_acceleration(true, 1.0);
  const double lagging = commanded_side_acceleration(false, 1.0);
  std::printf("commanded a_y after 0.4 s: %.2f m/s^2 (model force at the band's edge, 1.7), %.2f (nominal 0)\n",
              within, lagging);
  EXPECT_LT(within, -1.0);               // countering most of the 1.7 m/s^2
  EXPECT_GT(lagging, -0.3);              // the nominal alone: nothing to counter
}

// model_force_band: the band is that fraction of the bound (0.3 here), so the model force
// is 2 - 0.3 band: 2.0 (the estimate itself) at 0, 1.85 at 0.5, 1.7 at 1.
TEST(NmpcComponent, TheModelForceBandSetsHowCloselyTheModelFollowsTheEstimate) {
  const double at0 = commanded_side_acceleration(true, 0.0);
  const double at5 = commanded_side_acceleration(true, 0.5);
  const double at1 = commanded_side_acceleration(true, 1.0);
  std::printf("commanded a_y after 0.4 s: %.3f (band 0), %.3f (0.5), %.3f (1) m/s^2\n", at0, at5, at1);
  EXPECT_LT(at0, at5 - 0.02);
  EXPECT_LT(at5, at1 - 0.02);
  // The command scales with the model force: the steps are about equal (0.15 m/s^2 each).
  EXPECT_NEAR((at5 - at0) / (at1 - at5), 1.0, 0.3);
}

std::vector<double> setpoint_trace() {
  Loop loop(scenario("hover.yaml"));
  const msg::ReferencePath path = straight_path(2, {0, 0, 1.2}, {1.5, 0.5, 1.4}, 1.0, 1.0, 300 * kNsPerMs);
  loop.bus.run_until(200 * kNsPerMs);
  loop.path_pub.publish(path);
  loop.corridor_pub.publish(one_box_corridor(path, box({-1, -1, 0.5}, {3, 1.5, 2})));
  loop.bus.run_until(2500 * kNsPerMs);
  std::vector<double> trace;
  for (const auto& sp : loop.setpoints.samples) {
    trace.push_back(static_cast<double>(sp.header().stamp_ns()));
    for (const auto& v : {sp.position(), sp.velocity(), sp.acceleration()})
      for (double x : {v.x(), v.y(), v.z()}) trace.push_back(x);
    trace.push_back(sp.yaw());
    trace.push_back(sp.thrust());
  }
  return trace;
}

TEST(NmpcComponent, TwoRunsGiveIdenticalSetpoints) {
  const auto a = setpoint_trace();
  const auto b = setpoint_trace();
  ASSERT_GT(a.size(), 200u * 12u);
  EXPECT_EQ(a, b);
}

// The sim's autopilot at hover given a 2 m/s^2 step of feed-forward acceleration along x
// (setpoints that move with it, so its position / velocity feedback stays near zero):
// the time until the vehicle's own acceleration reaches 63 % of the step (its attitude
// and rotor response, which the NMPC's model, taking Euler rates as inputs, does not have).
double autopilot_acceleration_rise_s() {
  const sim::VehicleParams vehicle;
  const sim::Quadrotor quad(vehicle, 0.0);
  sim::Autopilot pilot(sim::AutopilotParams{}, vehicle, Eigen::Vector3d(0, 0, 1), 0.0);
  sim::QuadrotorState x;
  x.p << 0, 0, 1;
  const double hover = std::sqrt(vehicle.mass_kg * 9.81 / (4 * vehicle.thrust_coefficient));
  x.rotor_speeds.setConstant(hover);
  const double dt = 0.0025, step_at = 0.5, a = 2.0;
  Eigen::Vector3d v_prev = x.v;
  double rise = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 800; ++i) {
    const double t = i * dt;
    sim::Setpoint sp;
    sp.stamp = from_sec(t);
    const double tau = std::max(0.0, t - step_at);
    sp.position << 0.5 * a * tau * tau, 0, 1;
    sp.velocity << a * tau, 0, 0;
    sp.acceleration << (t >= step_at ? a : 0.0), 0, 0;
    pilot.accept(sp, from_sec(t));
    const sim::AutopilotOutput out = pilot.update(x, from_sec(t), dt);
    quad.step(&x, out.rotor_speed_cmd, dt, [](const Eigen::Vector3d&, double) { return Eigen::Vector3d::Zero(); });
    const double ax = (x.v.x() - v_prev.x()) / dt;
    v_prev = x.v;
    if (t >= step_at && ax >= 0.63 * a) return t + dt - step_at;
  }
  return rise;
}

TEST(NmpcComponentConfig, TheSetpointLeadMatchesTheAutopilotsMeasuredResponse) {
  // setpoint_lead_s takes the setpoint's acceleration and attitude that far ahead in the
  // prediction, to make up for that response: at least the measured rise time, at most
  // 0.1 s more (the step overshoots; the Table I sweep in docs/results.md picked the
  // lead within that band). Retuning the autopilot moves the band.
  const double rise = autopilot_acceleration_rise_s();
  const double lead = NmpcComponentConfig{}.setpoint_lead_s;
  std::printf("autopilot: acceleration at 63 %% of a step after %.3f s; setpoint_lead_s %.3f s\n", rise, lead);
  EXPECT_GT(rise, 0.05);
  EXPECT_GE(lead, rise - 0.01);
  EXPECT_LE(lead, rise + 0.1);
}

TEST(NmpcComponent, RejectsABadConfigAtConstruction) {
  LockstepBus bus;
  NmpcComponentConfig c;
  c.setpoint_rate_hz = 5;
  try {
    NmpcComponent nmpc(bus, c);
    FAIL() << "constructed with a bad config";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("component.setpoint_rate_hz = 5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gust::nmpc
