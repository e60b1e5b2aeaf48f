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
//
// A known Fast DDS 2.9 defect: this test failed in 2 of 9 suite runs on the 2-core machine;
// in the one whose log was kept the secure depth_points stream from gust_sim never reached
// gust_mapping (the mapping stopped after
// "0 clouds accepted", no security error logged; every other topic flowed), so the
// frontend never planned and the vehicle held at the start (safe, but no flight). The
// two-host secure flight shows the same symptom (docs/security.md). Such a run is flown
// once more; any other failure, or the same one twice, fails the test.
TEST(SecureFlight, TheDemoFliesToTheGoalWithSecurityOn) {
  const std::string keys = gust::testing::make_keystore("secure_flight_keystore");
  const std::string logs = std::filesystem::absolute("secure_flight_logs").string();
  int rc = 0;
  double wall = 0.0;
  std::string out;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    std::filesystem::remove_all(logs);
    std::vector<std::string> args = demo_launch_args("101", logs);
    args.push_back("--security");
    args.push_back(keys);
    const auto t0 = std::chrono::steady_clock::now();
    ChildProcess launch(args, "secure_flight_" + std::to_string(attempt) + ".log");
    rc = launch.wait(120);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out = launch.output();
    if (out.find("mapping: stopped after 0 maps, 0 clouds accepted") == std::string::npos) break;
    std::printf("secure demo flight, attempt %d: the mapping received no depth cloud (Fast DDS 2.9 defect)\n",
                attempt);
  }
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
