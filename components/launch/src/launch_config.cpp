#include "gust/launch/launch_config.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::launch {

namespace fs = std::filesystem;

const char* to_string(DdsArgs d) {
  switch (d) {
    case DdsArgs::kAppend: return "append";
    case DdsArgs::kPrepend: return "prepend";
    case DdsArgs::kNone: return "none";
  }
  return "?";
}

namespace {
using validate::num;

RestartPolicy parse_restart(const std::string& s) {
  if (s == "on-failure") return RestartPolicy::kOnFailure;
  if (s == "always") return RestartPolicy::kAlways;
  return RestartPolicy::kNever;
}

DdsArgs parse_dds_args(const std::string& s) {
  if (s == "prepend") return DdsArgs::kPrepend;
  if (s == "none") return DdsArgs::kNone;
  return DdsArgs::kAppend;
}


bool valid_name(const std::string& n) {
  if (n.empty() || n == "launch") return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string names_of(const YAML::Node& processes) {
  std::string out;
  for (const auto& p : processes)
    if (p.IsMap() && p["name"] && p["name"].IsScalar()) out += (out.empty() ? "" : ", ") + p["name"].Scalar();
  return out.empty() ? "(none)" : out;
}

// Applies one --set override to the parsed document.
void apply_override(YAML::Node root, const std::string& origin, const std::string& text) {
  auto fail = [&](const std::string& why) -> void {
    throw ConfigError(origin + ": --set '" + text + "': " + why);
  };
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected NAME.KEY=VALUE, NAME.args+=VALUE or KEY=VALUE");
  bool append = false;
  std::string lhs = text.substr(0, eq);
  if (lhs.back() == '+') {
    append = true;
    lhs.pop_back();
  }
  YAML::Node value;
  try {
    value = parse_yaml(text.substr(eq + 1), "the value");
  } catch (const ConfigError& e) {
    fail(std::string("the value is not valid: ") + e.what());
  }
  const size_t dot = lhs.find('.');
  if (dot == std::string::npos) {
    if (append) fail("'+=' only applies to a process's args (NAME.args+=VALUE)");
    if (lhs == "processes") fail("processes cannot be replaced from the command line");
    root[lhs] = value;
    return;
  }
  const std::string name = lhs.substr(0, dot);
  const std::string key = lhs.substr(dot + 1);
  if (key.empty() || key.find('.') != std::string::npos) fail("expected NAME.KEY with a single key");
  YAML::Node processes = root["processes"];
  if (!processes.IsSequence()) fail("the launch file has no process list");
  for (size_t i = 0; i < processes.size(); ++i) {
    YAML::Node p = processes[i];
    if (!(p.IsMap() && p["name"] && p["name"].IsScalar() && p["name"].Scalar() == name)) continue;
    if (!append) {
      p[key] = value;
      return;
    }
    if (key != "args") fail("'+=' only applies to args");
    YAML::Node args = p["args"];
    if (!args || args.IsNull()) {
      p["args"] = YAML::Node(YAML::NodeType::Sequence);
      args = p["args"];
    }
    if (!args.IsSequence()) fail("args of process '" + name + "' is not a list");
    if (value.IsSequence()) {
      for (const auto& v : value) args.push_back(v);
    } else if (value.IsScalar()) {
      args.push_back(value);
    } else {
      fail("the value to append must be a string or a list of strings");
    }
    return;
  }
  fail("no process named '" + name + "' (processes: " + names_of(processes) + ")");
}

}  // namespace

std::optional<LaunchConfigIssue> LaunchConfig::validate() const {
  if (name.empty()) return LaunchConfigIssue{"name", "must not be empty"};
  if (domain < 0 || domain > 232) return LaunchConfigIssue{"domain", std::to_string(domain) + " must be in [0, 232]"};
  if (!(std::isfinite(stop_timeout_s) && stop_timeout_s >= 0 && stop_timeout_s <= 600))
    return LaunchConfigIssue{"stop_timeout_s", num(stop_timeout_s) + " must be in [0, 600] s"};
  if (processes.empty()) return LaunchConfigIssue{"processes", "must list at least one process"};
  std::set<std::string> seen;
  int enabled = 0;
  for (size_t i = 0; i < processes.size(); ++i) {
    const ProcessConfig& p = processes[i];
    const std::string at = "processes[" + std::to_string(i) + "].";
    if (!valid_name(p.name))
      return LaunchConfigIssue{at + "name", "'" + p.name + "' must be letters, digits, '_' or '-' (and not 'launch')"};
    if (!seen.insert(p.name).second)
      return LaunchConfigIssue{at + "name", "'" + p.name + "' is used by an earlier process"};
    if (p.app.empty() == p.command.empty())
      return LaunchConfigIssue{at + (p.app.empty() ? "app" : "command"),
                               "process '" + p.name + "' needs exactly one of app (a Gust app) or command (any program)"};
    if (!p.app.empty() && p.app.find('/') != std::string::npos)
      return LaunchConfigIssue{at + "app", "'" + p.app + "' must be an app name (e.g. gust_mapping); use command for paths"};
    if (p.max_restarts < 0 || p.max_restarts > 1000)
      return LaunchConfigIssue{at + "max_restarts", std::to_string(p.max_restarts) + " must be in [0, 1000]"};
    if (!(std::isfinite(p.restart_delay_s) && p.restart_delay_s >= 0 && p.restart_delay_s <= 600))
      return LaunchConfigIssue{at + "restart_delay_s", num(p.restart_delay_s) + " must be in [0, 600] s"};
    if (!(std::isfinite(p.restart_delay_max_s) && p.restart_delay_max_s >= p.restart_delay_s &&
          p.restart_delay_max_s <= 3600))
      return LaunchConfigIssue{at + "restart_delay_max_s", num(p.restart_delay_max_s) +
                                                               " must be in [restart_delay_s (" +
                                                               num(p.restart_delay_s) + "), 3600] s"};
    if (!(std::isfinite(p.start_delay_s) && p.start_delay_s >= 0 && p.start_delay_s <= 3600))
      return LaunchConfigIssue{at + "start_delay_s", num(p.start_delay_s) + " must be in [0, 3600] s"};
    if (p.ends_launch && p.restart != RestartPolicy::kNever)
      return LaunchConfigIssue{at + "restart", std::string("'") + to_string(p.restart) + "' with ends_launch: process '" +
                                                   p.name + "' ends the launch when it exits, so it cannot restart"};
    enabled += p.enabled ? 1 : 0;
  }
  if (enabled == 0) return LaunchConfigIssue{"processes", "every process is disabled"};
  return std::nullopt;
}

LaunchConfig LaunchConfig::load(const ConfigNode& root) {
  LaunchConfig c;
  c.name = root.required<std::string>("name");
  c.domain = root.get<int>("domain", c.domain, in_range(0, 232));
  c.dds_profile = root.get<std::string>("dds_profile", c.dds_profile);
  c.security = root.get<std::string>("security", c.security);
  c.stop_timeout_s = root.get<double>("stop_timeout_s", c.stop_timeout_s, non_negative());
  if (!root.has("processes")) root.fail("processes", "required key is missing (the list of processes to start)");
  for (const ConfigNode& n : root.list("processes")) {
    ProcessConfig p;
    p.name = n.required<std::string>("name");
    p.app = n.get<std::string>("app", "");
    p.command = n.get<std::string>("command", "");
    p.args = n.get<std::vector<std::string>>("args", {});
    const std::string dds_default = p.command.empty() ? "append" : "none";
    p.dds_args = parse_dds_args(n.get<std::string>("dds_args", dds_default, one_of({"append", "prepend", "none"})));
    p.restart = parse_restart(n.get<std::string>("restart", "never", one_of({"never", "on-failure", "always"})));
    p.max_restarts = n.get<int>("max_restarts", p.max_restarts, in_range(0, 1000));
    p.restart_delay_s = n.get<double>("restart_delay_s", p.restart_delay_s, non_negative());
    p.restart_delay_max_s = n.get<double>("restart_delay_max_s", std::max(p.restart_delay_max_s, p.restart_delay_s),
                                          non_negative());
    p.required = n.get<bool>("required", p.required);
    p.ends_launch = n.get<bool>("ends_launch", p.ends_launch);
    p.start_delay_s = n.get<double>("start_delay_s", p.start_delay_s, non_negative());
    p.nice = n.get<int>("nice", p.nice, in_range(-20, 19));
    p.enabled = n.get<bool>("enabled", p.enabled);
    c.processes.push_back(std::move(p));
  }
  if (const auto bad = c.validate()) root.fail(bad->key, bad->message);
  return c;
}

LaunchConfig load_launch_string(const std::string& text, const std::string& origin,
                                const std::vector<std::string>& overrides) {
  std::string effective = text;
  std::string where = origin;
  if (!overrides.empty()) {
    YAML::Node doc = parse_yaml(text, origin);  // duplicates are found in the file as written
    if (!doc.IsMap()) throw ConfigError(origin + ": expected a map at the top level");
    for (const auto& o : overrides) apply_override(doc, origin, o);
    YAML::Emitter out;
    out << doc;
    effective = out.c_str();
    where = origin + " (with --set)";
  }
  const ConfigNode root = ConfigNode::load_string(effective, where);
  LaunchConfig c = LaunchConfig::load(root);
  root.finish();
  return c;
}

LaunchConfig load_launch_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the launch file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_launch_string(ss.str(), path, overrides);
}

