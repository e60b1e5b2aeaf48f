// gust_launch as a user runs it, on small /bin/sh launch files: a bad file exits 2 naming
// the key, --dry-run shows the commands with the DDS arguments and --set applied, SIGTERM
// reaches every process and the launch exits 143, and --log-dir gets the logs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;
namespace fs = std::filesystem;

fs::path write_launch_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::absolute(name);
  std::ofstream(p) << text;
  return p;
}

bool wait_for(const ChildProcess& c, const std::string& part, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (c.output().find(part) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST(GustLaunch, ABadLaunchFileExitsTwoNamingTheKey) {
  const fs::path file = write_launch_file("bad_launch.yaml", "name: t\nprocesses:\n  - {name: a, command: /bin/true, restrat: never}\n");
  ChildProcess launch({GUST_LAUNCH, file.string()}, "bad_launch.log");
  EXPECT_EQ(launch.wait(20.0), 2) << launch.output();
  EXPECT_NE(launch.output().find("unknown key 'processes[0].restrat'"), std::string::npos) << launch.output();
}

TEST(GustLaunch, DryRunPrintsEveryCommandWithTheDdsArgumentsAndOverrides) {
  ChildProcess launch({GUST_LAUNCH, GUST_SOURCE_DIR "/config/launch/demo.yaml", "--root", GUST_SOURCE_DIR, "--dry-run",
                       "--domain", "7", "--set", "record.enabled=false", "--set", "sim.args+=[--seed, 3]"},
                      "dry_run.log");
  ASSERT_EQ(launch.wait(20.0), 0) << launch.output();
  const std::string out = launch.output();
  const std::string apps = fs::path(GUST_LAUNCH).parent_path().string();
  EXPECT_NE(out.find("sim: " + apps + "/gust_sim --scenario config/scenarios/wind_corridor.yaml --json --seed 3 --domain 7 "
                     "--dds-profile " GUST_SOURCE_DIR "/config/dds/local.xml"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("goal: " + apps + "/gust_topic --domain 7 --dds-profile " GUST_SOURCE_DIR
                     "/config/dds/local.xml pub goal '{id: 1, x: 18, y: 0, z: 1.2}'"),
            std::string::npos)
      << out;
  EXPECT_EQ(out.find("record:"), std::string::npos) << out;
}

TEST(GustLaunch, SigtermIsForwardedToEveryProcessAndTheLaunchExits143) {
  const fs::path file = write_launch_file("term_launch.yaml", R"(
name: term
processes:
  - name: a
    command: /bin/sh
    args: [-c, "trap 'echo a got TERM; exit 0' TERM; echo a ready; while :; do sleep 0.05; done"]
  - name: b
    command: /bin/sh
    args: [-c, "trap 'echo b got TERM; exit 0' TERM; echo b ready; while :; do sleep 0.05; done"]
    restart: always
)");
  const fs::path logs = fs::absolute("term_launch_logs");
  fs::remove_all(logs);
  ChildProcess launch({GUST_LAUNCH, file.string(), "--log-dir", logs.string()}, "term_launch.log");
  ASSERT_TRUE(wait_for(launch, "[a] a ready", 20.0)) << launch.output();
  ASSERT_TRUE(wait_for(launch, "[b] b ready", 20.0)) << launch.output();
  EXPECT_EQ(launch.stop(), 143) << launch.output();
  const std::string out = launch.output();
  EXPECT_NE(out.find("[a] a got TERM"), std::string::npos) << out;
  EXPECT_NE(out.find("[b] b got TERM"), std::string::npos) << out;
  EXPECT_EQ(out.find("restart 1/"), std::string::npos) << "nothing restarts while stopping\n" << out;
  EXPECT_NE(out.find("[launch] signal in "), std::string::npos) << out;
  std::ifstream a(logs / "a.log");
  std::stringstream text;
  text << a.rdbuf();
  // Unprefixed, in order (sh may also report its killed `sleep` in between).
  EXPECT_EQ(text.str().rfind("a ready\n", 0), 0u) << text.str();
  EXPECT_NE(text.str().find("\na got TERM\n"), std::string::npos) << text.str();
  EXPECT_EQ(text.str().find("[a]"), std::string::npos) << text.str();
}

}  // namespace
