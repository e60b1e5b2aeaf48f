#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "gust/sim/simulator.hpp"

namespace gust::sim {
namespace {

// Open space: no obstacles, still air; the test appends what it needs.
const std::string kOpen = R"(
name: open
seed: 4
time_limit_s: 100
world: {min: [-20, -20, -1], max: [20, 20, 6]}
start: {position: [0, 0, 1.5]}
)";

Scenario open_scenario(const std::string& extra = "", std::optional<uint64_t> seed = {}) {
  return load_scenario_string(kOpen + extra, "open.yaml", seed);
}

// Straight-line reference from a to b at `speed`, starting at t0 (s).
Setpoint line_setpoint(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double speed,
                       double t0, TimeNs t) {
  Setpoint sp;
  sp.stamp = t;
  const double len = (b - a).norm();
  const double s = std::clamp((to_sec(t) - t0) * speed, 0.0, len);
  const Eigen::Vector3d dir = (b - a) / len;
  sp.position = a + s * dir;
  sp.velocity = (s > 0 && s < len) ? Eigen::Vector3d(speed * dir) : Eigen::Vector3d::Zero();
  sp.yaw = 0;
  return sp;
}

// Runs the sim with setpoints at 100 Hz from `ref` (or none), advancing in 2.5 ms chunks.
template <class Ref>
std::vector<GroundTruthSample> fly(Simulator* sim, double duration_s, const Ref& ref,
                                   SimOutputs* all = nullptr) {
  std::vector<GroundTruthSample> truth;
  const TimeNs end = from_sec(duration_s);
  const TimeNs chunk = 2'500'000;
  for (TimeNs t = sim->time(); t < end;) {
    if (t % (10 * kNsPerMs) == 0) {
      if (auto sp = ref(t)) sim->set_setpoint(*sp, t);
    }
    t += chunk;
    sim->advance_to(t);
    SimOutputs out = sim->take_outputs();
    truth.insert(truth.end(), out.ground_truth.begin(), out.ground_truth.end());
    if (all) {
      auto cat = [](auto* to, const auto& from) { to->insert(to->end(), from.begin(), from.end()); };
      cat(&all->imu, out.imu);
      cat(&all->rotor_speeds, out.rotor_speeds);
      cat(&all->poses, out.poses);
      cat(&all->depth, out.depth);
      cat(&all->events, out.events);
    }
  }
  return truth;
}
auto no_setpoints = [](TimeNs) { return std::optional<Setpoint>{}; };

bool has_event(const SimOutputs& o, SimEvent::Kind k) {
  for (const auto& e : o.events)
    if (e.kind == k) return true;
  return false;
}

TEST(Simulator, HoversWithin5cmFor10sWithoutWind) {
  Simulator sim(load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/hover.yaml"));
  const Eigen::Vector3d start = sim.scenario().start_position;
  const auto truth = fly(&sim, 10.0, no_setpoints);
  ASSERT_EQ(truth.size(), 1001u);  // 100 Hz, stamps 0 .. 10 s
  double worst = 0, worst_tilt = 0;
  for (const auto& g : truth) {
    worst = std::max(worst, (g.position - start).norm());
    worst_tilt = std::max(worst_tilt, std::acos(std::clamp(g.orientation.toRotationMatrix()(2, 2), -1.0, 1.0)));
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(worst_tilt, 0.01);
  EXPECT_FALSE(sim.summary().collision);
  // Hover: the commanded acceleration (excluding gravity) is ~0, so the cost is ~0.
  EXPECT_LT(sim.summary().control_cost, 1e-3);
}

TEST(Simulator, ImuReadsPlusGAlongBodyZAtHover) {
  Simulator sim(load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/hover.yaml"));
  SimOutputs all;
  fly(&sim, 5.0, no_setpoints, &all);
  ASSERT_EQ(all.imu.size(), 2001u);  // 400 Hz
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
  double var_z = 0;
  for (const auto& s : all.imu) {
    mean += s.accel;
    gyro += s.gyro;
  }
  mean /= all.imu.size();
  gyro /= all.imu.size();
  for (const auto& s : all.imu) var_z += std::pow(s.accel.z() - mean.z(), 2);
  const double sigma = std::sqrt(var_z / all.imu.size());
  // Per-sample sigma of the default IMU: 0.004 * sqrt(400) = 0.08 m/s^2.
  EXPECT_NEAR(sigma, 0.08, 0.01);
  // Mean within the noise of the mean plus the bias walk over 5 s (0.006 * sqrt(5) ~ 0.013).
  EXPECT_NEAR(mean.z(), kGravity, 0.04);
  EXPECT_NEAR(mean.x(), 0.0, 0.04);
  EXPECT_NEAR(mean.y(), 0.0, 0.04);
  EXPECT_LT(gyro.norm(), 0.01);
}

TEST(Simulator, ObserverHoldsMuchSmallerSteadyErrorInAZone) {
  const std::string zone = R"(
forces:
  zones:
    - {name: wind, min: [-10, -10, -1], max: [10, 10, 6], force: [0, 2.0, 0], ramp_s: 0.5}
sensors: {depth: {enabled: false}}
)";
  auto steady_error = [&](bool observer) {
    Scenario s = open_scenario(zone + "autopilot: {observer: " + (observer ? "true" : "false") + "}\n");
    Simulator sim(s);
    const auto truth = fly(&sim, 8.0, no_setpoints);
    double sum = 0;
    int n = 0;
    for (const auto& g : truth)
      if (to_sec(g.stamp) >= 6.0) {
        sum += (g.position - s.start_position).norm();
        ++n;
      }
    return sum / n;
  };
  const double plain = steady_error(false);
  const double observer = steady_error(true);
  std::printf("steady error in a 2 m/s^2 zone: plain %.4f m, observer %.4f m\n", plain, observer);
  // Plain: a = Kp e  ->  e = 2 / 6 = 0.33 m (drag does not act at rest).
  EXPECT_NEAR(plain, 2.0 / 6.0, 0.03);
  EXPECT_LT(observer, 0.3 * plain);
  EXPECT_LT(observer, 0.02);
}

TEST(Simulator, GroundTruthForceIsTheZoneForceInsideAndZeroOutside) {
  const std::string inside = R"(
forces:
  zones:
    - {name: z, min: [-2, -2, 0], max: [2, 2, 3], force: [0.5, -1.0, 0.25], ramp_s: 1.0}
sensors: {depth: {enabled: false}}
)";
  Simulator sim(open_scenario(inside));
  const auto truth = fly(&sim, 3.0, no_setpoints);
  for (const auto& g : truth) {
    const double ramp = std::min(1.0, to_sec(g.stamp) / 1.0);
    EXPECT_NEAR((g.external_force - ramp * Eigen::Vector3d(0.5, -1.0, 0.25)).norm(), 0.0, 1e-9)
        << "t = " << to_sec(g.stamp);
  }
  const std::string outside = R"(
forces:
  zones:
    - {name: z, min: [5, 5, 0], max: [8, 8, 3], force: [0.5, -1.0, 0.25]}
sensors: {depth: {enabled: false}}
)";
  Simulator sim2(open_scenario(outside));
  for (const auto& g : fly(&sim2, 2.0, no_setpoints)) EXPECT_EQ(g.external_force, Eigen::Vector3d::Zero());
}

TEST(Simulator, PayloadShowsAsMinus165AlongZAndThePlainAutopilotSags) {
  Scenario s = load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/payload.yaml");
  s.sensors.depth.enabled = false;
  Simulator sim(s);
  const auto truth = fly(&sim, 6.0, no_setpoints);
  const GroundTruthSample& g = truth.back();
  EXPECT_NEAR(g.external_force.z(), -0.19 * kGravity / 1.13, 0.01);
  EXPECT_NEAR(g.external_force.head<2>().norm(), 0.0, 1e-3);
  // Sag of the plain autopilot: e_z = 1.65 / kp_z (8).
  EXPECT_NEAR(s.start_position.z() - g.position.z(), 1.649 / 8.0, 0.02);
}

TEST(Simulator, SameSeedGivesBitIdenticalOutputsWhateverTheChunking) {
  Scenario s = load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/forest_wind.yaml");
  const Eigen::Vector3d a = s.start_position, b(5, 0.5, 1.5);
  auto ref = [&](TimeNs t) { return std::optional<Setpoint>(line_setpoint(a, b, 1.0, 0.5, t)); };
  auto run = [&](TimeNs chunk) {
    Simulator sim(s);
    SimOutputs all;
    for (TimeNs t = 0; t < from_sec(3.0);) {
      // Setpoints at 100 Hz, received exactly on the 10 ms grid.
      const TimeNs next = std::min(t + chunk, (t / (10 * kNsPerMs) + 1) * 10 * kNsPerMs);
      if (t % (10 * kNsPerMs) == 0) sim.set_setpoint(*ref(t), t);
      t = next;
      sim.advance_to(t);
      SimOutputs o = sim.take_outputs();
      all.ground_truth.insert(all.ground_truth.end(), o.ground_truth.begin(), o.ground_truth.end());
      all.imu.insert(all.imu.end(), o.imu.begin(), o.imu.end());
      all.depth.insert(all.depth.end(), o.depth.begin(), o.depth.end());
    }
    return all;
  };
  const SimOutputs x = run(2'500'000), y = run(7'300'000);
  ASSERT_EQ(x.ground_truth.size(), y.ground_truth.size());
  ASSERT_EQ(x.imu.size(), y.imu.size());
  ASSERT_EQ(x.depth.size(), y.depth.size());
  for (size_t i = 0; i < x.ground_truth.size(); ++i) {
    ASSERT_EQ(x.ground_truth[i].position, y.ground_truth[i].position) << i;
    ASSERT_EQ(x.ground_truth[i].orientation.coeffs(), y.ground_truth[i].orientation.coeffs()) << i;
  }
  for (size_t i = 0; i < x.imu.size(); ++i) ASSERT_EQ(x.imu[i].accel, y.imu[i].accel) << i;
  for (size_t i = 0; i < x.depth.size(); ++i) ASSERT_EQ(x.depth[i].points, y.depth[i].points) << i;
  // It moved, so the comparison is not between two hovering vehicles.
  EXPECT_GT((x.ground_truth.back().position - a).norm(), 1.5);

  // Another seed: other noise.
  Scenario s2 = load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/forest_wind.yaml", 12345);
  Simulator other(s2);
  other.advance_to(from_sec(0.1));
  Simulator same(s);
  same.advance_to(from_sec(0.1));
  EXPECT_NE(other.take_outputs().imu.back().accel, same.take_outputs().imu.back().accel);
}

TEST(Simulator, FlyingIntoABoxIsACollisionAndFreezesTheVehicle) {
  Simulator sim(open_scenario("obstacles: [{type: box, min: [3, -1, 0], max: [4, 1, 3]}]\n"
                              "sensors: {depth: {enabled: false}}\n"));
  const Eigen::Vector3d a(0, 0, 1.5), b(8, 0, 1.5);
  SimOutputs all;
  fly(&sim, 10.0, [&](TimeNs t) { return std::optional<Setpoint>(line_setpoint(a, b, 1.0, 0.0, t)); }, &all);
  ASSERT_TRUE(has_event(all, SimEvent::Kind::kCollision));
  const Summary s = sim.summary();
  EXPECT_TRUE(s.collision);
  EXPECT_FALSE(s.success);
  EXPECT_EQ(s.end_reason, "collision");
  // Stopped where the ellipsoid (r = 0.22) met the face x = 3.
  EXPECT_NEAR(sim.truth().position.x(), 3.0 - 0.22, 0.01);
  EXPECT_EQ(sim.truth().velocity, Eigen::Vector3d::Zero());
  EXPECT_LE(s.min_clearance_m, 0.0);
  EXPECT_GT(s.min_clearance_m, -0.01);
  for (const auto& e : all.events) {
    if (e.kind == SimEvent::Kind::kFinished) {
      EXPECT_NE(e.summary_json.find("\"collision\":true"), std::string::npos);
    }
  }
}

TEST(Simulator, EndRunFinishesWithTheReasonOnce) {
  Simulator sim(open_scenario("sensors: {depth: {enabled: false}}\n"));
  sim.advance_to(from_sec(1.0));
  sim.take_outputs();
  sim.end_run("interrupted");
  const SimOutputs out = sim.take_outputs();
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, SimEvent::Kind::kFinished);
  EXPECT_EQ(out.events[0].description, "interrupted");
  EXPECT_NE(out.events[0].summary_json.find("\"end_reason\":\"interrupted\""), std::string::npos);
  EXPECT_NE(out.events[0].summary_json.find("\"success\":false"), std::string::npos);
  EXPECT_TRUE(sim.finished());
  EXPECT_EQ(sim.summary().end_reason, "interrupted");
  EXPECT_NEAR(sim.summary().sim_time_s, 1.0, 0.01);
  // Once ended, nothing more.
  sim.end_run("again");
  EXPECT_TRUE(sim.take_outputs().events.empty());
  EXPECT_EQ(sim.summary().end_reason, "interrupted");
}