std::vector<ProcessSpec> make_process_specs(const LaunchConfig& config, const ResolveOptions& options) {
  const fs::path root = options.root_dir.empty() ? fs::current_path() : fs::absolute(options.root_dir);
  const int domain = options.domain.value_or(config.domain);
  std::string profile;
  if (!config.dds_profile.empty()) {
    const fs::path p = fs::path(config.dds_profile).is_absolute() ? fs::path(config.dds_profile) : root / config.dds_profile;
    if (!fs::is_regular_file(p))
      throw ConfigError(config.name + ": dds_profile " + p.string() + " does not exist");
    profile = p.lexically_normal().string();
  }
  std::vector<std::string> dds = {"--domain", std::to_string(domain)};
  if (!profile.empty()) {
    dds.push_back("--dds-profile");
    dds.push_back(profile);
  }
  const std::string security = options.security.value_or(config.security);
  if (!security.empty()) {
    const fs::path p = fs::path(security).is_absolute() ? fs::path(security) : root / security;
    if (!fs::is_directory(p))
      throw ConfigError(config.name + ": security " + p.string() +
                        " is not a directory (write the keystore with scripts/security DIR)");
    dds.push_back("--security");
    dds.push_back(p.lexically_normal().string());
  }

  std::vector<ProcessSpec> specs;
  for (const ProcessConfig& p : config.processes) {
    if (!p.enabled) continue;
    std::string program;
    if (!p.app.empty()) {
      const fs::path exe = fs::path(options.apps_dir) / p.app;
      if (access(exe.c_str(), X_OK) != 0)
        throw ConfigError(config.name + ": process '" + p.name + "': app " + exe.string() +
                          " is not built (or not executable); build it, or set the build folder");
      program = exe.string();
    } else if (p.command.find('/') != std::string::npos) {
      const fs::path exe = fs::path(p.command).is_absolute() ? fs::path(p.command) : root / p.command;
      if (access(exe.c_str(), X_OK) != 0)
        throw ConfigError(config.name + ": process '" + p.name + "': command " + exe.string() + " is not executable");
      program = exe.lexically_normal().string();
    } else {
      program = p.command;  // looked up on PATH when started
    }
    ProcessSpec s;
    s.name = p.name;
    s.argv.push_back(program);
    if (p.dds_args == DdsArgs::kPrepend) s.argv.insert(s.argv.end(), dds.begin(), dds.end());
    s.argv.insert(s.argv.end(), p.args.begin(), p.args.end());
    if (p.dds_args == DdsArgs::kAppend) s.argv.insert(s.argv.end(), dds.begin(), dds.end());
    s.working_dir = root.string();
    s.restart = p.restart;
    s.max_restarts = p.max_restarts;
    s.restart_delay_s = p.restart_delay_s;
    s.restart_delay_max_s = p.restart_delay_max_s;
    s.required = p.required;
    s.ends_launch = p.ends_launch;
    s.start_delay_s = p.start_delay_s;
    s.nice = p.nice;
    if (!p.app.empty()) s.final_exit_codes = {2};
    specs.push_back(std::move(s));
  }
  return specs;
}

}  // namespace gust::launch
