// gust_sim over DDS with rogue trajectory_setpoint writers (issue 20), as separate
// processes: gust_topic publishers at different ownership strengths and source ids, and
// this test watching sim_events and ground_truth. Domain 31 (tests/README.md: 30-39).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <unistd.h>

#include "../common/child_process.hpp"
#include "../common/dds_spin.hpp"
#include "gust/core/dds_bus.hpp"
#include "gust/msgs/messages.hpp"

namespace gust {
namespace {

using testing::ChildProcess;
using testing::spin_for;
const std::string kDomain = "32";

ChildProcess publisher(const std::string& yaml, int strength, const std::string& log) {
  return ChildProcess({GUST_TOPIC, "--domain", kDomain, "--dds-profile", GUST_SOURCE_DIR "/config/dds/local.xml",
                       "--log-level", "warn", "pub", "trajectory_setpoint", yaml, "--rate", "50", "--strength",
                       std::to_string(strength)},
                      log);
}

std::string temp_file(const std::string& name, const std::string& text) {
  const std::string p = (std::filesystem::temp_directory_path() / (std::to_string(getpid()) + "_" + name)).string();
  std::ofstream(p) << text;
  return p;
}

TEST(GustSimDds, OnlyTheStrongestAcceptedWriterCommandsAndLossHoldsThenLands) {
  const std::string config = temp_file("sim_guard.yaml", "setpoint_guard: {land_timeout_s: 2.0}\n");
  // hover.yaml with room for the whole sequence (its 20 s time limit would end it).
  std::ifstream hover(GUST_SOURCE_DIR "/config/scenarios/hover.yaml");
  std::string text((std::istreambuf_iterator<char>(hover)), std::istreambuf_iterator<char>());
  const size_t at = text.find("time_limit_s: 20");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "time_limit_s: 90");
  const std::string scenario = temp_file("hover90.yaml", text);

  DdsBusOptions o;
  o.domain_id = 32;
  o.profile_file = GUST_SOURCE_DIR "/config/dds/local.xml";
  DdsBus bus(o);
  std::vector<msg::SimEvent> events;
  bus.subscribe<msg::SimEvent>("sim_events", [&](const msg::SimEvent& e) { events.push_back(e); });
  msg::GroundTruth truth;
  int truth_count = 0;
  bus.subscribe<msg::GroundTruth>("ground_truth", [&](const msg::GroundTruth& g) {
    truth = g;
    ++truth_count;
  });
  auto seen = [&](msg::SimEventKind k) {
    for (const auto& e : events)
      if (e.kind() == k) return true;
    return false;
  };
  auto all_events = [&] {
    std::string s;
    for (const auto& e : events) s += std::to_string(static_cast<int>(e.kind())) + " " + e.description() + "\n";
    return s;
  };

  ChildProcess sim({GUST_SIM, "--scenario", scenario, "--config", config,
                    "--domain", kDomain, "--dds-profile", GUST_SOURCE_DIR "/config/dds/local.xml", "--duration", "90"},
                   "sim_dds_guard.log");
  ASSERT_TRUE(spin_for(bus, 20.0, [&] { return truth_count > 10; })) << sim.output();

  // The legit stream (the NMPC's strength and source) and a weaker writer with the right
  // source id but another target: ownership keeps the weaker one out.
  ChildProcess legit = publisher("{position: {x: 0.6, y: 0, z: 1.5}, source_id: nmpc}", 100, "sim_dds_legit.log");
  ASSERT_TRUE(spin_for(bus, 20.0, [&] { return seen(msg::SIM_TRACKING); })) << all_events() << sim.output();
  ChildProcess weaker = publisher("{position: {x: -0.8, y: 0.5, z: 1.0}, source_id: nmpc}", 10, "sim_dds_weak.log");
  spin_for(bus, 5.0, [] { return false; });
  EXPECT_NEAR(truth.position().x(), 0.6, 0.1) << sim.output();
  EXPECT_NEAR(truth.position().y(), 0.0, 0.1);
  EXPECT_NEAR(truth.position().z(), 1.5, 0.1);
  weaker.stop();

  // A rogue of zeros with no accepted source: while the legit writer lives it owns nothing;
  // once the legit writer is gone it owns the topic, and every sample of it is rejected.
  ChildProcess rogue = publisher("{source_id: rogue}", 0, "sim_dds_rogue.log");
  spin_for(bus, 2.0, [] { return false; });
  EXPECT_FALSE(seen(msg::SIM_FAILSAFE_HOLD)) << all_events();
  EXPECT_NEAR(truth.position().x(), 0.6, 0.1);
  legit.stop();
  ASSERT_TRUE(spin_for(bus, 10.0, [&] { return seen(msg::SIM_FAILSAFE_HOLD); })) << all_events() << sim.output();
  spin_for(bus, 1.0, [] { return false; });
  EXPECT_NEAR(truth.position().x(), 0.6, 0.15) << "held near where it was";
  EXPECT_GT(truth.position().z(), 1.3);
  ASSERT_TRUE(spin_for(bus, 10.0, [&] { return seen(msg::SIM_FAILSAFE_LAND); })) << all_events() << sim.output();
  ASSERT_TRUE(spin_for(bus, 20.0, [&] { return seen(msg::SIM_FINISHED); })) << all_events() << sim.output();
  EXPECT_FALSE(seen(msg::SIM_COLLISION)) << all_events();
  EXPECT_NE(events.back().summary_json().find("\"end_reason\":\"landed\""), std::string::npos)
      << events.back().summary_json();
  EXPECT_EQ(sim.wait(20.0), 0) << sim.output();
  const std::string out = sim.output();
  EXPECT_NE(out.find("dropped a trajectory_setpoint: wrong_source (source_id 'rogue', accepted 'nmpc')"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("setpoints tracking -> hold: no accepted setpoint for 0.5 s: holding"), std::string::npos) << out;
  EXPECT_NE(out.find("setpoints hold -> land: no accepted setpoint for 2 s in hold: landing"), std::string::npos) << out;
  std::filesystem::remove(config);
  std::filesystem::remove(scenario);
}

}  // namespace
}  // namespace gust
