// SimComponent on a LockstepBus: rates, stamps, setpoint following, bad setpoints,
// determinism, the end of the run.
#include <gtest/gtest.h>

#include <cmath>

#include "gust/core/lockstep_bus.hpp"
#include "gust/sim/sim_component.hpp"

namespace gust::sim {
namespace {

Scenario hover(double time_limit_s = 20.0) {
  Scenario s = load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/hover.yaml");
  s.time_limit_s = time_limit_s;
  return s;
}

template <class T>
struct Recorder {
  std::vector<T> samples;
  Recorder(Bus& bus, const std::string& topic) {
    bus.subscribe<T>(topic, [this](const T& m) { samples.push_back(m); });
  }
};

TEST(SimComponent, PublishesEverySensorAtItsRateWithIncreasingStamps) {
  LockstepBus bus;
  SimComponent sim(bus, hover(), SimComponentConfig{});
  Recorder<msg::Imu> imu(bus, "imu");
  Recorder<msg::RotorSpeeds> rotors(bus, "rotor_speeds");
  Recorder<msg::PoseMeasurement> poses(bus, "pose_measurement");
  Recorder<msg::PointCloud> clouds(bus, "depth_points");
  Recorder<msg::GroundTruth> truth(bus, "ground_truth");
  bus.run_until(2 * kNsPerSec);
  EXPECT_NEAR(static_cast<double>(imu.samples.size()), 800, 2);
  EXPECT_NEAR(static_cast<double>(rotors.samples.size()), 200, 2);
  EXPECT_NEAR(static_cast<double>(poses.samples.size()), 40, 2);
  EXPECT_NEAR(static_cast<double>(clouds.samples.size()), 30, 2);
  EXPECT_NEAR(static_cast<double>(truth.samples.size()), 200, 2);
  for (size_t i = 1; i < imu.samples.size(); ++i) {
    EXPECT_EQ(imu.samples[i].header().stamp_ns() - imu.samples[i - 1].header().stamp_ns(), 2'500'000);
    EXPECT_EQ(imu.samples[i].header().seq(), imu.samples[i - 1].header().seq() + 1);
  }
  // Hover: specific force reads +g on body z.
  double az = 0;
  for (const auto& m : imu.samples) az += m.linear_acceleration().z();
  EXPECT_NEAR(az / imu.samples.size(), 9.81, 0.05);
  ASSERT_FALSE(clouds.samples.empty());
  const auto& c = clouds.samples.back();
  EXPECT_EQ(c.points().size() % 3, 0u);
  EXPECT_GT(c.points().size(), 300u) << "the camera sees the floor";
  EXPECT_NEAR(truth.samples.back().position().z(), 1.2, 0.05);
}

TEST(SimComponent, FollowsSetpointsAndRejectsNonFiniteOnes) {
  LockstepBus bus;
  SimComponent sim(bus, hover(), SimComponentConfig{});
  Recorder<msg::GroundTruth> truth(bus, "ground_truth");
  auto sp_pub = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");
  bool poison = false;
  bus.timer(10 * kNsPerMs, [&] {
    msg::TrajectorySetpoint sp;
    sp.header().stamp_ns(bus.now());
    sp.position().x(poison ? std::nan("") : 1.0);
    sp.position().z(1.5);
    sp.source_id("nmpc");
    sp_pub.publish(sp);
  });
  bus.run_until(6 * kNsPerSec);
  const auto& p = truth.samples.back().position();
  EXPECT_NEAR(p.x(), 1.0, 0.05);
  EXPECT_NEAR(p.z(), 1.5, 0.05);
  EXPECT_EQ(sim.rejected_setpoints(), 0u);
  poison = true;
  bus.run_until(7 * kNsPerSec);
  EXPECT_GE(sim.rejected_setpoints(), 90u);
  EXPECT_EQ(sim.guard().rejected(RejectReason::kNonFinite), sim.rejected_setpoints());
  // The autopilot holds: no NaN reached the vehicle.
  EXPECT_TRUE(std::isfinite(truth.samples.back().position().x()));
  EXPECT_NEAR(truth.samples.back().position().x(), 1.0, 0.1);
}

std::vector<double> truth_trace(uint64_t seed) {
  LockstepBus bus;
  Scenario s = load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/forest_wind.yaml", seed);
  SimComponent sim(bus, s, SimComponentConfig{});
  std::vector<double> trace;
  bus.subscribe<msg::GroundTruth>("ground_truth", [&](const msg::GroundTruth& m) {
    trace.push_back(m.position().x());
    trace.push_back(m.position().y());
    trace.push_back(m.external_force().y());
  });
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu& m) { trace.push_back(m.linear_acceleration().x()); });
  bus.run_until(3 * kNsPerSec);
  return trace;
}

