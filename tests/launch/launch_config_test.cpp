// Launch files: the demo loads, every key is checked strictly and errors name it,
// --set overrides, and specs resolve apps, commands and the DDS arguments.
#include "gust/launch/launch_config.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "gust/core/config.hpp"

namespace {

using gust::ConfigError;
using gust::launch::DdsArgs;
using gust::launch::LaunchConfig;
using gust::launch::load_launch_string;
using gust::launch::RestartPolicy;

const char* kMinimal = R"(
name: t
processes:
  - name: a
    command: /bin/true
)";

// The ConfigError message for `text` (with overrides), "" if it loads.
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load_launch_string(text, "t.yaml", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(LaunchConfig, TheDemoLaunchFileLoadsWithItsProcessesInOrder) {
  const LaunchConfig c = gust::launch::load_launch_file(GUST_SOURCE_DIR "/config/launch/demo.yaml");
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.domain, 100);
  EXPECT_EQ(c.dds_profile, "config/dds/local.xml");
  std::vector<std::string> names;
  for (const auto& p : c.processes) names.push_back(p.name);
  const std::vector<std::string> expected = {"mapping", "force_estimator", "frontend", "corridor",
                                             "nmpc",    "record",          "sim",      "goal"};
  EXPECT_EQ(names, expected);
  for (const auto& p : c.processes) {
    EXPECT_TRUE(p.command.empty()) << p.name << ": the demo runs Gust apps only";
    EXPECT_EQ(p.app.rfind("gust_", 0), 0u) << p.name;
  }
  const auto& sim = c.processes[6];
  EXPECT_TRUE(sim.ends_launch);
  EXPECT_EQ(sim.restart, RestartPolicy::kNever);
  const auto& frontend = c.processes[2];
  EXPECT_EQ(frontend.restart, RestartPolicy::kOnFailure);
  EXPECT_GE(frontend.max_restarts, 1);
  EXPECT_TRUE(frontend.required);
  EXPECT_EQ(c.processes[7].dds_args, DdsArgs::kPrepend) << "gust_topic takes the DDS options before its subcommand";
}

// The goal process sends the sim scenario's first goal (scripts/demo sets both from
// GUST_DEMO_SCENARIO; a plain `gust_launch config/launch/demo.yaml` relies on this).
TEST(LaunchConfig, TheDemoGoalIsTheDemoScenariosGoal) {
  const LaunchConfig c = gust::launch::load_launch_file(GUST_SOURCE_DIR "/config/launch/demo.yaml");
  std::string scenario;
  std::vector<std::string> goal_args;
  for (const auto& p : c.processes) {
    if (p.name == "sim")
      for (size_t i = 0; i + 1 < p.args.size(); ++i)
        if (p.args[i] == "--scenario") scenario = p.args[i + 1];
    if (p.name == "goal") goal_args = p.args;
  }
  ASSERT_FALSE(scenario.empty());
  ASSERT_GE(goal_args.size(), 3u);
  EXPECT_EQ(goal_args[0], "pub");
  EXPECT_EQ(goal_args[1], "goal");
  EXPECT_NE(std::find(goal_args.begin(), goal_args.end(), "--keep"), goal_args.end())
      << "a restarted frontend needs the goal still published";
  const YAML::Node sent = YAML::Load(goal_args[2]);
  const YAML::Node wanted = YAML::LoadFile(std::string(GUST_SOURCE_DIR) + "/" + scenario)["goals"][0]["position"];
  ASSERT_TRUE(wanted.IsSequence()) << scenario;
  EXPECT_EQ(sent["x"].as<double>(), wanted[0].as<double>());
  EXPECT_EQ(sent["y"].as<double>(), wanted[1].as<double>());
  EXPECT_EQ(sent["z"].as<double>(), wanted[2].as<double>());
}

