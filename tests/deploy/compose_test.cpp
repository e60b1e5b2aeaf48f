// docker/compose.yaml, docker/.env and docker/runtime-packages.sh against the repository:
// docker-compose accepts the file, every service runs a built app on existing config,
// the services are the processes of config/launch/demo.yaml, and the image's runtime
// package list holds no -dev package, the healthchecks fail without their service (DDS
// domain 90). No Docker engine needed.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "../common/child_process.hpp"
#include "compose_file.hpp"

namespace {

using gust::deploy::ComposeService;
using gust::testing::ChildProcess;

const std::string kSource = GUST_SOURCE_DIR;
const std::string kCompose = kSource + "/docker/compose.yaml";

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

bool is_file(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
bool is_dir(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// The first executable called NAME on PATH, "" if none.
std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  for (const auto& dir : split(path ? path : "", ':'))
    if (access((dir + "/" + name).c_str(), X_OK) == 0) return dir + "/" + name;
  return "";
}

// App targets of this build: "name=path;name=path".
std::map<std::string, std::string> app_targets() {
  std::map<std::string, std::string> apps;
  for (const auto& entry : split(GUST_APP_TARGETS, ';')) {
    const size_t eq = entry.find('=');
    apps[entry.substr(0, eq)] = entry.substr(eq + 1);
  }
  return apps;
}

struct LaunchProcess {
  std::string name, app, restart;
  std::vector<std::string> args;
};

std::vector<LaunchProcess> launch_processes(const std::string& file = "demo.yaml") {
  const YAML::Node root = YAML::LoadFile(kSource + "/config/launch/" + file);
  std::vector<LaunchProcess> out;
  for (const auto& p : root["processes"]) {
    LaunchProcess lp;
    lp.name = p["name"].as<std::string>();
    lp.app = p["app"] ? p["app"].as<std::string>() : p["command"].as<std::string>();
    lp.restart = p["restart"] ? p["restart"].as<std::string>() : "never";
    if (p["args"])
      for (const auto& a : p["args"]) lp.args.push_back(a.as<std::string>());
    out.push_back(lp);
  }
  return out;
}

// The value after `flag` in args, "" if absent.
std::string option(const std::vector<std::string>& args, const std::string& flag) {
  const auto it = std::find(args.begin(), args.end(), flag);
  return it != args.end() && it + 1 != args.end() ? *(it + 1) : "";
}

TEST(ComposeFile, DockerComposeConfigAccepts) {
  const std::string compose = find_on_path("docker-compose");
  if (compose.empty()) GTEST_SKIP() << "docker-compose is not installed (scripts/setup installs it): not validated";
  for (const std::string profile : {"sim", "vehicle", "px4", "ros2"}) {
    ChildProcess check({compose, "-f", kCompose, "--profile", profile, "config", "-q"}, "compose_config_" + profile + ".log");
    EXPECT_EQ(check.wait(60.0), 0) << "profile " << profile << ":\n" << check.output();
    EXPECT_EQ(check.output(), "") << "warnings for profile " << profile;
  }
  // And it rejects a broken file, so the check above means something.
  const std::string broken = "compose_broken.yaml";
  {
    std::ofstream out(broken);
    out << "services:\n  mapping:\n    image: gust\n    restart: sometimes\n    ipc: [host]\n";
  }
  ChildProcess bad({compose, "-f", broken, "config", "-q"}, "compose_config_broken.log");
  EXPECT_NE(bad.wait(60.0), 0) << bad.output();
}

TEST(ComposeFile, EnvSetsVehicleDomainAndProfile) {
  const auto vars = gust::deploy::read_env_file(kSource + "/docker/.env");
  ASSERT_TRUE(vars.count("GUST_VEHICLE"));
  ASSERT_TRUE(vars.count("GUST_DOMAIN"));
  ASSERT_TRUE(vars.count("GUST_DDS_PROFILE"));
  EXPECT_EQ(vars.at("GUST_VEHICLE"), "uav1");
  const int domain = std::stoi(vars.at("GUST_DOMAIN"));
  EXPECT_GE(domain, 0);
  EXPECT_LE(domain, 232) << "Fast DDS domain ids end at 232";
  for (const auto& [k, v] : vars) {
    EXPECT_EQ(v.find('"'), std::string::npos) << k << ": docker-compose 1.x keeps quotes in .env values";
    EXPECT_EQ(v.find('\''), std::string::npos) << k << ": docker-compose 1.x keeps quotes in .env values";
  }
}

TEST(ComposeFile, EveryServiceRunsABuiltAppOnExistingConfig) {
  const auto apps = app_targets();
  // Both DDS profiles the environment can choose.
  for (const std::string profile : {"local", "network"}) {
    const auto services = gust::deploy::load_compose(kCompose, {{"GUST_DDS_PROFILE", profile}});
    ASSERT_FALSE(services.empty());
    for (const ComposeService& s : services) {
      SCOPED_TRACE("service " + s.name + ", profile " + profile);
      ASSERT_FALSE(s.command.empty());
      const auto app = apps.find(s.command[0]);
      ASSERT_NE(app, apps.end()) << s.command[0] << " is not an app target of this build";
      EXPECT_TRUE(is_file(app->second)) << app->second;
      for (const gust::deploy::Mount& m : s.mounts) {
        if (!m.bind || m.target == "/etc/gust/keystore") continue;  // the keystore: below
        EXPECT_TRUE(is_file(m.source) || is_dir(m.source)) << "bind mount source " << m.source << " does not exist";
        EXPECT_EQ(m.source.rfind(kSource + "/config", 0), 0u) << m.source << ": only config/ is mounted";
      }
      // Every file the command names in the image's config folder is mounted and exists.
      int config_files = 0;
      for (const std::string& arg : s.command) {
        if (arg.rfind("/opt/gust/config/", 0) != 0) continue;
        const std::string host = gust::deploy::host_path(s, arg);
        EXPECT_FALSE(host.empty()) << arg << " is not under a mount of the service";
        EXPECT_TRUE(is_file(host)) << arg << " -> " << host << " does not exist";
        ++config_files;
      }
      const std::string flag = s.command[0] == "gust_sim" ? "--scenario" : "--config";
      if (!option(s.command, flag).empty()) {
        EXPECT_GE(config_files, 1);
      }
      // The DDS profile by environment, the namespace and domain from .env.
      const auto env = s.environment.find("FASTRTPS_DEFAULT_PROFILES_FILE");
      ASSERT_NE(env, s.environment.end()) << "no DDS profile in the environment";
      EXPECT_EQ(env->second, "/opt/gust/config/dds/" + profile + ".xml");
      EXPECT_TRUE(is_file(gust::deploy::host_path(s, env->second))) << env->second << " is not mounted";
      EXPECT_EQ(option(s.command, "--vehicle"), "uav1");
      EXPECT_FALSE(option(s.command, "--domain").empty());
      EXPECT_EQ(s.ipc, "host") << "the shared-memory transport needs one IPC namespace";
      EXPECT_EQ(s.network_mode, "host");
      // A healthcheck that runs something in the image.
      ASSERT_GE(s.healthcheck.size(), 2u) << "no healthcheck";
      if (s.healthcheck[0] == "CMD") {
        EXPECT_TRUE(s.healthcheck[1] == "test" || apps.count(s.healthcheck[1])) << s.healthcheck[1];
      } else {
        EXPECT_EQ(s.healthcheck[0], "CMD-SHELL");
        EXPECT_NE(s.healthcheck[1].find("gust_topic"), std::string::npos) << s.healthcheck[1];
      }
    }
  }
}

// DDS-Security: every service mounts GUST_KEYSTORE read-only at /etc/gust/keystore and
// takes GUST_SECURITY_DIR from the environment: off by default, on for every process at once.
TEST(ComposeFile, EveryServiceHasTheKeystoreAndTheSecuritySwitch) {
  const auto vars = gust::deploy::read_env_file(kSource + "/docker/.env");
  EXPECT_EQ(vars.at("GUST_SECURITY_DIR"), "") << "security is off unless asked for";
  EXPECT_EQ(vars.at("GUST_KEYSTORE"), "../build/keystore") << "scripts/security build/keystore: outside the sources";
  for (const bool on : {false, true}) {
    gust::deploy::Variables overrides = {{"GUST_KEYSTORE", "/srv/gust-keys"}};
    if (on) overrides["GUST_SECURITY_DIR"] = "/etc/gust/keystore";
    for (const ComposeService& s : gust::deploy::load_compose(kCompose, overrides)) {
      SCOPED_TRACE("service " + s.name + (on ? ", security on" : ", security off"));
      ASSERT_EQ(s.environment.count("GUST_SECURITY_DIR"), 1u);
      EXPECT_EQ(s.environment.at("GUST_SECURITY_DIR"), on ? "/etc/gust/keystore" : "");
      EXPECT_EQ(gust::deploy::host_path(s, "/etc/gust/keystore/nmpc/cert.pem"), "/srv/gust-keys/nmpc/cert.pem");
      EXPECT_EQ(std::find(s.command.begin(), s.command.end(), "--security"), s.command.end())
          << "the environment is the one switch";
    }
  }
  const std::string text = [] {
    std::ifstream in(kCompose);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  EXPECT_NE(text.find("${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro"), std::string::npos)
      << "the keystore is mounted read-only";
}

TEST(ComposeFile, ServicesAreTheLaunchFilesProcesses) {
  const auto services = gust::deploy::load_compose(kCompose);
  // demo.yaml's processes, plus the hardware interfaces of profiles px4 and ros2 (gust_px4
  // as config/launch/px4_peer.yaml runs it; gust_ros2_bridge is in no launch file).
  auto processes = launch_processes();
  for (const auto& p : launch_processes("px4_peer.yaml"))
    if (p.name == "px4") processes.push_back(p);
  std::set<std::string> service_names, process_names;
  for (const auto& s : services) service_names.insert(s.name);
  for (const auto& p : processes) process_names.insert(p.name);
  EXPECT_EQ(service_names.size(), services.size()) << "a service name appears twice";
  service_names.erase("ros2_bridge");
  EXPECT_EQ(service_names, process_names)
      << "docker/compose.yaml and config/launch/demo.yaml (+ px4_peer.yaml's px4) list different processes";
  for (const auto& s : services) {
    if (s.name == "px4" || s.name == "ros2_bridge") {
      EXPECT_EQ(s.profiles, std::vector<std::string>{s.name == "px4" ? "px4" : "ros2"}) << s.name;
    }
  }
  const std::map<std::string, std::string> restart_of{{"never", "no"}, {"on-failure", "on-failure"}, {"always", "always"}};
  for (const auto& p : processes) {
    const auto s = std::find_if(services.begin(), services.end(), [&](const auto& x) { return x.name == p.name; });
    if (s == services.end()) continue;
    SCOPED_TRACE("process " + p.name);
    ASSERT_FALSE(s->command.empty());
    EXPECT_EQ(s->command[0], p.app);
    ASSERT_TRUE(restart_of.count(p.restart)) << p.restart;
    EXPECT_EQ(s->restart, restart_of.at(p.restart));
    // The same config / scenario file as the launch file (the image path of the same file).
    for (const std::string flag : {"--config", "--scenario"}) {
      const std::string launch_file = option(p.args, flag);
      const std::string compose_file = option(s->command, flag);
      EXPECT_EQ(launch_file.empty(), compose_file.empty()) << flag;
      if (launch_file.empty() || compose_file.empty()) continue;
      EXPECT_EQ(gust::deploy::host_path(*s, compose_file), kSource + "/" + launch_file) << flag;
    }
    // An output file (the recorder's bag) has the same name, in the image's bag volume.
    const std::string launch_output = option(p.args, "-o");
    if (!launch_output.empty()) {
      const std::string out = option(s->command, "-o");
      EXPECT_EQ(out.substr(0, out.rfind('/') + 1), "/var/lib/gust/bags/");
      EXPECT_EQ(out.substr(out.rfind('/') + 1), launch_output.substr(launch_output.rfind('/') + 1));
    }
    // The mapper's state file lives in the image's mapping-state volume (the launch file
    // keeps it under build/): both or neither have one.
    const std::string launch_state = option(p.args, "--state-file");
    const std::string compose_state = option(s->command, "--state-file");
    EXPECT_EQ(launch_state.empty(), compose_state.empty()) << "--state-file";
    if (!compose_state.empty()) {
      EXPECT_EQ(compose_state.rfind("/var/lib/gust/mapping/", 0), 0u) << compose_state;
    }
    // The other launch args appear in order in the service's command (a gust_topic
    // command additionally names its DDS options before the subcommand).
    auto from = s->command.begin() + 1;
    for (const std::string& a : p.args) {
      const bool file_value = !a.empty() && (option(p.args, "--config") == a || option(p.args, "--scenario") == a ||
                                             option(p.args, "-o") == a || option(p.args, "--state-file") == a);
      if (a == "--config" || a == "--scenario" || file_value) continue;
      const auto at = std::find(from, s->command.end(), a);
      EXPECT_TRUE(at != s->command.end()) << "launch arg '" << a << "' missing (or out of order) in the service";
      if (at != s->command.end()) from = at + 1;
    }
  }
}

TEST(ComposeFile, ProfilesSeparateSimulationFromVehicle) {
  const auto services = gust::deploy::load_compose(kCompose);
  auto in = [&](const std::string& name, const std::string& profile) {
    for (const auto& s : services)
      if (s.name == name)
        return s.profiles.empty() || std::find(s.profiles.begin(), s.profiles.end(), profile) != s.profiles.end();
    return false;
  };
  for (const std::string c : {"mapping", "force_estimator", "frontend", "corridor", "nmpc"}) {
    EXPECT_TRUE(in(c, "sim")) << c;
    EXPECT_TRUE(in(c, "vehicle")) << c;
  }
  EXPECT_TRUE(in("sim", "sim"));
  EXPECT_FALSE(in("sim", "vehicle")) << "a real vehicle must never start the simulator";
  EXPECT_TRUE(in("record", "vehicle"));
}

// A healthcheck that cannot fail checks nothing: with no service on the domain (90),
// every service's check, run on the host as Docker would run it in the container, fails.
TEST(ComposeFile, HealthchecksFailWithoutTheirService) {
  const auto services = gust::deploy::load_compose(kCompose, {{"GUST_DOMAIN", "90"}});
  const std::string path = std::string(GUST_APPS_DIR) + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "");
  setenv("PATH", path.c_str(), 1);
  mkdir("deploy_health", 0755);
  std::vector<std::pair<std::string, std::unique_ptr<ChildProcess>>> checks;
  for (const ComposeService& s : services) {
    ASSERT_GE(s.healthcheck.size(), 2u) << s.name;
    setenv("FASTRTPS_DEFAULT_PROFILES_FILE",
           gust::deploy::host_path(s, s.environment.at("FASTRTPS_DEFAULT_PROFILES_FILE")).c_str(), 1);
    std::vector<std::string> argv;
    if (s.healthcheck[0] == "CMD-SHELL") {
      argv = {"/bin/sh", "-c", s.healthcheck[1]};
    } else {
      for (auto it = s.healthcheck.begin() + 1; it != s.healthcheck.end(); ++it) {
        std::string a = *it;
        if (a.rfind("/var/lib/gust/", 0) == 0) a = gust::deploy::host_path(s, a, "deploy_health");
        argv.push_back(a);
      }
      // ChildProcess does not search PATH.
      if (argv[0].find('/') == std::string::npos) argv[0] = find_on_path(argv[0]);
    }
    checks.emplace_back(s.name, std::make_unique<ChildProcess>(argv, "deploy_health/" + s.name + ".log"));
  }
  for (auto& [name, check] : checks) {
    const int rc = check->wait(30.0);
    EXPECT_GT(rc, 0) << "the healthcheck of " << name << " passed with nothing running:\n" << check->output();
  }
}

// No engine here to build the image: its structure, checked as text.
TEST(Dockerfile, BuildsWithSetupAndRunsSlimAsNonRoot) {
  std::ifstream in(kSource + "/docker/Dockerfile");
  ASSERT_TRUE(in);
  std::vector<std::vector<std::string>> stages;  // instruction lines per FROM
  std::string line, joined;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    joined += line;
    if (!joined.empty() && joined.back() == '\\') {
      joined.pop_back();
      continue;
    }
    if (joined.rfind("FROM ", 0) == 0) stages.emplace_back();
    if (!stages.empty()) stages.back().push_back(joined);
    joined.clear();
  }
  ASSERT_EQ(stages.size(), 2u) << "a build and a runtime stage";
  EXPECT_EQ(stages[0][0], "FROM debian:${DEBIAN_RELEASE} AS build");
  EXPECT_EQ(stages[1][0], "FROM debian:${DEBIAN_RELEASE}-slim AS runtime");
  auto has = [](const std::vector<std::string>& stage, const std::string& text) {
    return std::any_of(stage.begin(), stage.end(), [&](const auto& l) { return l.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(has(stages[0], "RUN scripts/setup"));
  EXPECT_TRUE(has(stages[0], "cmake --install"));
  EXPECT_TRUE(has(stages[0], "docker/runtime-packages.sh /opt/gust/bin/gust_*"));
  EXPECT_TRUE(is_file(kSource + "/scripts/setup"));
  EXPECT_FALSE(has(stages[1], "-dev")) << "the runtime stage installs development packages";
  EXPECT_FALSE(has(stages[1], "scripts/setup"));
  EXPECT_TRUE(has(stages[1], "xargs -a /opt/gust/share/runtime-packages.txt apt-get install"));
  EXPECT_TRUE(has(stages[1], "COPY --from=build /opt/gust/bin /opt/gust/bin"));
  EXPECT_TRUE(has(stages[1], "COPY --from=build /opt/gust/config /opt/gust/config"));
  EXPECT_EQ(stages[1].back().rfind("CMD ", 0), 0u);
  // The last USER before the command is the unprivileged one.
  std::string user;
  for (const auto& l : stages[1])
    if (l.rfind("USER ", 0) == 0) user = l.substr(5);
  EXPECT_EQ(user, "gust");
  std::ifstream args(kSource + "/docker/Dockerfile");
  std::string all((std::istreambuf_iterator<char>(args)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("ARG DEBIAN_RELEASE=bookworm\n"), std::string::npos);
}

TEST(RuntimePackages, AreTheRuntimeLibrariesOfTheApps) {
  std::vector<std::string> argv{kSource + "/docker/runtime-packages.sh"};
  for (const auto& [name, path] : app_targets()) argv.push_back(path);
  ChildProcess list(argv, "runtime_packages.log");
  ASSERT_EQ(list.wait(300.0), 0) << list.output();
  const auto packages = split(list.output(), '\n');
  const std::set<std::string> set(packages.begin(), packages.end());
  for (const std::string needed : {"libfastrtps2.9", "libfastcdr1", "libstdc++6", "libc6"})
    EXPECT_TRUE(set.count(needed)) << needed << " missing from:\n" << list.output();
  for (const auto& p : packages) {
    EXPECT_EQ(p.find("-dev"), std::string::npos) << p << " is a development package";
    EXPECT_EQ(p.find(' '), std::string::npos) << "not a package name: " << p;
  }
  // A binary that does not exist fails the image build instead of producing a short list.
  ChildProcess bad({kSource + "/docker/runtime-packages.sh", "/nonexistent/gust_nothing"}, "runtime_packages_bad.log");
  EXPECT_NE(bad.wait(60.0), 0) << bad.output();
}

}  // namespace
