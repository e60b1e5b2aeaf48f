// What every apps/gust_<name> main() shares: the common flags, DDS bus options,
// SIGINT/SIGTERM handling and the exit-code convention
//   0 ok, 1 runtime failure, 2 bad config or command line.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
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
};

const char* version_string();

// --config, --vehicle, --domain, --dds-profile, --log-level, --version.
void add_common_options(CLI::App& app, AppOptions* options, bool with_config = true);

DdsBusOptions make_dds_options(const AppOptions& options, const std::string& participant_name);

// Installs SIGINT/SIGTERM handlers that set the returned flag (async-signal-safe).
const std::atomic<bool>& install_stop_signals();

// The file given with --config, or (empty path) an empty document so every key takes
// its documented default; logs which.
ConfigNode load_config(const std::string& path);

// Runs body after setting up logging; turns ConfigError into exit 2 and any other
// exception into exit 1, each with a one-line message naming the cause.
int run_main(const std::string& process_name, const AppOptions& options, const std::function<int()>& body);

}  // namespace gust
