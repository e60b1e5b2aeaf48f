// docker/compose.yaml as the deploy tests read it, without Docker: services with the
// `<<` merge keys applied and ${VAR}, ${VAR:-default} interpolated from docker/.env (plus
// overrides), and the container paths mapped back to the repository through each
// service's bind mounts, so a service's command can run on the host as it would in its
// container.
#pragma once

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gust::deploy {

using Variables = std::map<std::string, std::string>;

// KEY=VALUE lines, # comments and blank lines skipped; values taken literally (the
// docker-compose 1.x rule: no quote removal), so .env must not quote.
inline Variables read_env_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Variables vars;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::runtime_error(path + ":" + std::to_string(number) + ": not KEY=VALUE: " + line);
    vars[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return vars;
}

// ${NAME}, ${NAME:-default}, $$ -> $. An unset variable without a default is an error
// (compose would silently substitute an empty string: a deployment bug we want loud).
inline std::string interpolate(const std::string& text, const Variables& vars) {
  static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)(:-([^}]*))?\}|\$\$)");
  std::string out;
  auto begin = std::sregex_iterator(text.begin(), text.end(), var);
  size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    out += text.substr(last, static_cast<size_t>(m.position(0)) - last);
    last = static_cast<size_t>(m.position(0) + m.length(0));
    if (m.str(0) == "$$") {
      out += '$';
      continue;
    }
    const auto found = vars.find(m.str(1));
    if (found != vars.end() && !found->second.empty()) {
      out += found->second;
    } else if (m[2].matched) {
      out += m.str(3);
    } else {
      throw std::runtime_error("variable " + m.str(1) + " is not set and has no default in: " + text);
    }
  }
  return out + text.substr(last);
}

struct Mount {
  std::string source;  // absolute host path (bind) or the volume's name (named volume)
  std::string target;  // path in the container
  bool bind = true;
};

struct ComposeService {
  std::string name;
  std::vector<std::string> command;      // exec form, interpolated
  std::vector<std::string> healthcheck;  // ["CMD", ...] or ["CMD-SHELL", "..."], interpolated
  std::vector<std::string> profiles;     // empty: every profile
  std::map<std::string, std::string> environment;
  std::vector<Mount> mounts;
  std::string restart;
  std::string network_mode, ipc;
};

namespace detail {

// A mapping with its `<<: *anchor` (or list of anchors) merged in, own keys winning.
inline YAML::Node merged(const YAML::Node& node) {
  if (!node.IsMap()) return node;
  YAML::Node out(YAML::NodeType::Map);
  auto merge_from = [&](const YAML::Node& base) {
    const YAML::Node b = merged(base);
    for (const auto& kv : b)
      if (!out[kv.first.as<std::string>()]) out[kv.first.as<std::string>()] = kv.second;
  };
  for (const auto& kv : node)
    if (kv.first.as<std::string>() != "<<") out[kv.first.as<std::string>()] = merged(kv.second);
  if (const YAML::Node bases = node["<<"]) {
    if (bases.IsSequence()) {
      for (const auto& b : bases) merge_from(b);
    } else {
      merge_from(bases);
    }
  }
  return out;
}

inline std::vector<std::string> strings(const YAML::Node& node, const Variables& vars, const std::string& what) {
  std::vector<std::string> out;
  if (!node) return out;
  if (!node.IsSequence()) throw std::runtime_error(what + " must be a list (exec form)");
  for (const auto& item : node) out.push_back(interpolate(item.as<std::string>(), vars));
  return out;
}

inline std::string dirname(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

// "a/./b/../c" -> "a/c" for an absolute path (no symlinks involved).
inline std::string normalise(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (part.empty() || part == ".") continue;
    if (part == "..") {
      if (!parts.empty()) parts.pop_back();
    } else {
      parts.push_back(part);
    }
  }
  std::string out;
  for (const auto& p : parts) out += "/" + p;
  return out.empty() ? "/" : out;
}

}  // namespace detail

// The services of a compose file. `overrides` win over the .env next to it.
inline std::vector<ComposeService> load_compose(const std::string& compose_path, const Variables& overrides = {}) {
  const std::string dir = detail::dirname(compose_path);
  Variables vars = read_env_file(dir + "/.env");
  for (const auto& [k, v] : overrides) vars[k] = v;
  const YAML::Node root = YAML::LoadFile(compose_path);
  if (!root["services"] || !root["services"].IsMap()) throw std::runtime_error(compose_path + ": no services");
  std::vector<ComposeService> services;
  for (const auto& kv : root["services"]) {
    const YAML::Node s = detail::merged(kv.second);
    ComposeService out;
    out.name = kv.first.as<std::string>();
    out.command = detail::strings(s["command"], vars, out.name + ".command");
    if (s["healthcheck"]) out.healthcheck = detail::strings(s["healthcheck"]["test"], vars, out.name + ".healthcheck");
    if (s["profiles"]) out.profiles = detail::strings(s["profiles"], vars, out.name + ".profiles");
    if (s["environment"]) {
      if (!s["environment"].IsMap()) throw std::runtime_error(out.name + ".environment must be a mapping");
      for (const auto& e : s["environment"])
        out.environment[e.first.as<std::string>()] = interpolate(e.second.as<std::string>(), vars);
    }
    for (const std::string& v : detail::strings(s["volumes"], vars, out.name + ".volumes")) {
      // SOURCE:TARGET[:MODE]; a source starting with . or / is a bind mount.
      const size_t a = v.find(':');
      if (a == std::string::npos) throw std::runtime_error(out.name + ": volume without target: " + v);
      const size_t b = v.find(':', a + 1);
      Mount m;
      m.source = v.substr(0, a);
      m.target = v.substr(a + 1, b == std::string::npos ? std::string::npos : b - a - 1);
      m.bind = !m.source.empty() && (m.source[0] == '.' || m.source[0] == '/');
      if (m.bind && m.source[0] != '/') m.source = detail::normalise(dir + "/" + m.source);
      out.mounts.push_back(m);
    }
    if (s["restart"]) out.restart = interpolate(s["restart"].as<std::string>(), vars);
    if (s["network_mode"]) out.network_mode = s["network_mode"].as<std::string>();
    if (s["ipc"]) out.ipc = s["ipc"].as<std::string>();
    services.push_back(out);
  }
  return services;
}

// The host path a container path of this service refers to through its mounts (the
// longest matching target wins; named volumes map to `volume_root`/<name>), or "" when no
// mount covers it.
inline std::string host_path(const ComposeService& s, const std::string& container_path,
                             const std::string& volume_root = "") {
  const Mount* best = nullptr;
  for (const Mount& m : s.mounts) {
    const bool covers = container_path == m.target ||
                        (container_path.size() > m.target.size() &&
                         container_path.compare(0, m.target.size(), m.target) == 0 &&
                         container_path[m.target.size()] == '/');
    if (covers && (!best || m.target.size() > best->target.size())) best = &m;
  }
  if (!best) return "";
  const std::string root = best->bind ? best->source : volume_root + "/" + best->source;
  return root + container_path.substr(best->target.size());
}

}  // namespace gust::deploy
