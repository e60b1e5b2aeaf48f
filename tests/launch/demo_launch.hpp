// Test helpers for flights of config/launch/demo.yaml through gust_launch: its command
// line, and what its output (gust_launch's "[launch] ..." lines, every process's
// prefixed log lines, the sim's JSON summary) says.
#pragma once

#include <regex>
#include <string>
#include <vector>

namespace gust::testing {

// gust_launch on `launch_file` (one with demo.yaml's processes) on DDS domain `domain`,
// without the recorder, logs and the mapping state file into `log_dir`; `overrides` are
// further --set overrides ("nmpc.max_restarts=20"). demo_launch_args: on demo.yaml.
inline std::vector<std::string> launch_file_args(const std::string& launch_file, const std::string& domain,
                                                 const std::string& log_dir,
                                                 const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> args = {GUST_LAUNCH, launch_file,
                                   "--root",    GUST_SOURCE_DIR,
                                   "--domain",  domain,
                                   "--set",     "record.enabled=false",
                                   "--set",     "mapping.args=[--config, config/mapping.yaml, --state-file, " +
                                                    log_dir + "/mapping.state]",
                                   "--log-dir", log_dir};
  for (const auto& o : overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  return args;
}
inline std::vector<std::string> demo_launch_args(const std::string& domain, const std::string& log_dir,
                                                 const std::vector<std::string>& overrides = {}) {
  return launch_file_args(GUST_SOURCE_DIR "/config/launch/demo.yaml", domain, log_dir, overrides);
}

// The sim's JSON summary: its stdout line "[sim] {...}" ("" before the run ended).
inline std::string sim_summary(const std::string& out) {
  static const std::regex re(R"(\n\[sim\] (\{"success".*\}))");
  std::string last;
  for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it)
    last = (*it)[1];
  return last;
}

// A top-level field of a flat JSON object as written ("false", "\"goal_reached\"", "0.31").
inline std::string json_field(const std::string& json, const std::string& key) {
  std::smatch m;
  if (std::regex_search(json, m, std::regex("\"" + key + "\":(\"[^\"]*\"|[^,}]*)"))) return m[1];
  return "";
}

// The pids gust_launch started process `name` with, in order ("[launch] started NAME (pid N)").
inline std::vector<int> started_pids(const std::string& out, const std::string& name) {
  std::vector<int> pids;
  const std::regex re("\\[launch\\] started " + name + " \\(pid ([0-9]+)\\)");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it)
    pids.push_back(std::stoi((*it)[1]));
  return pids;
}

// How often `part` occurs in `s`.
inline size_t count(const std::string& s, const std::string& part) {
  size_t n = 0;
  for (size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

// The end of the output, for failure messages.
inline std::string tail(const std::string& s, size_t chars = 6000) {
  return s.size() <= chars ? s : "..." + s.substr(s.size() - chars);
}

}  // namespace gust::testing
