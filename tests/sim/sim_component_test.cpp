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
