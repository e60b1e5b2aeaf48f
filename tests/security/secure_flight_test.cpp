// The demo launch file flown with DDS-Security on (domain 101): gust_launch --security
// gives every process its identity's keystore; every participant authenticates, every
// sample is encrypted, each process only has the topics its permissions grant. The
// flight reaches the goal without a collision, and no process logs a security error.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "../common/child_process.hpp"
#include "../launch/demo_launch.hpp"
#include "keystore.hpp"

namespace {

using gust::testing::ChildProcess;
using gust::testing::demo_launch_args;
using gust::testing::json_field;
using gust::testing::sim_summary;
using gust::testing::tail;

// Issue 18: with RTPS-message-level protection (governance rtps_protection_kind ENCRYPT),
// gust_sim aborted inside Fast DDS 2.9 (RTPSStatisticsMessages.hpp: add_statistics_submessage:
// `msg->max_size >= msg->length + statistics_submessage_length'): 2.9 does not reserve room
// for the RTPS-level encoding of a full message. scripts/security's governance protects
// each submessage (metadata and data ENCRYPT) and not the whole message.
TEST(SecureFlight, TheDemoFliesToTheGoalWithSecurityOn) {
  const std::string keys = gust::testing::make_keystore("secure_flight_keystore");
  const std::string logs = std::filesystem::absolute("secure_flight_logs").string();
  std::filesystem::remove_all(logs);
  std::vector<std::string> args = demo_launch_args("101", logs);
  args.push_back("--security");
  args.push_back(keys);
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess launch(args, "secure_flight.log");
  const int rc = launch.wait(120);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string out = launch.output();
  ASSERT_EQ(rc, 0) << (rc < 0 ? "still flying after 120 s wall\n" : "") << tail(out);
  const std::string summary = sim_summary(out);
  std::printf("secure demo flight: %.1f s wall, sim summary %s\n", wall, summary.c_str());
  ASSERT_FALSE(summary.empty()) << tail(out);
  EXPECT_EQ(json_field(summary, "collision"), "false") << summary;
  EXPECT_EQ(json_field(summary, "end_reason"), "\"goal_reached\"") << summary;
  EXPECT_NE(out.find("--security " + keys), std::string::npos) << "gust_launch passed the keystore on\n" << tail(out);
  EXPECT_EQ(out.find("SECURITY Error"), std::string::npos) << "a process was refused something\n" << tail(out);
  EXPECT_EQ(out.find("DDS-Security"), std::string::npos) << tail(out);
}

}  // namespace