TEST(LaunchConfig, DefaultsAreDocumented) {
  const LaunchConfig c = load_launch_string(kMinimal, "t.yaml");
  ASSERT_EQ(c.processes.size(), 1u);
  const auto& p = c.processes[0];
  EXPECT_EQ(c.domain, 0);
  EXPECT_EQ(c.stop_timeout_s, 5.0);
  EXPECT_EQ(p.restart, RestartPolicy::kNever);
  EXPECT_EQ(p.dds_args, DdsArgs::kNone) << "commands get no DDS arguments unless asked";
  EXPECT_TRUE(p.required);
  EXPECT_FALSE(p.ends_launch);
  EXPECT_TRUE(p.enabled);
  EXPECT_EQ(p.max_restarts, 5);
  const LaunchConfig app = load_launch_string("name: t\nprocesses:\n  - {name: m, app: gust_mapping}\n", "t.yaml");
  EXPECT_EQ(app.processes[0].dds_args, DdsArgs::kAppend);
}

TEST(LaunchConfig, UnknownKeysAreRejectedNamingThem) {
  EXPECT_NE(error_of(std::string(kMinimal) + "    restrat: never\n")
                .find("t.yaml: unknown key 'processes[0].restrat' (allowed here: "),
            std::string::npos)
      << error_of(std::string(kMinimal) + "    restrat: never\n");
  EXPECT_NE(error_of(std::string(kMinimal) + "domian: 3\n").find("unknown key 'domian'"), std::string::npos);
}

TEST(LaunchConfig, BadValuesNameTheKeyAndWhatIsAllowed) {
  const std::string restart = error_of(std::string(kMinimal) + "    restart: sometimes\n");
  EXPECT_NE(restart.find("key 'processes[0].restart'"), std::string::npos) << restart;
  EXPECT_NE(restart.find("never, on-failure, always"), std::string::npos) << restart;
  EXPECT_NE(error_of("processes: []\n").find("key 'name': required key is missing"), std::string::npos);
  EXPECT_NE(error_of("name: t\n").find("key 'processes': required key is missing"), std::string::npos);
  EXPECT_NE(error_of("name: t\nprocesses: []\n").find("key 'processes': must list at least one process"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "domain: 400\n").find("key 'domain'"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "    max_restarts: -1\n").find("key 'processes[0].max_restarts'"),
            std::string::npos);
  const std::string backoff = error_of(std::string(kMinimal) + "    restart_delay_s: 2\n    restart_delay_max_s: 1\n");
  EXPECT_NE(backoff.find("key 'processes[0].restart_delay_max_s': 1 must be in [restart_delay_s (2), 3600] s"),
            std::string::npos)
      << backoff;
  EXPECT_NE(error_of(std::string(kMinimal) + "    args: {a: 1}\n").find("key 'processes[0].args'"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "    nice: -30\n").find("key 'processes[0].nice'"), std::string::npos);
}

TEST(LaunchConfig, CrossFieldRulesNameTheProcess) {
  const std::string both = error_of("name: t\nprocesses:\n  - {name: a, app: gust_sim, command: /bin/true}\n");
  EXPECT_NE(both.find("key 'processes[0].command': process 'a' needs exactly one of app"), std::string::npos) << both;
  const std::string neither = error_of("name: t\nprocesses:\n  - {name: a}\n");
  EXPECT_NE(neither.find("key 'processes[0].app': process 'a' needs exactly one of app"), std::string::npos) << neither;
  const std::string dup = error_of("name: t\nprocesses:\n  - {name: a, command: x}\n  - {name: a, command: y}\n");
  EXPECT_NE(dup.find("key 'processes[1].name': 'a' is used by an earlier process"), std::string::npos) << dup;
  const std::string bad_name = error_of("name: t\nprocesses:\n  - {name: 'my proc', command: x}\n");
  EXPECT_NE(bad_name.find("key 'processes[0].name': 'my proc' must be letters"), std::string::npos) << bad_name;
  const std::string path_app = error_of("name: t\nprocesses:\n  - {name: a, app: build/apps/gust_sim}\n");
  EXPECT_NE(path_app.find("must be an app name"), std::string::npos) << path_app;
  const std::string ends = error_of("name: t\nprocesses:\n  - {name: s, command: x, ends_launch: true, restart: always}\n");
  EXPECT_NE(ends.find("key 'processes[0].restart': 'always' with ends_launch"), std::string::npos) << ends;
  const std::string none = error_of("name: t\nprocesses:\n  - {name: s, command: x, enabled: false}\n");
  EXPECT_NE(none.find("every process is disabled"), std::string::npos) << none;
}

