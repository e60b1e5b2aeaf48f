// What every apps/gust_<name> main() shares: the command-line parsing, the common
// flags, DDS bus options, SIGINT/SIGTERM handling and the exit-code convention
//   0 ok (also --help, --version), 1 runtime failure, 2 bad config or command line
// (unknown flag, bad value, missing or nonexistent file, --domain out of range: never
// CLI11's own codes 105-109, which gust_launch would take for a crash and restart).
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "gust/core/config.hpp"
#include "gust/core/dds_bus.hpp"

namespace gust {

struct AppOptions {
  std::string config;            // --config FILE (component YAML)
  std::string vehicle = "uav1";  // --vehicle NAME, topic namespace
  int domain = 0;                // --domain ID
  std::string dds_profile;       // --dds-profile FILE (else FASTRTPS_DEFAULT_PROFILES_FILE)
  std::string log_level = "info";
  std::string security;          // --security DIR (else $GUST_SECURITY_DIR): DDS-Security keystore
  std::string identity;          // --identity NAME: its identity (default: the app's, see below)
  std::string wire = "gust";     // --wire gust|ros2 (else $GUST_WIRE): topic/type naming on the wire
};

const char* version_string();

// Parses the command line. nullopt: go on. Otherwise main() returns the code given:
// 0 after printing --help or --version, 2 after "<app>: <what is wrong>" on stderr.
//   if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv);

// --config, --vehicle, --domain, --dds-profile, --log-level, --security, --identity, --wire,
// --version.
void add_common_options(CLI::App& app, AppOptions* options, bool with_config = true);

// The bus options of app `participant_name` ("gust_nmpc"). With --security the
// identity is --identity or the app's name without "gust_" (gust_topic: "mission");
// --identity without --security throws ConfigError (exit 2 in run_main). --wire gives
// DdsBusOptions::wire (gust/core/wire_naming.hpp).
DdsBusOptions make_dds_options(const AppOptions& options, const std::string& participant_name);

// The DDS-Security identity of an app: "gust_nmpc" -> "nmpc", "gust_topic" -> "mission".
std::string default_identity(const std::string& app_name);

// Installs SIGINT/SIGTERM handlers that set the returned flag (async-signal-safe).
const std::atomic<bool>& install_stop_signals();

// The file given with --config, or (empty path) an empty document so every key takes
// its documented default; logs which.
ConfigNode load_config(const std::string& path);

// Runs body after setting up logging; turns ConfigError into exit 2 and any other
// exception into exit 1, each with a one-line message naming the cause.
int run_main(const std::string& process_name, const AppOptions& options, const std::function<int()>& body);

}  // namespace gust