TEST(Simulator, LeavingTheWorldIsACollision) {
  Simulator sim(open_scenario("sensors: {depth: {enabled: false}}\n"));
  const Eigen::Vector3d a(0, 0, 1.5), b(0, 0, 8);
  SimOutputs all;
  fly(&sim, 8.0, [&](TimeNs t) { return std::optional<Setpoint>(line_setpoint(a, b, 1.5, 0.0, t)); }, &all);
  EXPECT_TRUE(sim.summary().collision);
  EXPECT_NEAR(sim.truth().position.z(), 6.0, 0.01);
}

TEST(Simulator, GoalReachedEndsTheRunWithMetrics) {
  Simulator sim(open_scenario("goals: [{position: [6, 0, 1.5]}, {position: [6, 3, 1.5]}]\n"
                              "sensors: {depth: {enabled: false}}\n"));
  const Eigen::Vector3d a(0, 0, 1.5), b(6, 0, 1.5), c(6, 3, 1.5);
  auto ref = [&](TimeNs t) {
    return std::optional<Setpoint>(to_sec(t) < 8.0 ? line_setpoint(a, b, 1.0, 0.0, t)
                                                   : line_setpoint(b, c, 1.0, 8.0, t));
  };
  SimOutputs all;
  const auto truth = fly(&sim, 14.0, ref, &all);
  std::vector<int> reached;
  for (const auto& e : all.events)
    if (e.kind == SimEvent::Kind::kGoalReached) reached.push_back(e.goal_index);
  EXPECT_EQ(reached, (std::vector<int>{0, 1}));
  const Summary s = sim.summary();
  EXPECT_TRUE(s.success);
  EXPECT_EQ(s.end_reason, "goal_reached");
  // The second goal is reached ~0.3 m before the end of its 3 m leg that starts at 8 s.
  EXPECT_GT(s.time_to_goal_s, 10.4);
  EXPECT_LT(s.time_to_goal_s, 11.3);
  // Path length: at least the straight legs; the same as summed from the 100 Hz truth.
  double len = 0;
  for (size_t i = 1; i < truth.size() && to_sec(truth[i].stamp) <= s.time_to_goal_s; ++i)
    len += (truth[i].position - truth[i - 1].position).norm();
  EXPECT_GT(s.path_length_m, 6.0 + 2.7);
  EXPECT_NEAR(s.path_length_m, len, 0.02);
  EXPECT_GT(s.max_tracking_error_m, 0.01);
  EXPECT_LT(s.max_tracking_error_m, 0.5);
  EXPECT_GT(s.control_cost, 0.01);
  const std::string j = s.to_json();
  for (const char* key : {"\"success\":true", "\"time_to_goal_s\":", "\"path_length_m\":",
                          "\"min_clearance_m\":", "\"control_cost\":", "\"max_tracking_error_m\":"})
    EXPECT_NE(j.find(key), std::string::npos) << key << " in " << j;
}

