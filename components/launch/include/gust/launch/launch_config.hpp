// Launch files (config/launch/*.yaml): a set of processes for the Supervisor, loaded
// strictly through gust::ConfigNode (unknown keys rejected, errors name the key).
//
//   name: demo                       # required
//   domain: 100                      # DDS domain id given to every app (default 0)
//   dds_profile: config/dds/local.xml  # Fast DDS profiles given to every app (default none)
//   security: build/keystore         # DDS-Security keystore (scripts/security) given to every
//                                    # app as --security DIR (default none: security off)
//   stop_timeout_s: 5                # SIGINT, then SIGKILL after this long
//   processes:
//     - name: mapping                # required: [A-Za-z0-9_-]+, unique
//       app: gust_mapping            # a Gust app in the build's apps folder, or
//       command: /bin/sh             # any program (a path relative to the root, or on PATH)
//       args: [--config, config/mapping.yaml]
//       dds_args: append             # append | prepend | none: where `--domain D
//                                    # --dds-profile P [--security DIR]` go (default: append for an app,
//                                    # none for a command; prepend for apps with subcommands)
//       restart: on-failure          # never | on-failure | always (default never); an
//                                    # app exiting with 2 (bad config) is not restarted
//       max_restarts: 5              # per process over the launch
//       restart_delay_s: 0.5         # first backoff, doubled per restart ...
//       restart_delay_max_s: 8       # ... up to this
//       required: true               # fails for good -> the launch stops, exit non-zero
//       ends_launch: false           # exits -> everything stops, the launch exits with its code
//       start_delay_s: 0             # start this long after the launch began
//       nice: 0                      # [-20, 19] added to the launch's nice value (negative:
//                                    # more CPU when the machine is loaded; needs CAP_SYS_NICE)
//       enabled: true                # false: not started (e.g. --set record.enabled=false)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gust/launch/supervisor.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::launch {

enum class DdsArgs { kAppend, kPrepend, kNone };
const char* to_string(DdsArgs d);

struct ProcessConfig {
  std::string name;
  std::string app;
  std::string command;
  std::vector<std::string> args;
  DdsArgs dds_args = DdsArgs::kAppend;
  RestartPolicy restart = RestartPolicy::kNever;
  int max_restarts = 5;
  double restart_delay_s = 0.5;
  double restart_delay_max_s = 8.0;
  bool required = true;
  bool ends_launch = false;
  double start_delay_s = 0.0;
  int nice = 0;
  bool enabled = true;
};

struct LaunchConfigIssue {
  std::string key;  // "processes[2].restart_delay_max_s", "processes" ...
  std::string message;
};

struct LaunchConfig {
  std::string name;
  int domain = 0;
  std::string dds_profile;
  std::string security;  // keystore folder, "" -> off
  double stop_timeout_s = 5.0;
  std::vector<ProcessConfig> processes;  // in start order, disabled ones included

  // Cross-field rules: unique names, exactly one of app/command, backoff order ...
  std::optional<LaunchConfigIssue> validate() const;
  // Reads every key (the caller calls root.finish()); throws ConfigError naming the key.
  static LaunchConfig load(const ConfigNode& root);
};

// A launch file with command-line overrides applied before the strict load:
//   "NAME.KEY=VALUE"   sets KEY of process NAME (VALUE is YAML: restart=never, args=[-v, 2])
//   "NAME.args+=VALUE" appends VALUE (a scalar or a list) to its args
//   "KEY=VALUE"        sets a top-level key (domain=5)
// Throws ConfigError naming the file, the override or the key.
LaunchConfig load_launch_file(const std::string& path, const std::vector<std::string>& overrides = {});
LaunchConfig load_launch_string(const std::string& text, const std::string& origin,
                                const std::vector<std::string>& overrides = {});

struct ResolveOptions {
  std::string apps_dir;       // where `app` names are found (the build's apps folder)
  std::string root_dir;       // working directory of every process; relative paths resolve here
  std::optional<int> domain;  // replaces the file's domain
  std::optional<std::string> security;  // replaces the file's security folder ("" -> off)
};

// The Supervisor's specs for the enabled processes: `app` resolved to apps_dir/<app>,
// the DDS arguments placed per dds_args; an app's exit code 2 (bad configuration or
// command line, the Gust apps' convention) is final: it is never restarted. Throws ConfigError when an app or command is
// missing or not executable, or the profile file or security folder is missing, naming the process.
std::vector<ProcessSpec> make_process_specs(const LaunchConfig& config, const ResolveOptions& options);

}  // namespace gust::launch
