// gust_sim and gust_mapping as a user runs them: the simulator alone in lockstep, a bad
// scenario, and the two as separate processes on one DDS domain building a map.
#include <gtest/gtest.h>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;
const std::string kScenarios = GUST_SOURCE_DIR "/config/scenarios/";

std::string last_line(const std::string& s) {
  const size_t end = s.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const size_t begin = s.rfind('\n', end);
  return s.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

TEST(GustSim, LockstepHoverPrintsSummaryJson) {
  ChildProcess sim({GUST_SIM, "--scenario", kScenarios + "hover.yaml", "--lockstep", "--duration", "4", "--json",
                    "--log-level", "warn"},
                   "sim_lockstep.log");
  ASSERT_EQ(sim.wait(60.0), 0) << sim.output();
  const std::string json = last_line(sim.output());
  EXPECT_EQ(json.front(), '{') << json;
  EXPECT_EQ(json.back(), '}') << json;
  EXPECT_NE(json.find("\"realtime_factor\":"), std::string::npos) << json;
  EXPECT_NE(json.find("\"collision\":false"), std::string::npos) << json;
}

TEST(GustSim, BadScenarioExitsTwoNamingTheKey) {
  // A mapping config is not a scenario: the missing required key is named.
  ChildProcess sim({GUST_SIM, "--scenario", GUST_SOURCE_DIR "/config/mapping.yaml", "--lockstep"}, "sim_bad.log");
  EXPECT_EQ(sim.wait(20.0), 2) << sim.output();
  EXPECT_NE(sim.output().find("key 'name': required key is missing"), std::string::npos) << sim.output();
}

TEST(GustMapping, BadConfigExitsTwoNamingTheKey) {
  ChildProcess mapping({GUST_MAPPING, "--config", kScenarios + "hover.yaml", "--domain", "26"}, "mapping_bad.log");
  EXPECT_EQ(mapping.wait(20.0), 2) << mapping.output();
  EXPECT_NE(mapping.output().find("unknown key 'name'"), std::string::npos) << mapping.output();
}

// Sim publishes depth_points over DDS; gust_mapping (another process) turns them into a
// latched occupancy_map that a third process (gust_topic echo) receives.
TEST(GustSimMapping, MappingBuildsAMapFromTheSimulatorsClouds) {
  ChildProcess sim({GUST_SIM, "--scenario", kScenarios + "forest_wind.yaml", "--domain", "25", "--duration", "40"},
                   "sim_dds.log");
  ChildProcess mapping({GUST_MAPPING, "--domain", "25", "--config", GUST_SOURCE_DIR "/config/mapping.yaml"},
                       "mapping_dds.log");
  ChildProcess echo({GUST_TOPIC, "--domain", "25", "echo", "occupancy_map", "--count", "2", "--max-items", "4",
                     "--timeout", "40"},
                    "mapping_echo.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output() << "\n--- mapping:\n" << mapping.output();
  const std::string out = echo.output();
  EXPECT_NE(out.find("resolution: 0.1"), std::string::npos) << out;
  EXPECT_NE(out.find("revision: "), std::string::npos) << out;
  EXPECT_EQ(out.find("revision: 0\n"), std::string::npos) << "maps only go out once something is mapped:\n" << out;
  mapping.stop();
  EXPECT_NE(mapping.output().find("mapping: stopped after"), std::string::npos) << mapping.output();
}

}  // namespace
