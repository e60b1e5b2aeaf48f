// Every app's command-line errors exit 2 with a message naming the problem, before any
// DDS participant exists (so no domain id is needed): an unknown flag, a --config (or
// other input) file that does not exist, --domain out of range. CLI11's own codes
// (105-109) would make gust_launch restart a misconfigured process. --help and
// --version still exit 0.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;

const std::string kApps = GUST_APPS_DIR;
const std::string kScenario = GUST_SOURCE_DIR "/config/scenarios/hover.yaml";
const std::string kLaunch = GUST_SOURCE_DIR "/config/launch/demo.yaml";
const std::string kMissing = "/nonexistent/gust/missing.yaml";

std::set<std::string> built_apps() {
  std::set<std::string> out;
  std::stringstream ss(GUST_BUILT_APPS);
  std::string name;
  while (std::getline(ss, name, ','))
    if (!name.empty()) out.insert(name);
  return out;
}

struct AppCli {
  std::string app;
  std::vector<std::string> before;  // arguments before the one under test
  std::vector<std::string> after;   // and after it (a subcommand's required arguments)
  bool has_config = true;           // takes --config FILE
  bool has_domain = true;           // takes --domain ID
};

// Each app with arguments that are otherwise valid, so the error under test is the only one.
std::vector<AppCli> apps() {
  const std::string out = (std::filesystem::temp_directory_path() / ("gust_cli_" + std::to_string(getpid()) + ".db"));
  return {
      {"gust_sim", {"--scenario", kScenario, "--lockstep"}, {}},
      {"gust_mapping", {}, {}},
      {"gust_force_estimator", {}, {}},
      {"gust_frontend", {}, {}},
      {"gust_corridor", {}, {}},
      {"gust_nmpc", {}, {}},
      {"gust_record", {"-o", out}, {}},
      {"gust_viz", {}, {}},
      {"gust_ros2_bridge", {}, {}},
      {"gust_px4", {}, {}},
      {"gust_replay", {kScenario, "--lockstep"}, {}, false},
      {"gust_topic", {}, {"list"}, false},
      {"gust_launch", {kLaunch, "--dry-run"}, {}, false},
      {"gust_bag", {"info", kScenario}, {}, false, false},
      {"gust_bench", {"--scenario", kScenario}, {}, false, false},
  };
}

struct RunResult {
  int code;
  std::string output;
};

RunResult run(const AppCli& a, const std::vector<std::string>& args, const std::string& tag) {
  std::vector<std::string> argv = {kApps + "/" + a.app};
  // Common options go first (gust_topic takes them before its subcommand).
  argv.insert(argv.end(), args.begin(), args.end());
  argv.insert(argv.end(), a.before.begin(), a.before.end());
  argv.insert(argv.end(), a.after.begin(), a.after.end());
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("gust_cli_" + std::to_string(getpid()) + "_" + a.app + "_" + tag + ".log"))
                              .string();
  ChildProcess p(argv, log);
  const int code = p.wait(30.0);
  return {code, p.output()};
}

void expect_exit_2_naming(const AppCli& a, const std::vector<std::string>& args, const std::string& tag,
                          const std::vector<std::string>& named) {
  SCOPED_TRACE(a.app + " " + tag);
  const RunResult r = run(a, args, tag);
  EXPECT_EQ(r.code, 2) << r.output;
  for (const auto& n : named) EXPECT_NE(r.output.find(n), std::string::npos) << "no '" << n << "' in:\n" << r.output;
  EXPECT_NE(r.output.find(a.app + ": "), std::string::npos) << r.output;
}

class AppCliErrors : public ::testing::Test {
 protected:
  void SetUp() override {
    built_ = built_apps();
    ASSERT_FALSE(built_.empty());
  }
  std::set<std::string> built_;
};

TEST_F(AppCliErrors, AnUnknownFlagExitsTwoNamingIt) {
  for (const auto& a : apps()) {
    if (!built_.count(a.app)) continue;
    AppCli with_flag = a;
    with_flag.after.push_back("--no-such-flag");
    expect_exit_2_naming(with_flag, {}, "flag", {"--no-such-flag"});
  }
}

TEST_F(AppCliErrors, AMissingConfigOrInputFileExitsTwoNamingIt) {
  for (const auto& a : apps()) {
    if (!built_.count(a.app)) continue;
    if (a.has_config) {
      expect_exit_2_naming(a, {"--config", kMissing}, "config", {"--config", kMissing});
      continue;
    }
    // The apps without --config: their input file instead.
    AppCli b = a;
    if (a.app == "gust_replay") b.before = {kMissing, "--lockstep"};
    if (a.app == "gust_launch") b.before = {kMissing, "--dry-run"};
    if (a.app == "gust_bag") b.before = {"info", kMissing};
    if (a.app == "gust_bench") b.before = {"--scenario", kMissing};
    if (a.app == "gust_topic") b.before = {"--dds-profile", kMissing};  // its only file option
    expect_exit_2_naming(b, {}, "file", {kMissing});
  }
}

TEST_F(AppCliErrors, ADomainOutOfRangeExitsTwoNamingIt) {
  int checked = 0;
  for (const auto& a : apps()) {
    if (!built_.count(a.app) || !a.has_domain) continue;
    expect_exit_2_naming(a, {"--domain", "999"}, "domain", {"--domain", "999"});
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

TEST_F(AppCliErrors, AnUnknownWireNamingExitsTwoNamingIt) {
  for (const auto& a : apps()) {
    if (!built_.count(a.app) || !a.has_domain) continue;
    expect_exit_2_naming(a, {"--wire", "ros3"}, "wire", {"--wire", "ros3"});
  }
}

TEST_F(AppCliErrors, HelpAndVersionStillExitZero) {
  for (const auto& a : apps()) {
    if (!built_.count(a.app)) continue;
    for (const char* flag : {"--help", "--version"}) {
      SCOPED_TRACE(a.app + " " + flag);
      ChildProcess p({kApps + "/" + a.app, flag},
                     (std::filesystem::temp_directory_path() / ("gust_cli_" + a.app + "_help.log")).string());
      EXPECT_EQ(p.wait(30.0), 0) << p.output();
    }
  }
}

TEST_F(AppCliErrors, ADuplicateConfigKeyExitsTwoNamingKeyAndLines) {
  if (!built_.count("gust_mapping")) GTEST_SKIP() << "gust_mapping not built";
  const std::string path =
      (std::filesystem::temp_directory_path() / ("gust_cli_dup_" + std::to_string(getpid()) + ".yaml")).string();
  std::ofstream(path) << "map:\n  resolution: 0.1\n  resolution: -4\n";
  const RunResult r = run({"gust_mapping", {"--config", path}, {}}, {}, "dup");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(path + ": duplicate key 'map.resolution' at line 3 (first at line 2)"), std::string::npos)
      << r.output;
  std::filesystem::remove(path);
}

}  // namespace
