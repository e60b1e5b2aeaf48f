#include "gust/core/app.hpp"

#include <csignal>
#include <iostream>

#include "gust/core/config.hpp"
#include "gust/core/log.hpp"

namespace gust {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }
}  // namespace

const char* version_string() { return GUST_VERSION_STRING; }

std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: printed, exit 0
    std::string message = e.what();
    // CLI11 reports a missing requirement before arguments it could not place: name those too.
    if (e.get_name() != "ExtrasError") {
      std::string extras;
      for (const auto& a : app.remaining()) extras += " " + a;
      if (!extras.empty()) message += "; not expected:" + extras;
    }
    std::cerr << app.get_name() << ": " << message << "\n"
              << "Run with --help for more information.\n";
    return 2;
  }
  return std::nullopt;
}

void add_common_options(CLI::App& app, AppOptions* o, bool with_config) {
  if (with_config)
    app.add_option("--config", o->config, "component configuration (YAML)")->check(CLI::ExistingFile);
  app.add_option("--vehicle", o->vehicle, "vehicle namespace of every topic")->capture_default_str();
  app.add_option("--domain", o->domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--dds-profile", o->dds_profile,
                 "Fast DDS XML profiles file (default: $FASTRTPS_DEFAULT_PROFILES_FILE)")
      ->check(CLI::ExistingFile);
  app.add_option("--log-level", o->log_level, "trace, debug, info, warn, error, critical, off")
      ->capture_default_str();
  app.add_option("--security", o->security,
                 "DDS-Security keystore folder written by scripts/security (docs/security.md); "
                 "default: $GUST_SECURITY_DIR, none: security off")
      ->envname("GUST_SECURITY_DIR");
  app.add_option("--identity", o->identity,
                 "DDS-Security identity in the keystore (default: the app's name; gust_topic: mission)");
  app.add_option("--wire", o->wire,
                 "topic and type names on the wire: gust (uav1/imu, gust::msg::Imu) or ros2 (rt/uav1/imu, "
                 "gust_msgs::msg::dds_::Imu_, for ROS 2 tools; docs/ros2.md); default: $GUST_WIRE, else gust")
      ->envname("GUST_WIRE")
      ->check(CLI::IsMember({"gust", "ros2"}))
      ->capture_default_str();
  app.set_version_flag("--version", std::string(app.get_name()) + " " + version_string());
}

DdsBusOptions make_dds_options(const AppOptions& o, const std::string& participant_name) {
  DdsBusOptions d;
  d.domain_id = o.domain;
  d.vehicle = o.vehicle;
  d.profile_file = o.dds_profile;
  d.participant_name = participant_name + "@" + o.vehicle;
  if (!o.identity.empty() && o.security.empty())
    throw ConfigError("--identity " + o.identity + " needs --security DIR (or GUST_SECURITY_DIR)");
  d.wire = parse_wire_naming(o.wire, "--wire");
  d.security_dir = o.security;
  if (!o.security.empty()) d.security_identity = o.identity.empty() ? default_identity(participant_name) : o.identity;
  return d;
}

std::string default_identity(const std::string& app_name) {
  if (app_name == "gust_topic") return "mission";
  const std::string prefix = "gust_";
  return app_name.rfind(prefix, 0) == 0 ? app_name.substr(prefix.size()) : app_name;
}

const std::atomic<bool>& install_stop_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  return g_stop;
}

ConfigNode load_config(const std::string& path) {
  if (path.empty()) {
    spdlog::info("no --config given: using the built-in defaults");
    return ConfigNode::load_string("", "<defaults>");
  }
  spdlog::info("config: {}", path);
  return ConfigNode::load_file(path);
}

int run_main(const std::string& process_name, const AppOptions& options, const std::function<int()>& body) {
  try {
    setup_logging(process_name, options.log_level);
  } catch (const std::exception& e) {
    std::cerr << process_name << ": " << e.what() << "\n";
    return 2;
  }
  try {
    return body();
  } catch (const ConfigError& e) {
    spdlog::critical("configuration error: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
}

}  // namespace gust