TEST(LaunchConfig, OverridesSetAppendAndNameWhatIsWrong) {
  const std::string text = "name: t\ndomain: 3\nprocesses:\n  - {name: a, command: x, args: [one]}\n"
                           "  - {name: b, command: y}\n";
  const LaunchConfig c = load_launch_string(
      text, "t.yaml", {"a.restart=always", "a.args+=two", "a.args+=[three, '{id: 1, x: 2}']", "b.enabled=false",
                       "b.args+=solo", "domain=9"});
  EXPECT_EQ(c.domain, 9);
  EXPECT_EQ(c.processes[0].restart, RestartPolicy::kAlways);
  const std::vector<std::string> args = {"one", "two", "three", "{id: 1, x: 2}"};
  EXPECT_EQ(c.processes[0].args, args);
  EXPECT_FALSE(c.processes[1].enabled);
  EXPECT_EQ(c.processes[1].args, std::vector<std::string>{"solo"});
  const LaunchConfig replaced = load_launch_string(text, "t.yaml", {"a.args=[x, y]"});
  EXPECT_EQ(replaced.processes[0].args, (std::vector<std::string>{"x", "y"}));

  EXPECT_EQ(error_of(text, {"c.restart=never"}), "t.yaml: --set 'c.restart=never': no process named 'c' (processes: a, b)");
  EXPECT_EQ(error_of(text, {"a.restart"}),
            "t.yaml: --set 'a.restart': expected NAME.KEY=VALUE, NAME.args+=VALUE or KEY=VALUE");
  EXPECT_EQ(error_of(text, {"a.restart+=never"}), "t.yaml: --set 'a.restart+=never': '+=' only applies to args");
  const std::string typo = error_of(text, {"a.restrat=never"});
  EXPECT_NE(typo.find("t.yaml (with --set): unknown key 'processes[0].restrat'"), std::string::npos) << typo;
}

TEST(LaunchConfig, DuplicateKeysAreErrorsWithAndWithoutOverrides) {
  // The second 'restart' is invalid; without the check the first would be used silently.
  const std::string text = "name: t\nprocesses:\n  - name: a\n    command: x\n    restart: never\n"
                           "    restart: sometimes\n";
  const std::string expected = "t.yaml: duplicate key 'processes[0].restart' at line 6 (first at line 5)";
  EXPECT_EQ(error_of(text), expected);
  // --set re-emits the document: the lines named are still those of the file.
  EXPECT_EQ(error_of(text, {"a.args+=one"}), expected);
  EXPECT_EQ(error_of(kMinimal, {"a.args=[{k: 1, k: 2}]"}),
            "t.yaml: --set 'a.args=[{k: 1, k: 2}]': the value is not valid: the value: duplicate key '[0].k' at "
            "line 1, column 9 (first at line 1, column 3)");
}

class Specs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("gust_launch_specs_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_ / "apps");
    for (const char* app : {"gust_sim", "gust_topic"}) {
      std::ofstream(dir_ / "apps" / app) << "#!/bin/sh\n";
      chmod((dir_ / "apps" / app).c_str(), 0755);
    }
    std::ofstream(dir_ / "apps" / "gust_unbuilt") << "not executable\n";
    std::filesystem::create_directories(dir_ / "config");
    std::ofstream(dir_ / "config" / "dds.xml") << "<dds/>\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  gust::launch::ResolveOptions options() const {
    gust::launch::ResolveOptions o;
    o.apps_dir = (dir_ / "apps").string();
    o.root_dir = dir_.string();
    return o;
  }
  std::filesystem::path dir_;
};