TEST(Simulator, HoldsThenLandsAsCommanded) {
  Simulator sim(open_scenario("sensors: {depth: {enabled: false}}\n"));
  const Eigen::Vector3d a(0, 0, 1.5), b(10, 0, 1.5);
  SimOutputs all;
  // Setpoints for 2 s (moving at 1 m/s), then silence: no timeout of its own.
  fly(&sim, 2.0, [&](TimeNs t) { return std::optional<Setpoint>(line_setpoint(a, b, 1.0, 0.0, t)); }, &all);
  EXPECT_EQ(sim.last_command().mode, AutopilotMode::kTracking);
  sim.command_hold(from_sec(2.5), "test hold");
  fly(&sim, 4.5, no_setpoints, &all);
  EXPECT_EQ(sim.last_command().mode, AutopilotMode::kHold);
  // Held where the extrapolated reference stopped, 0.2 s after the last setpoint (~1.99 + 0.2 m).
  EXPECT_NEAR(sim.truth().position.x(), 2.19, 0.05);
  EXPECT_NEAR(sim.truth().velocity.norm(), 0.0, 0.02);
  // Landing descends at 0.5 m/s to touchdown.
  sim.command_land(from_sec(4.5), "test land");
  fly(&sim, 12.0, no_setpoints, &all);
  EXPECT_EQ(sim.last_command().mode, AutopilotMode::kLanded);
  EXPECT_TRUE(sim.landed());
  EXPECT_FALSE(has_event(all, SimEvent::Kind::kCollision));
  EXPECT_EQ(sim.summary().end_reason, "landed");
  EXPECT_NEAR(sim.truth().position.z(), 0.13, 0.02);
  // The commands' events, at the first physics step at or after their time.
  std::vector<std::pair<SimEvent::Kind, TimeNs>> failsafe;
  for (const auto& e : all.events)
    if (e.kind == SimEvent::Kind::kFailsafeHold || e.kind == SimEvent::Kind::kFailsafeLand)
      failsafe.emplace_back(e.kind, e.stamp);
  const std::vector<std::pair<SimEvent::Kind, TimeNs>> expected{{SimEvent::Kind::kFailsafeHold, from_sec(2.5)},
                                                                {SimEvent::Kind::kFailsafeLand, from_sec(4.5)}};
  EXPECT_EQ(failsafe, expected);
}

