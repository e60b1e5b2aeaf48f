// gust_nmpc as a user runs it (DDS domain ids 70-74): a bad config, and the process holding
// position on odometry published by gust_topic, its setpoints received by another
// gust_topic process.
#include <gtest/gtest.h>

#include <string>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;

TEST(GustNmpc, BadConfigExitsTwoNamingTheKey) {
  ChildProcess nmpc({GUST_NMPC, "--config", GUST_SOURCE_DIR "/config/mapping.yaml", "--domain", "71"},
                    "nmpc_bad.log");
  EXPECT_EQ(nmpc.wait(20.0), 2) << nmpc.output();
  EXPECT_NE(nmpc.output().find("unknown key"), std::string::npos) << nmpc.output();
}

TEST(GustNmpc, PublishesSetpointsForOdometryFromAnotherProcess) {
  ChildProcess nmpc({GUST_NMPC, "--domain", "70", "--config", GUST_SOURCE_DIR "/config/nmpc.yaml"}, "nmpc_dds.log");
  ChildProcess echo({GUST_TOPIC, "--domain", "70", "echo", "trajectory_setpoint", "--count", "3", "--timeout", "40"},
                    "nmpc_echo.log");
  ChildProcess odom({GUST_TOPIC, "--domain", "70", "pub", "odometry",
                     "{position: {x: 1, y: 2, z: 1.5}, orientation: {w: 1}, status: ESTIMATE_OK}", "--rate", "50",
                     "--count", "3000"},
                    "nmpc_odom.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output() << "\n--- nmpc:\n" << nmpc.output();
  const std::string out = echo.output();
  // Holding the odometry position: the setpoint is there, level, at hover thrust.
  EXPECT_NE(out.find("position:\n  x: 1\n  y: 2\n  z: 1.5"), std::string::npos) << out;
  EXPECT_NE(out.find("attitude_valid: true"), std::string::npos) << out;
  EXPECT_NE(out.find("thrust: 9.81"), std::string::npos) << out;
  odom.stop();
  EXPECT_EQ(nmpc.stop(), 0) << nmpc.output();
  EXPECT_NE(nmpc.output().find("nmpc: stopped after"), std::string::npos) << nmpc.output();
}

}  // namespace