TEST(SimComponent, SameSeedGivesAnIdenticalRun) {
  const auto a = truth_trace(5);
  const auto b = truth_trace(5);
  const auto c = truth_trace(6);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(SimComponent, ReportsTheEndOfTheRunWithTheSummary) {
  LockstepBus bus;
  std::optional<Summary> done;
  SimComponent sim(bus, hover(2.0), SimComponentConfig{}, [&](const Summary& s) {
    done = s;
    bus.stop();
  });
  std::vector<msg::SimEvent> events;
  bus.subscribe<msg::SimEvent>("sim_events", [&](const msg::SimEvent& e) { events.push_back(e); });
  bus.run_until(10 * kNsPerSec);
  ASSERT_TRUE(done.has_value());
  EXPECT_TRUE(done->success) << done->to_json();
  EXPECT_NEAR(to_sec(bus.now()), 2.0, 0.01);
  EXPECT_LT(done->max_tracking_error_m, 0.05);
  bus.run_until(bus.now() + kNsPerMs);  // deliver what was published at the end
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().kind(), msg::SIM_FINISHED);
  EXPECT_NE(events.back().summary_json().find("\"success\":true"), std::string::npos) << events.back().summary_json();
}

TEST(SimComponent, PublishesSimFinishedWhateverThePhaseOfItsTimer) {
  // The step that ends the run can land up to one physics step past the timer tick (in
  // real time the ticks fall anywhere): its FINISHED event still goes out.
  for (double rate : {400.0, 333.0, 301.0, 299.0, 97.0}) {
    SCOPED_TRACE("step_rate_hz " + std::to_string(rate));
    LockstepBus bus;
    SimComponentConfig config;
    config.step_rate_hz = rate;
    bool done = false;
    SimComponent sim(bus, hover(2.0), config, [&](const Summary&) {
      done = true;
      bus.stop();
    });
    std::vector<msg::SimEvent> events;
    bus.subscribe<msg::SimEvent>("sim_events", [&](const msg::SimEvent& e) { events.push_back(e); });
    bus.run_until(10 * kNsPerSec);
    ASSERT_TRUE(done);
    bus.run_until(bus.now() + kNsPerMs);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().kind(), msg::SIM_FINISHED);
    EXPECT_EQ(events.back().description(), "timeout");
  }
}


// A plausible setpoint from the accepted source: hold (x, 0, z).
msg::TrajectorySetpoint nmpc_setpoint(TimeNs stamp, double x, double z) {
  msg::TrajectorySetpoint sp;
  sp.header().stamp_ns(stamp);
  sp.position().x(x);
  sp.position().z(z);
  sp.source_id(msgs::kNmpcSetpointSource);
  return sp;
}

