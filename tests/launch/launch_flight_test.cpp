// The whole stack as separate processes over Fast DDS in real time, started by
// gust_launch from config/launch/demo.yaml (wind_corridor, its goal kept published):
// the flight reaches the goal without a collision, and survives gust_frontend being
// killed mid-flight (the NMPC keeps the last path and corridor or holds; gust_launch
// restarts the frontend, which gets the kept goal again and finishes the flight).
// Domains 80 and 81.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "../common/child_process.hpp"
#include "demo_launch.hpp"

namespace {

using gust::testing::ChildProcess;
using gust::testing::count;
using gust::testing::demo_launch_args;
using gust::testing::json_field;
using gust::testing::sim_summary;
using gust::testing::started_pids;
using gust::testing::tail;

constexpr double kWallLimitS = 90.0;  // the bound for the real-time flight

void expect_goal_reached_safely(const std::string& out) {
  const std::string summary = sim_summary(out);
  ASSERT_FALSE(summary.empty()) << "no sim summary\n" << tail(out);
  EXPECT_EQ(json_field(summary, "collision"), "false") << summary;
  EXPECT_EQ(json_field(summary, "end_reason"), "\"goal_reached\"") << summary;
  EXPECT_EQ(json_field(summary, "goals_reached"), "1") << summary;
  EXPECT_EQ(json_field(summary, "goals_total"), "1") << summary;
  EXPECT_GT(std::stod(json_field(summary, "min_clearance_m")), 0.0) << summary;
  EXPECT_NE(out.find("[launch] ended (ended_by): sim exited with code 0"), std::string::npos) << tail(out);
}

TEST(LaunchFlight, TheDemoFliesToTheGoalOverDdsInRealTime) {
  const std::string logs = std::filesystem::absolute("launch_flight_logs").string();
  std::filesystem::remove_all(logs);
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess launch(demo_launch_args("80", logs), "launch_flight.log");
  const int rc = launch.wait(kWallLimitS);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string out = launch.output();
  ASSERT_EQ(rc, 0) << (rc < 0 ? "still flying after 90 s wall\n" : "") << tail(out);
  std::printf("demo flight over DDS: %.1f s wall, sim summary %s\n", wall, sim_summary(out).c_str());
  expect_goal_reached_safely(out);
  // Nothing crashed: every process ran once and stopped cleanly on the launch's SIGINT.
  for (const char* name : {"mapping", "force_estimator", "frontend", "corridor", "nmpc", "sim", "goal"}) {
    EXPECT_EQ(started_pids(out, name).size(), 1u) << name << "\n" << tail(out);
    EXPECT_NE(out.find("[launch] " + std::string(name) + " exited with code 0"), std::string::npos) << name;
  }
  EXPECT_EQ(out.find("[launch] record"), std::string::npos) << "--set record.enabled=false";
  EXPECT_TRUE(std::filesystem::exists(logs + "/nmpc.log"));
  EXPECT_TRUE(std::filesystem::exists(logs + "/launch.log"));
}

TEST(LaunchFlight, KillingTheFrontendMidFlightIsSurvivedAndTheFlightCompletes) {
  const std::string logs = std::filesystem::absolute("launch_kill_logs").string();
  std::filesystem::remove_all(logs);
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess launch(demo_launch_args("81", logs), "launch_kill.log");
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  // Mid-flight: the frontend has sent its third path (the vehicle is on its way, about
  // to enter the wind corridor in the nominal flight).
  std::string out;
  while (elapsed() < kWallLimitS && count(out = launch.output(), "] frontend: REPLAN -> EXECUTE (path_found") < 2 &&
         out.find("[launch] ended") == std::string::npos)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(count(out, "] frontend: REPLAN -> EXECUTE (path_found"), 2u) << "the flight never got going\n" << tail(out);
  ASSERT_EQ(out.find("goal_reached"), std::string::npos) << "the flight ended before the kill\n" << tail(out);
  const std::vector<int> first = started_pids(out, "frontend");
  ASSERT_EQ(first.size(), 1u) << tail(out);
  ASSERT_EQ(kill(first[0], SIGKILL), 0);
  const double killed_at = elapsed();

  const int rc = launch.wait(std::max(1.0, kWallLimitS - elapsed()));
  out = launch.output();
  ASSERT_EQ(rc, 0) << (rc < 0 ? "still flying after 90 s wall\n" : "") << tail(out);
  std::printf("frontend killed %.1f s into the launch; flight over after %.1f s wall, sim summary %s\n", killed_at,
              elapsed(), sim_summary(out).c_str());

  // gust_launch saw the crash and restarted the frontend once, as a new process ...
  EXPECT_NE(out.find("[launch] frontend killed by signal 9 (SIGKILL); restart 1/3 in 0.5 s (restart: on-failure)"),
            std::string::npos)
      << tail(out);
  const std::vector<int> pids = started_pids(out, "frontend");
  ASSERT_EQ(pids.size(), 2u) << tail(out);
  EXPECT_NE(pids[1], pids[0]);
  // ... which got the kept goal again and planned the rest of the flight.
  const size_t restart = out.find("[launch] started frontend (pid " + std::to_string(pids[1]));
  EXPECT_NE(out.find("] frontend: WAIT_GOAL -> PLAN (new_goal: goal 1 at (18, 0, 1.2))", restart), std::string::npos)
      << tail(out);
  // Its last path reaches the goal. (Whether it also logs DONE before the launch ends is a
  // race: the sim ends the run as soon as the true position is within 0.3 m, the planner
  // declares DONE when its predicted end is within 0.15 m.)
  EXPECT_NE(out.find("(reached the goal))", restart), std::string::npos) << tail(out);
  // The rest of the stack never went down, and the vehicle stayed clear of everything.
  for (const char* name : {"mapping", "force_estimator", "corridor", "nmpc", "sim", "goal"})
    EXPECT_EQ(started_pids(out, name).size(), 1u) << name << "\n" << tail(out);
  expect_goal_reached_safely(out);
}

}  // namespace
