// gust_frontend as a user runs it: a bad config, and the process on a DDS domain (ids
// 60-64) planning for a goal and odometry published by gust_topic, its path received by
// another gust_topic process.
#include <gtest/gtest.h>

#include <fstream>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;

TEST(GustFrontend, BadConfigExitsTwoNamingTheKey) {
  ChildProcess fe({GUST_FRONTEND, "--config", GUST_SOURCE_DIR "/config/mapping.yaml", "--domain", "61"},
                  "frontend_bad.log");
  EXPECT_EQ(fe.wait(20.0), 2) << fe.output();
  EXPECT_NE(fe.output().find("unknown key"), std::string::npos) << fe.output();
}

TEST(GustFrontend, PublishesAPathForAGoalFromAnotherProcess) {
  // No mapping process here: plan in free space until a map arrives.
  const std::string config = "frontend_no_map.yaml";
  std::ofstream(config) << "require_map: false\n";
  ChildProcess fe({GUST_FRONTEND, "--domain", "60", "--config", config}, "frontend_dds.log");
  ChildProcess echo({GUST_TOPIC, "--domain", "60", "echo", "reference_path", "--count", "1", "--max-items", "3",
                     "--timeout", "40"},
                    "frontend_echo.log");
  ChildProcess odom({GUST_TOPIC, "--domain", "60", "pub", "odometry",
                     "{position: {x: 0, y: 0, z: 1}, orientation: {w: 1}, status: ESTIMATE_OK}", "--rate", "50",
                     "--count", "3000"},
                    "frontend_odom.log");
  ChildProcess goal({GUST_TOPIC, "--domain", "60", "pub", "goal", "{id: 7, x: 4, y: 1, z: 1.5}", "--rate", "1",
                     "--count", "60"},
                    "frontend_goal.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output() << "\n--- frontend:\n" << fe.output();
  const std::string out = echo.output();
  EXPECT_NE(out.find("goal_id: 7"), std::string::npos) << out;
  EXPECT_NE(out.find("reaches_goal: true"), std::string::npos) << out;
  EXPECT_NE(out.find("dt: 0.05"), std::string::npos) << out;
  EXPECT_NE(out.find("samples:"), std::string::npos) << out;
  EXPECT_EQ(fe.stop(), 0) << fe.output();
  EXPECT_NE(fe.output().find("frontend: stopped in EXECUTE"), std::string::npos) << fe.output();
}

}  // namespace