// Issue 20: a second trajectory_setpoint writer sending zeros next to the NMPC's stream.
// Before, the sim flew both streams and hit the ground about 2 s later.
TEST(SimComponent, IgnoresARoguePublisherOfZerosNextToTheCommandingStream) {
  LockstepBus bus;
  SimComponent sim(bus, hover(), SimComponentConfig{});
  Recorder<msg::GroundTruth> truth(bus, "ground_truth");
  Recorder<msg::SimEvent> events(bus, "sim_events");
  auto legit = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint",
                                                      AdvertiseOptions{{}, msgs::kNmpcSetpointStrength});
  auto rogue = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");  // strength 0, no source
  bus.timer(10 * kNsPerMs, [&] {
    legit.publish(nmpc_setpoint(bus.now(), 0.5, 1.5));
    rogue.publish(msg::TrajectorySetpoint{});  // all zeros
  });
  bus.run_until(8 * kNsPerSec);
  EXPECT_FALSE(sim.finished()) << sim.simulator().summary().to_json();
  EXPECT_FALSE(sim.simulator().summary().collision);
  EXPECT_NEAR(truth.samples.back().position().x(), 0.5, 0.05);
  EXPECT_NEAR(truth.samples.back().position().z(), 1.5, 0.05);
  double min_z = 1e9;
  for (const auto& m : truth.samples) min_z = std::min(min_z, m.position().z());
  EXPECT_GT(min_z, 1.15);
  // Exclusive ownership kept the rogue's samples from the sim altogether.
  EXPECT_EQ(bus.ownership_drops("trajectory_setpoint"), 800u);
  EXPECT_EQ(sim.rejected_setpoints(), 0u);
  for (const auto& e : events.samples)
    EXPECT_NE(e.kind(), msg::SIM_FAILSAFE_HOLD) << e.description();
}

// Without ownership (the rogue is the only writer, or the strongest), the guard still
// refuses it: zeros have no source, a stale stamp and a position under the geofence.
TEST(SimComponent, RejectsARogueStreamThatOwnsTheTopicAndFailsSafe) {
  LockstepBus bus;
  SimComponent sim(bus, hover(30.0), SimComponentConfig{});
  Recorder<msg::GroundTruth> truth(bus, "ground_truth");
  Recorder<msg::SimEvent> events(bus, "sim_events");
  auto legit = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint", AdvertiseOptions{{}, 10});
  auto rogue = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint", AdvertiseOptions{{}, 1000});
  bool legit_on = true, rogue_on = false;
  std::string rogue_source;
  bus.timer(10 * kNsPerMs, [&] {
    if (legit_on) legit.publish(nmpc_setpoint(bus.now(), 0.5, 1.5));
    msg::TrajectorySetpoint zeros;
    zeros.source_id(rogue_source);
    if (rogue_on) rogue.publish(zeros);
  });
  bus.run_until(3 * kNsPerSec);
  EXPECT_NEAR(truth.samples.back().position().x(), 0.5, 0.05);
  // The stronger rogue takes the topic (from its first sample at 3.01 s, after the legit
  // one of that tick): every sample of it is rejected, which is setpoint loss: hold at
  // 3.51 s, land 5 s later, down before the time limit, no collision.
  rogue_on = true;
  bus.run_until(6 * kNsPerSec);
  EXPECT_EQ(sim.guard().rejected(RejectReason::kWrongSource), 300u);
  EXPECT_EQ(sim.guard().state(), FailsafeState::kHold);
  EXPECT_NEAR(truth.samples.back().position().x(), 0.5, 0.05);
  EXPECT_NEAR(truth.samples.back().position().z(), 1.5, 0.05);
  rogue_source = "nmpc";  // the right name does not help: stale stamp (0)
  bus.run_until(7 * kNsPerSec);
  EXPECT_EQ(sim.guard().rejected(RejectReason::kStaleStamp), 100u);
  bus.run_until(20 * kNsPerSec);
  EXPECT_TRUE(sim.finished());
  const Summary s = sim.simulator().summary();
  EXPECT_EQ(s.end_reason, "landed") << s.to_json();
  EXPECT_FALSE(s.collision);
  std::vector<std::pair<msg::SimEventKind, TimeNs>> failsafe;
  for (const auto& e : events.samples)
    if (e.kind() == msg::SIM_TRACKING || e.kind() == msg::SIM_FAILSAFE_HOLD || e.kind() == msg::SIM_FAILSAFE_LAND)
      failsafe.emplace_back(e.kind(), e.header().stamp_ns());
  // Stamps: the first physics step (1 ms) at or after the transition.
  const std::vector<std::pair<msg::SimEventKind, TimeNs>> expected{
      {msg::SIM_TRACKING, 10 * kNsPerMs}, {msg::SIM_FAILSAFE_HOLD, from_sec(3.51)}, {msg::SIM_FAILSAFE_LAND, from_sec(8.51)}};
  EXPECT_EQ(failsafe, expected);
}

