// gust_launch: starts and supervises the processes of a launch file.
//   gust_launch config/launch/demo.yaml                       the whole stack, real time
//   gust_launch config/launch/demo.yaml --domain 7 --log-dir build/demo-logs
//   gust_launch config/launch/demo.yaml --set sim.args+=[--seed,3] --set record.enabled=false
//   gust_launch config/launch/demo.yaml --dry-run             print the commands only
//   gust_launch config/launch/demo.yaml --security build/keystore   DDS-Security on (scripts/security)
//   gust_launch config/launch/demo.yaml --wire ros2           every process on ROS 2 names (docs/ros2.md)
// Every line a process prints comes out as "[name] line"; the supervisor's own as
// "[launch] ...". Exit code: the ends_launch process's (the sim), non-zero when a required
// process fails for good, 128 + signal after SIGINT/SIGTERM, 2 for a bad launch file.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/core/config.hpp"
#include "gust/launch/launch_config.hpp"
#include "gust/launch/supervisor.hpp"

namespace {

namespace fs = std::filesystem;

// The folder holding this executable: the build's apps folder when run from a build.
std::string own_dir(const char* argv0) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) return self.parent_path().string();
  return fs::absolute(argv0).parent_path().string();
}

std::string quoted(const std::string& a) {
  if (!a.empty() && a.find_first_of(" '\"{}[]$\\*?;&|<>()") == std::string::npos) return a;
  std::string q = "'";
  for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", s);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_launch: start a set of Gust processes from a launch file, prefix their output, restart them "
               "per policy, forward SIGINT/SIGTERM and stop them all cleanly",
               "gust_launch"};
  std::string launch_file;
  int domain = -1;
  std::string build_dir;
  std::string root_dir;
  std::string log_dir;
  std::string security;
  std::vector<std::string> overrides;
  double stop_timeout_s = -1;
  bool dry_run = false;
  cli.add_option("launch_file", launch_file, "launch file (config/launch/*.yaml)")->required()->check(CLI::ExistingFile);
  cli.add_option("--domain", domain, "DDS domain id for every process (default: the file's)")->check(CLI::Range(0, 232));
  cli.add_option("--build-dir", build_dir,
                 "build folder whose apps/ holds the Gust apps (default: the folder of this gust_launch)");
  cli.add_option("--root", root_dir,
                 "working directory of every process; relative paths in the launch file resolve there (default: "
                 "the current directory)")
      ->check(CLI::ExistingDirectory);
  CLI::Option* security_option = cli.add_option("--security", security,
                 "DDS-Security keystore (scripts/security) given to every app as --security DIR (default: the "
                 "file's security key; apps also read $GUST_SECURITY_DIR)");
  std::string wire;
  cli.add_option("--wire", wire,
                 "wire naming of every process: gust or ros2 (given to them as GUST_WIRE; default: $GUST_WIRE, "
                 "else gust)")
      ->check(CLI::IsMember({"gust", "ros2"}));
  cli.add_option("--log-dir", log_dir, "also write <name>.log per process and launch.log (everything) here");
  cli.add_option("--set", overrides,
                 "override before loading: NAME.KEY=VALUE (YAML value), NAME.args+=VALUE (append), KEY=VALUE; "
                 "repeatable")
      ->allow_extra_args(false);
  cli.add_option("--stop-timeout", stop_timeout_s, "seconds between SIGINT and SIGKILL when stopping (default: "
                                                   "the file's stop_timeout_s)")
      ->check(CLI::NonNegativeNumber);
  cli.add_flag("--dry-run", dry_run, "print each process's command line and exit");
  cli.set_version_flag("--version", std::string("gust_launch ") + gust::version_string());
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  // The processes inherit the environment: GUST_WIRE is every app's --wire default.
  if (!wire.empty()) setenv("GUST_WIRE", wire.c_str(), 1);
  gust::launch::LaunchConfig config;
  std::vector<gust::launch::ProcessSpec> specs;
  try {
    config = gust::launch::load_launch_file(launch_file, overrides);
    gust::launch::ResolveOptions resolve;
    resolve.apps_dir = build_dir.empty() ? own_dir(argv[0]) : (fs::path(build_dir) / "apps").string();
    resolve.root_dir = root_dir;
    if (domain >= 0) resolve.domain = domain;
    if (security_option->count() > 0) resolve.security = security;
    specs = gust::launch::make_process_specs(config, resolve);
  } catch (const gust::ConfigError& e) {
    std::cerr << "gust_launch: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "gust_launch: " << e.what() << "\n";
    return 2;
  }

  if (dry_run) {
    for (const auto& s : specs) {
      std::string cmd;
      for (const auto& a : s.argv) cmd += (cmd.empty() ? "" : " ") + quoted(a);
      std::printf("%s: %s  (restart %s, %s%s%s)\n", s.name.c_str(), cmd.c_str(), to_string(s.restart),
                  s.required ? "required" : "optional", s.ends_launch ? ", ends the launch" : "",
                  s.start_delay_s > 0 ? (", after " + seconds_text(s.start_delay_s) + " s").c_str() : "");
    }
    return 0;
  }

  gust::launch::SupervisorOptions options;
  options.stop_timeout_s = stop_timeout_s >= 0 ? stop_timeout_s : config.stop_timeout_s;
  options.log_dir = log_dir;
  std::printf("[launch] %s: %zu processes, DDS domain %d, gust_launch %s (pid %d)\n", config.name.c_str(),
              specs.size(), domain >= 0 ? domain : config.domain, gust::version_string(), static_cast<int>(getpid()));
  std::fflush(stdout);
  gust::launch::Supervisor supervisor(specs, options);
  const gust::launch::LaunchSummary summary = supervisor.run();
  for (const auto& p : summary.processes)
    std::printf("[launch] %-16s %d start(s), %d restart(s), last status %d%s%s\n", p.name.c_str(), p.starts,
                p.restarts, p.last_status, p.failed_for_good ? ", failed" : "",
                p.killed_on_stop ? ", killed on stop" : "");
  std::printf("[launch] %s in %.1f s, exit code %d\n", to_string(summary.termination), summary.wall_time_s,
              summary.exit_code);
  std::fflush(stdout);
  return summary.exit_code;
}