TEST(Simulator, PoseLatencyDelaysAvailabilityNotTheStamp) {
  Simulator sim(open_scenario("sensors: {depth: {enabled: false}, pose: {latency_s: 0.03}}\n"));
  sim.advance_to(from_sec(0.06));
  SimOutputs o = sim.take_outputs();
  // Captured at 0 and 0.05 s; only the first is available by 0.06 s.
  ASSERT_EQ(o.poses.size(), 1u);
  EXPECT_EQ(o.poses[0].stamp, 0);
  EXPECT_EQ(o.poses[0].available, from_sec(0.03));
  sim.advance_to(from_sec(0.08));
  o = sim.take_outputs();
  ASSERT_EQ(o.poses.size(), 1u);
  EXPECT_EQ(o.poses[0].stamp, from_sec(0.05));
  EXPECT_NEAR((o.poses[0].position - sim.scenario().start_position).norm(), 0.0, 0.06);
}

TEST(Simulator, DepthCloudSeesAWallAtItsDistance) {
  Scenario s = open_scenario("obstacles: [{type: wall, from: [3, -5], to: [3, 5], thickness: 0.2, height: 4}]\n");
  s.world.ground = false;  // only the wall
  Simulator sim(s);
  sim.advance_to(from_sec(0.2));
  const SimOutputs o = sim.take_outputs();
  ASSERT_EQ(o.depth.size(), 4u);  // 0, 1/15, 2/15, 3/15 s
  const DepthCloud& c = o.depth.back();
  // The camera is 0.1 m ahead of the centre; the wall face is at x = 2.9.
  const double expect = 2.9 - c.sensor_position.x();
  EXPECT_NEAR(c.sensor_position.x(), 0.1, 1e-3);
  ASSERT_GT(c.points.size(), 10000u);  // the wall fills most of the view
  double mean = 0;
  for (const auto& p : c.points) {
    EXPECT_NEAR(p.x(), expect, 0.06);
    mean += p.x();
  }
  EXPECT_NEAR(mean / c.points.size(), expect, 0.005);
}

TEST(Simulator, SpeedSanity) {
  // Prints the realtime factor of forest_wind with depth; no timing assertion.
  Scenario s = load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/forest_wind.yaml");
  Simulator sim(s);
  const auto t0 = std::chrono::steady_clock::now();
  size_t clouds = 0;
  for (TimeNs t = 0; t < from_sec(3.0);) {
    t += 2'500'000;
    sim.advance_to(t);
    clouds += sim.take_outputs().depth.size();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("forest_wind 3 s: %.1fx real time, %zu clouds\n", 3.0 / wall, clouds);
  EXPECT_EQ(clouds, 46u);  // 15 Hz, stamps 0 .. 3 s
}

}  // namespace
}  // namespace gust::sim