TEST_F(Specs, AppsResolveInTheAppsFolderWithTheDdsArgumentsPlacedPerProcess) {
  const LaunchConfig c = load_launch_string(R"(
name: t
domain: 42
dds_profile: config/dds.xml
processes:
  - {name: sim, app: gust_sim, args: [--json], ends_launch: true, restart: never, start_delay_s: 2, nice: -5}
  - {name: goal, app: gust_topic, args: [pub, goal, '{x: 1}'], dds_args: prepend}
  - {name: shell, command: /bin/sh, args: [-c, 'echo hi']}
  - {name: off, command: /bin/sh, enabled: false}
)",
                                            "t.yaml");
  auto o = options();
  const auto specs = gust::launch::make_process_specs(c, o);
  ASSERT_EQ(specs.size(), 3u) << "disabled processes are left out";
  const std::string profile = (dir_ / "config" / "dds.xml").string();
  const std::string apps = (dir_ / "apps").string();
  EXPECT_EQ(specs[0].argv,
            (std::vector<std::string>{apps + "/gust_sim", "--json", "--domain", "42", "--dds-profile", profile}));
  EXPECT_EQ(specs[1].argv, (std::vector<std::string>{apps + "/gust_topic", "--domain", "42", "--dds-profile", profile,
                                                     "pub", "goal", "{x: 1}"}));
  EXPECT_EQ(specs[2].argv, (std::vector<std::string>{"/bin/sh", "-c", "echo hi"}));
  EXPECT_EQ(specs[0].final_exit_codes, std::vector<int>{2}) << "an app's bad config is not retried";
  EXPECT_TRUE(specs[2].final_exit_codes.empty()) << "a command's exit codes mean nothing to the launch";
  EXPECT_TRUE(specs[0].ends_launch);
  EXPECT_EQ(specs[0].start_delay_s, 2.0);
  EXPECT_EQ(specs[0].nice, -5);
  EXPECT_EQ(specs[1].nice, 0);
  EXPECT_EQ(specs[0].working_dir, dir_.string());
  EXPECT_EQ(gust::launch::validate(specs), "");

  o.domain = 7;
  EXPECT_EQ(gust::launch::make_process_specs(c, o)[0].argv[3], "7") << "--domain replaces the file's";
}

TEST_F(Specs, MissingAppsCommandsAndProfilesNameTheProcess) {
  auto expect_error = [&](const std::string& yaml, const std::string& part) {
    try {
      gust::launch::make_process_specs(load_launch_string(yaml, "t.yaml"), options());
      ADD_FAILURE() << "no error for " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_error("name: t\nprocesses:\n  - {name: m, app: gust_mapping}\n",
               "t: process 'm': app " + (dir_ / "apps" / "gust_mapping").string() + " is not built");
  expect_error("name: t\nprocesses:\n  - {name: u, app: gust_unbuilt}\n", "process 'u': app ");
  expect_error("name: t\nprocesses:\n  - {name: c, command: scripts/none}\n",
               "process 'c': command " + (dir_ / "scripts" / "none").string() + " is not executable");
  expect_error("name: t\ndds_profile: config/missing.xml\nprocesses:\n  - {name: s, app: gust_sim}\n",
               "dds_profile " + (dir_ / "config" / "missing.xml").string() + " does not exist");
  expect_error("name: t\nsecurity: build/no-keystore\nprocesses:\n  - {name: s, app: gust_sim}\n",
               "security " + (dir_ / "build" / "no-keystore").string() + " is not a directory");
}

TEST_F(Specs, TheSecurityFolderGoesWithTheDdsArgumentsToEveryAppAndTheFlagReplacesIt) {
  std::filesystem::create_directories(dir_ / "keys");
  std::filesystem::create_directories(dir_ / "other");
  const LaunchConfig c = load_launch_string(R"(
name: t
security: keys
processes:
  - {name: sim, app: gust_sim}
  - {name: goal, app: gust_topic, args: [pub, goal, '{x: 1}'], dds_args: prepend}
  - {name: shell, command: /bin/sh, args: [-c, 'echo hi']}
)",
                                            "t.yaml");
  auto o = options();
  const std::string apps = (dir_ / "apps").string();
  const std::string keys = (dir_ / "keys").string();
  auto specs = gust::launch::make_process_specs(c, o);
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].argv, (std::vector<std::string>{apps + "/gust_sim", "--domain", "0", "--security", keys}));
  EXPECT_EQ(specs[1].argv, (std::vector<std::string>{apps + "/gust_topic", "--domain", "0", "--security", keys, "pub",
                                                     "goal", "{x: 1}"}));
  EXPECT_EQ(specs[2].argv, (std::vector<std::string>{"/bin/sh", "-c", "echo hi"})) << "commands get no DDS arguments";
  o.security = (dir_ / "other").string();
  EXPECT_EQ(gust::launch::make_process_specs(c, o)[0].argv.back(), (dir_ / "other").string());
  o.security = "";
  EXPECT_EQ(gust::launch::make_process_specs(c, o)[0].argv.size(), 3u) << "--security '' turns it off";
}

}  // namespace
