// The whole stack over DDS in real time with gust_px4 and the PX4-like peer in gust_sim's
// place (config/launch/px4_peer.yaml): every sensor reaches Gust and every setpoint
// reaches the vehicle through PX4's uXRCE-DDS topics and types. Domains 110-112.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <thread>

#include "../common/child_process.hpp"
#include "../launch/demo_launch.hpp"
#include "../security/keystore.hpp"

namespace {

using gust::testing::ChildProcess;
using gust::testing::json_field;
using gust::testing::launch_file_args;
using gust::testing::sim_summary;
using gust::testing::started_pids;
using gust::testing::tail;

constexpr double kWallLimitS = 100.0;
const std::string kLaunchFile = GUST_SOURCE_DIR "/config/launch/px4_peer.yaml";

std::vector<std::string> args(const std::string& domain, const std::string& logs,
                              std::vector<std::string> overrides = {}) {
  overrides.insert(overrides.begin(), std::string("sim.command=") + GUST_PX4_PEER);
  return launch_file_args(kLaunchFile, domain, logs, overrides);
}

// The number in gust_px4's stop line "... odometry N in (D dropped ..." for `what`.
long stop_count(const std::string& out, const std::string& pattern) {
  std::smatch m;
  if (std::regex_search(out, m, std::regex(pattern))) return std::stol(m[1]);
  return -1;
}

TEST(Px4Flight, TheStackFliesTheWindCorridorThroughGustPx4ToTheGoal) {
  const std::string logs = std::filesystem::absolute("px4_flight_logs").string();
  std::filesystem::remove_all(logs);
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess launch(args("110", logs), "px4_flight.log");
  const int rc = launch.wait(kWallLimitS);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string out = launch.output();
  ASSERT_EQ(rc, 0) << (rc < 0 ? "still flying after the wall limit\n" : "") << tail(out);
  const std::string summary = sim_summary(out);
  std::printf("wind_corridor through gust_px4 and the PX4-like peer: %.1f s wall, summary %s\n", wall,
              summary.c_str());
  ASSERT_FALSE(summary.empty()) << tail(out);
  EXPECT_EQ(json_field(summary, "collision"), "false") << summary;
  EXPECT_EQ(json_field(summary, "end_reason"), "\"goal_reached\"") << summary;
  EXPECT_EQ(json_field(summary, "goals_reached"), "1") << summary;
  EXPECT_GT(std::stod(json_field(summary, "min_clearance_m")), 0.0) << summary;
  // The handshake went the PX4 way: heartbeat, offboard accepted once, armed, no loss.
  EXPECT_NE(out.find("px4: ARMING -> OFFBOARD: PX4 armed in offboard"), std::string::npos) << tail(out);
  EXPECT_NE(out.find("offboard 1 accepted / 0 refused, 0 holds commanded, 0 offboard losses"), std::string::npos) << tail(out);
  // Every stream arrived. Samples a real-time stall made stale (more than 0.5 s off
  // PX4's clock: on this shared 2-core machine the peer or gust_px4 is sometimes starved
  // for a second) are dropped by gust_px4's clock check; that share is printed, and
  // bounded only loosely (a quarter), as it measures the machine's load, not the bridge.
  const long odometry = stop_count(out, R"(odometry (\d+) in)");
  const long imu = stop_count(out, R"(imu (\d+) \()");
  const long odometry_dropped = stop_count(out, R"(odometry \d+ in \((\d+) dropped)");
  const long imu_dropped = stop_count(out, R"(imu \d+ \((\d+) dropped)");
  std::printf("stale samples dropped: odometry %ld of %ld, imu %ld of %ld\n", odometry_dropped, odometry,
              imu_dropped, imu);
  EXPECT_GT(odometry, 200) << tail(out);
  EXPECT_GT(imu, 4000) << tail(out);
  EXPECT_GT(stop_count(out, R"(esc (\d+) \()"), 1000) << tail(out);
  EXPECT_LE(odometry_dropped, odometry / 4) << tail(out);
  EXPECT_LE(imu_dropped, imu / 4) << tail(out);
  EXPECT_EQ(stop_count(out, R"(setpoints \d+ in, \d+ out \((\d+) dropped)"), 0) << tail(out);
  for (const char* name : {"mapping", "force_estimator", "frontend", "corridor", "nmpc", "px4", "sim", "goal"})
    EXPECT_EQ(started_pids(out, name).size(), 1u) << name << "\n" << tail(out);
}

TEST(Px4Flight, KillingTheNmpcMakesPx4HoldAtOnce) {
  const std::string logs = std::filesystem::absolute("px4_nmpc_kill_logs").string();
  std::filesystem::remove_all(logs);
  ChildProcess launch(args("111", logs, {"nmpc.restart=never", "nmpc.required=false",
                                         "sim.args=[--scenario, config/scenarios/wind_corridor.yaml, --json, "
                                         "--duration, 25]"}),
                      "px4_nmpc_kill.log");
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::string out;
  while (elapsed() < kWallLimitS && (out = launch.output()).find("-> OFFBOARD: PX4 armed") == std::string::npos &&
         out.find("[launch] ended") == std::string::npos)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(out.find("-> OFFBOARD: PX4 armed"), std::string::npos) << tail(out);
  std::this_thread::sleep_for(std::chrono::seconds(4));  // on its way
  const std::vector<int> nmpc = started_pids(launch.output(), "nmpc");
  ASSERT_EQ(nmpc.size(), 1u);
  ASSERT_EQ(kill(nmpc[0], SIGKILL), 0);
  const int rc = launch.wait(kWallLimitS);
  out = launch.output();
  ASSERT_EQ(rc, 0) << tail(out);
  const std::string summary = sim_summary(out);
  std::printf("nmpc killed: summary %s\n", summary.c_str());
  // gust_px4 stopped the heartbeat and asked PX4 (the peer) for Hold at once: the vehicle
  // braked 0.3 s after the NMPC died, not after another COM_OF_LOSS_T of stale setpoints.
  EXPECT_NE(out.find("-> GUST_FAILED: no NMPC setpoint for 0.30 s: heartbeat stopped and Hold asked of PX4"),
            std::string::npos)
      << tail(out);
  EXPECT_NE(out.find("nav_state 14 -> 4: DO_SET_MODE hold (AUTO_LOITER)"), std::string::npos) << tail(out);
  EXPECT_NE(out.find("1 holds commanded, 0 offboard losses"), std::string::npos) << tail(out);
  EXPECT_EQ(json_field(summary, "collision"), "false") << summary;
  EXPECT_EQ(json_field(summary, "end_reason"), "\"timeout\"") << summary;
}

// DDS-Security on every process (scripts/security): gust_px4's identity `px4` may read
// PX4's rt/fmu/out/* and write rt/fmu/in/*, the peer's (the simulated vehicle, `sim`) the
// reverse; the handshake into offboard and the setpoints go through, encrypted.
TEST(Px4Flight, WithSecurityOnGustPx4HandshakesIntoOffboardAndThePeerFliesTheSetpoints) {
  const std::string keys = gust::testing::make_keystore("px4_secure_keystore", "--days 2");
  const std::string logs = std::filesystem::absolute("px4_secure_logs").string();
  std::filesystem::remove_all(logs);
  std::vector<std::string> a =
      args("112", logs, {"sim.args=[--scenario, config/scenarios/wind_corridor.yaml, --json, --duration, 8]"});
  a.insert(a.end(), {"--security", keys});
  ChildProcess launch(a, "px4_secure.log");
  const int rc = launch.wait(kWallLimitS);
  const std::string out = launch.output();
  ASSERT_EQ(rc, 0) << tail(out);
  EXPECT_NE(out.find("--security " + keys), std::string::npos) << "gust_launch passed the keystore on\n" << tail(out);
  EXPECT_EQ(out.find("SECURITY Error"), std::string::npos) << "a process was refused something\n" << tail(out);
  EXPECT_NE(out.find("px4: ARMING -> OFFBOARD: PX4 armed in offboard"), std::string::npos) << tail(out);
  EXPECT_NE(out.find("offboard 1 accepted / 0 refused"), std::string::npos) << tail(out);
  EXPECT_GT(stop_count(out, R"((\d+) setpoints flown)"), 100) << tail(out);
  EXPECT_GT(stop_count(out, R"(odometry (\d+) in)"), 50) << tail(out);
}

// gust_topic echo on PX4's own topics (the px4_msgs types, found by their DDS type name):
// the PX4 link is inspected with the same tool as Gust's topics. Domain 113.
TEST(Px4Flight, GustTopicEchoesPx4sTopics) {
  ChildProcess peer({GUST_PX4_PEER, "--scenario", GUST_SOURCE_DIR "/config/scenarios/hover.yaml", "--domain", "113",
                     "--duration", "12", "--log-level", "warn"},
                    "px4_echo_peer.log");
  ChildProcess echo({GUST_TOPIC, "--domain", "113", "echo", "/rt/fmu/out/vehicle_odometry", "--count", "1",
                     "--timeout", "10", "--wait", "8"},
                    "px4_echo.log");
  ASSERT_EQ(echo.wait(30.0), 0) << echo.output();
  const std::string out = echo.output();
  EXPECT_NE(out.find("pose_frame: 1"), std::string::npos) << "NED, as PX4 sends it\n" << out;
  EXPECT_NE(out.find("timestamp_sample: "), std::string::npos) << out;
  EXPECT_NE(out.find("q: ["), std::string::npos) << out;
  // A PX4 topic nobody publishes is an error that names it.
  ChildProcess none({GUST_TOPIC, "--domain", "113", "echo", "/rt/fmu/out/no_such_topic", "--count", "1", "--wait",
                     "1"},
                    "px4_echo_none.log");
  EXPECT_NE(none.wait(30.0), 0);
  EXPECT_NE(none.output().find("unknown topic 'rt/fmu/out/no_such_topic'"), std::string::npos) << none.output();
}

}  // namespace