TEST(SimComponent, ResumesTrackingWhenTheStreamReturnsBeforeTouchdown) {
  LockstepBus bus;
  SimComponent sim(bus, hover(), SimComponentConfig{});
  Recorder<msg::GroundTruth> truth(bus, "ground_truth");
  Recorder<msg::SimEvent> events(bus, "sim_events");
  auto pub = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");
  bool on = true;
  bus.timer(10 * kNsPerMs, [&] {
    if (on) pub.publish(nmpc_setpoint(bus.now(), 0.0, 1.5));
  });
  bus.run_until(2 * kNsPerSec);
  on = false;
  bus.run_until(from_sec(8.5));  // hold at 2.5 s, land at 7.5 s: 0.5 m/s down for 1 s
  EXPECT_EQ(sim.guard().state(), FailsafeState::kLand);
  EXPECT_LT(truth.samples.back().position().z(), 1.2);
  on = true;
  bus.run_until(from_sec(12.0));
  EXPECT_EQ(sim.guard().state(), FailsafeState::kTracking);
  EXPECT_FALSE(sim.finished());
  EXPECT_NEAR(truth.samples.back().position().z(), 1.5, 0.05);
  ASSERT_FALSE(events.samples.empty());
  EXPECT_EQ(events.samples.back().kind(), msg::SIM_TRACKING);
  EXPECT_EQ(events.samples.back().description(), "accepted setpoints again from 'nmpc': tracking");
}

TEST(SimComponentConfig, LoadsTheSetpointGuardSection) {
  auto root = ConfigNode::load_string("setpoint_guard: {accepted_source: backup, land_timeout_s: 2}\n", "sim.yaml");
  const auto c = SimComponentConfig::load(root);
  root.finish();
  EXPECT_EQ(c.setpoint_guard.accepted_source, "backup");
  EXPECT_EQ(c.setpoint_guard.land_timeout_s, 2.0);
  auto bad = ConfigNode::load_string("setpoint_guard: {max_speed_mps: -1}\n", "sim.yaml");
  try {
    SimComponentConfig::load(bad);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.yaml: key 'setpoint_guard.max_speed_mps': -1 must be > 0"),
              std::string::npos)
        << e.what();
  }
}

TEST(SimComponentConfig, TheShippedFileHoldsTheDefaults) {
  auto root = ConfigNode::load_file(GUST_SOURCE_DIR "/config/sim.yaml");
  const auto c = SimComponentConfig::load(root);
  root.finish();
  const SimComponentConfig d;
  const SetpointGuardConfig& g = c.setpoint_guard;
  const SetpointGuardConfig& e = d.setpoint_guard;
  EXPECT_EQ(c.step_rate_hz, d.step_rate_hz);
  EXPECT_EQ(g.accepted_source, e.accepted_source);
  for (auto f : {&SetpointGuardConfig::setpoint_timeout_s, &SetpointGuardConfig::land_timeout_s,
                 &SetpointGuardConfig::max_stamp_lead_s, &SetpointGuardConfig::max_stamp_age_s,
                 &SetpointGuardConfig::max_position_jump_m, &SetpointGuardConfig::max_distance_from_vehicle_m,
                 &SetpointGuardConfig::max_speed_mps, &SetpointGuardConfig::max_acceleration_mps2,
                 &SetpointGuardConfig::max_yaw_rate_radps, &SetpointGuardConfig::max_tilt_deg,
                 &SetpointGuardConfig::min_thrust_mps2, &SetpointGuardConfig::max_thrust_mps2,
                 &SetpointGuardConfig::geofence_margin_m})
    EXPECT_EQ(g.*f, e.*f);
  EXPECT_FALSE(g.geofence.has_value());
}

TEST(SimComponentConfig, RejectsOutOfRangeRate) {
  auto root = ConfigNode::load_string("step_rate_hz: 5\n", "sim.yaml");
  try {
    SimComponentConfig::load(root);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sim.yaml: key 'step_rate_hz': expected a value in [50"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gust::sim
