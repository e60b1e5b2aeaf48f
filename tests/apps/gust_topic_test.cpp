// gust_topic as a user runs it: two real processes on one DDS domain.
#include <gtest/gtest.h>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;
const std::string kProfile = GUST_SOURCE_DIR "/config/dds/local.xml";

TEST(GustTopic, EchoShowsImuSamplesPublishedByAnotherProcess) {
  ChildProcess echo({GUST_TOPIC, "--domain", "20", "--dds-profile", kProfile, "echo", "imu", "--count", "3",
                     "--timeout", "40"},
                    "topic_echo.log");
  ChildProcess pub({GUST_TOPIC, "--domain", "20", "--dds-profile", kProfile, "pub", "imu",
                    "{linear_acceleration: {x: 0.25, y: -1.5, z: 9.81}}", "--rate", "20", "--count", "400"},
                   "topic_pub.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output();
  const std::string out = echo.output();
  EXPECT_NE(out.find("linear_acceleration:\n  x: 0.25\n  y: -1.5\n  z: 9.81"), std::string::npos) << out;
  EXPECT_NE(out.find("stamp_ns: 1"), std::string::npos) << "stamped with the wall clock:\n" << out;
  size_t docs = 0;
  for (size_t p = out.find("---"); p != std::string::npos; p = out.find("---", p + 3)) ++docs;
  EXPECT_EQ(docs, 3u) << out;
}

TEST(GustTopic, LatchedGoalReachesALaterEcho) {
  ChildProcess pub({GUST_TOPIC, "--domain", "21", "pub", "goal", "{id: 4, x: 10, y: 0, z: 1.2}", "--rate", "1",
                    "--count", "60"},
                   "topic_pub_goal.log");
  ChildProcess echo({GUST_TOPIC, "--domain", "21", "echo", "goal", "--count", "1", "--timeout", "40"},
                    "topic_echo_goal.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output();
  EXPECT_NE(echo.output().find("id: 4\nx: 10\ny: 0\nz: 1.2\n"), std::string::npos) << echo.output();
}

TEST(GustTopic, BadSampleIsRejectedNamingTheField) {
  ChildProcess pub({GUST_TOPIC, "--domain", "22", "pub", "goal", "{x: 10, q: 3}", "--wait", "0"}, "topic_bad.log");
  EXPECT_EQ(pub.wait(20.0), 2) << pub.output();
  EXPECT_NE(pub.output().find("unknown field 'q'"), std::string::npos) << pub.output();
}

TEST(GustTopic, UnknownTopicFailsClearly) {
  ChildProcess echo({GUST_TOPIC, "--domain", "23", "echo", "no_such_topic", "--wait", "1"}, "topic_unknown.log");
  EXPECT_EQ(echo.wait(20.0), 1) << echo.output();
  EXPECT_NE(echo.output().find("unknown topic 'uav1/no_such_topic'"), std::string::npos) << echo.output();
}

TEST(GustTopic, HzMeasuresThePublishRate) {
  ChildProcess pub({GUST_TOPIC, "--domain", "24", "pub", "imu", "{}", "--rate", "50", "--count", "1000"},
                   "topic_pub_hz.log");
  ChildProcess hz({GUST_TOPIC, "--domain", "24", "hz", "imu", "--count", "5", "--timeout", "40"}, "topic_hz.log");
  ASSERT_EQ(hz.wait(45.0), 0) << hz.output();
  // The last report, after the window has filled: 50 Hz within loose bounds.
  const std::string out = hz.output();
  const size_t p = out.rfind("uav1/imu: ");
  ASSERT_NE(p, std::string::npos) << out;
  const double rate = std::stod(out.substr(p + 10));
  EXPECT_GT(rate, 40.0) << out;
  EXPECT_LT(rate, 60.0) << out;
}

// Issue 17 (domain 121, the ROS 2 range): a goal published with --wire ros2 is listed under
// its ROS 2 names with the Gust name beside them, and echoed by a --wire ros2 reader
// (GUST_WIRE=ros2 in the environment, as a launch file's processes inherit it).
TEST(GustTopic, ListShowsRos2NamedTopicsWithTheirGustNames) {
  ChildProcess pub({GUST_TOPIC, "--domain", "121", "--dds-profile", kProfile, "--wire", "ros2", "pub", "goal",
                    "{id: 7, x: 3.5, y: -1, z: 1.5}", "--rate", "2", "--count", "120"},
                   "topic_pub_ros2.log");
  ChildProcess list({GUST_TOPIC, "--domain", "121", "--dds-profile", kProfile, "list", "--duration", "4"},
                    "topic_list_ros2.log");
  ASSERT_EQ(list.wait(30.0), 0) << list.output();
  EXPECT_NE(list.output().find("rt/uav1/goal"), std::string::npos) << list.output();
  EXPECT_NE(list.output().find("gust_msgs::msg::dds_::Goal_"), std::string::npos) << list.output();
  EXPECT_NE(list.output().find("wire=ros2 gust=uav1/goal gust::msg::Goal"), std::string::npos) << list.output();
  ChildProcess echo({"/usr/bin/env", "GUST_WIRE=ros2", GUST_TOPIC, "--domain", "121", "--dds-profile", kProfile,
                     "echo", "goal", "--count", "1", "--timeout", "40"},
                    "topic_echo_ros2.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output();
  EXPECT_NE(echo.output().find("id: 7\nx: 3.5\ny: -1\nz: 1.5\n"), std::string::npos) << echo.output();
}

TEST(GustTopic, AnUnknownWireNamingIsACommandLineError) {
  ChildProcess list({GUST_TOPIC, "--wire", "ros", "list"}, "topic_bad_wire.log");
  EXPECT_EQ(list.wait(20.0), 2) << list.output();
  EXPECT_NE(list.output().find("--wire"), std::string::npos) << list.output();
}

}  // namespace
