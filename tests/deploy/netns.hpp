// Two network namespaces joined by a veth pair: two "hosts" on one machine for the
// multi-host tests. Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN) and iproute2.
//
// Names carry the creating process's pid (gdpl<pid>a / gdpl<pid>b, namespaces and veth
// ends alike), so parallel runs never collide and a later run can tell which leftovers
// belong to a dead process (a crashed or killed test) and remove them.
#pragma once

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/child_process.hpp"

namespace gust::deploy {

// Runs argv to completion (60 s at most); output in *out. Returns the exit code.
inline int run_command(const std::vector<std::string>& argv, std::string* out = nullptr) {
  static int counter = 0;
  const std::string log = "netns_cmd_" + std::to_string(getpid()) + "_" + std::to_string(counter++) + ".log";
  testing::ChildProcess p(argv, log);
  const int rc = p.wait(60.0);
  if (out) *out = p.output();
  std::remove(log.c_str());
  return rc;
}

inline std::string ip_binary() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
    if (access(p, X_OK) == 0) return p;
  return "";
}

inline std::string join(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

class NetnsPair {
 public:
  static constexpr const char* kPrefix = "gdpl";

  // Why this machine cannot run the test, "" when it can.
  static std::string unavailable_reason() {
    if (geteuid() != 0) return "needs root for `ip netns` and veth (CI runs as root); running as uid " +
                               std::to_string(geteuid());
    if (ip_binary().empty()) return "needs iproute2 (`ip`): scripts/setup installs it";
    std::string out;
    if (run_command({ip_binary(), "netns", "list"}, &out) != 0) return "`ip netns list` fails: " + out;
    return "";
  }

  // Removes namespaces and root-namespace veth ends left by test processes that are gone
  // (killed before their cleanup), after killing what still runs inside: orphaned
  // components would otherwise run on forever.
  static void remove_leftovers() {
    const std::string ip = ip_binary();
    std::string out;
    run_command({ip, "netns", "list"}, &out);
    for (const std::string& name : leftover_names(out)) {
      std::string pids;
      run_command({ip, "netns", "pids", name}, &pids);
      std::stringstream ps(pids);
      for (long pid = 0; ps >> pid;)
        if (pid > 1) kill(static_cast<pid_t>(pid), SIGKILL);
      run_command({ip, "netns", "delete", name});
    }
    run_command({ip, "-o", "link", "show"}, &out);
    // "7: gdpl123a@gdpl123b: <...>" -> gdpl123a
    std::stringstream ss(out);
    std::string line;
    std::string links;
    while (std::getline(ss, line)) {
      const size_t a = line.find(": ");
      if (a == std::string::npos) continue;
      const size_t b = line.find_first_of("@:", a + 2);
      links += line.substr(a + 2, b - a - 2) + "\n";
    }
    for (const std::string& name : leftover_names(links)) run_command({ip, "link", "delete", name});
  }

  // Namespaces a and b, veth ends in them with 10.231.<subnet>.1/24 and .2/24, up, with
  // a multicast route (DDS discovery) on the veth.
  explicit NetnsPair(int subnet) : ip_(ip_binary()) {
    const std::string id = std::string(kPrefix) + std::to_string(getpid());
    a_ = id + "a";
    b_ = id + "b";
    address_a_ = "10.231." + std::to_string(subnet) + ".1";
    address_b_ = "10.231." + std::to_string(subnet) + ".2";
    // Names with our pid can only be left by a dead process that had it before.
    remove();
    try {
      must({ip_, "netns", "add", a_});
      must({ip_, "netns", "add", b_});
      must({ip_, "link", "add", a_, "type", "veth", "peer", "name", b_});
      must({ip_, "link", "set", a_, "netns", a_});
      must({ip_, "link", "set", b_, "netns", b_});
      for (const auto& [ns, addr] : {std::pair{a_, address_a_}, std::pair{b_, address_b_}}) {
        must({ip_, "-n", ns, "addr", "add", addr + "/24", "dev", ns});
        must({ip_, "-n", ns, "link", "set", "lo", "up"});
        must({ip_, "-n", ns, "link", "set", ns, "up"});
        must({ip_, "-n", ns, "route", "add", "224.0.0.0/4", "dev", ns});
      }
    } catch (...) {
      remove();  // no destructor runs for a throwing constructor
      throw;
    }
  }
  ~NetnsPair() { remove(); }
  NetnsPair(const NetnsPair&) = delete;
  NetnsPair& operator=(const NetnsPair&) = delete;

  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }
  const std::string& address_a() const { return address_a_; }
  const std::string& address_b() const { return address_b_; }

  // argv run inside namespace ns (`ip netns exec` keeps the pid: it execs argv).
  std::vector<std::string> in(const std::string& ns, const std::vector<std::string>& argv) const {
    std::vector<std::string> out{ip_, "netns", "exec", ns};
    out.insert(out.end(), argv.begin(), argv.end());
    return out;
  }

  // Bytes through the veth end of namespace ns ("rx_bytes" or "tx_bytes").
  long long veth_bytes(const std::string& ns, const std::string& counter) const {
    std::string out;
    if (run_command(in(ns, {"/bin/cat", "/sys/class/net/" + ns + "/statistics/" + counter}), &out) != 0) return -1;
    return std::stoll(out);
  }

  // Every namespace currently listed by `ip netns list`.
  static std::string list() {
    std::string out;
    run_command({ip_binary(), "netns", "list"}, &out);
    return out;
  }

 private:
  // Deleting a namespace destroys the veth end in it, and with it the peer; a veth end
  // still in the root namespace (setup failed before moving it) goes explicitly.
  void remove() const {
    run_command({ip_, "netns", "delete", a_});
    run_command({ip_, "netns", "delete", b_});
    run_command({ip_, "link", "delete", a_});
    run_command({ip_, "link", "delete", b_});
  }

  void must(const std::vector<std::string>& argv) {
    std::string out;
    if (run_command(argv, &out) != 0) throw std::runtime_error("`" + join(argv) + "` failed: " + out);
  }

  // Names (one per line, first word) gdpl<pid>[ab] whose pid is not a live process.
  static std::vector<std::string> leftover_names(const std::string& lines) {
    std::vector<std::string> out;
    std::stringstream ss(lines);
    std::string line;
    while (std::getline(ss, line)) {
      const std::string name = line.substr(0, line.find(' '));
      const size_t n = std::string(kPrefix).size();
      if (name.size() < n + 2 || name.compare(0, n, kPrefix) != 0) continue;
      const std::string digits = name.substr(n, name.size() - n - 1);
      if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
      const pid_t pid = static_cast<pid_t>(std::stol(digits));
      if (kill(pid, 0) == 0 || errno != ESRCH) continue;  // its owner still runs
      out.push_back(name);
    }
    return out;
  }

  std::string ip_;
  std::string a_, b_, address_a_, address_b_;
};

}  // namespace gust::deploy
