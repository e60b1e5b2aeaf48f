// Supervisor: starts a set of processes, prefixes each line they print with their name,
// restarts them per their policy, forwards SIGINT/SIGTERM and stops them all cleanly.
// No DDS: any executable can be supervised (the tests use /bin/sh).
//
//   std::vector<gust::launch::ProcessSpec> specs = ...;
//   gust::launch::Supervisor supervisor(specs, options, [](const std::string& line) { ... });
//   const gust::launch::LaunchSummary summary = supervisor.run();  // blocks
//   return summary.exit_code;
//
// Each child runs in its own process group (so a terminal's Ctrl-C reaches only the
// supervisor, which forwards it once to every group) with stdin from /dev/null and
// stdout + stderr on one pipe read without blocking; on Linux it is also sent SIGTERM
// when the supervisor dies.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gust::launch {

enum class RestartPolicy {
  kNever,      // an exit is final
  kOnFailure,  // restart after a non-zero exit or a death by signal
  kAlways,     // restart after any exit
};
const char* to_string(RestartPolicy p);

struct ProcessSpec {
  std::string name;               // prefixes its lines ("[name] "), names its log file
  std::vector<std::string> argv;  // argv[0]: a path, or a bare name looked up on PATH
  std::string working_dir;        // empty: the supervisor's
  RestartPolicy restart = RestartPolicy::kNever;
  int max_restarts = 5;              // restarts over the whole launch, per process
  double restart_delay_s = 0.5;      // backoff before the first restart, doubled after each
  double restart_delay_max_s = 8.0;  // cap of the backoff
  // Exit codes no restart can fix (a Gust app's 2: bad configuration or command line):
  // such an exit is final whatever the policy.
  std::vector<int> final_exit_codes;
  // A required process that fails for good (non-zero exit or signal, no restart left)
  // stops the launch with a non-zero exit code.
  bool required = true;
  // When this process exits (for good), everything stops and the launch's exit code is
  // this process's (e.g. the simulator ending the flight).
  bool ends_launch = false;
  double start_delay_s = 0.0;  // start this long after the launch began
  // Added to the supervisor's nice value in the child (negative: more CPU under load;
  // needs CAP_SYS_NICE, else the child says so and runs at the supervisor's priority).
  int nice = 0;
};

// First problem with the specs ("processes[2] 'sim': ..."), empty when they are usable.
std::string validate(const std::vector<ProcessSpec>& specs);

struct SupervisorOptions {
  // After SIGINT to every process, how long to wait before SIGKILL.
  double stop_timeout_s = 5.0;
  // When set: every process's lines (unprefixed, across restarts) go to <log_dir>/<name>.log
  // and the supervisor's own to <log_dir>/launch.log. Created if missing, truncated at start.
  std::string log_dir;
  // Install SIGINT/SIGTERM handlers for the duration of run() (previous ones restored).
  bool handle_signals = true;
};

enum class LaunchTermination {
  kAllExited,       // every process exited for good on its own
  kEndedBy,         // a process marked ends_launch exited
  kRequiredFailed,  // a required process failed with no restart left
  kSignal,          // SIGINT/SIGTERM received (and forwarded)
  kStopRequested,   // request_stop()
  kStartFailed,     // a process could not be started at all (fork/exec/log file)
};
const char* to_string(LaunchTermination t);

struct ProcessSummary {
  std::string name;
  int starts = 0;
  int restarts = 0;
  int last_status = -1;  // exit code, or 128 + signal number; -1 never exited
  bool failed_for_good = false;
  bool killed_on_stop = false;  // needed SIGKILL after stop_timeout_s
};

struct LaunchSummary {
  LaunchTermination termination = LaunchTermination::kAllExited;
  std::string message;  // one line: why the launch ended
  // 0 all well; the ends_launch process's status; the failed required process's status
  // (1 if it was 0); 128 + signal number after SIGINT/SIGTERM; 0 after request_stop().
  int exit_code = 0;
  double wall_time_s = 0.0;
  std::vector<ProcessSummary> processes;
};

// One output line, with its "[name] " prefix and without the newline.
using LineSink = std::function<void(const std::string& line)>;

class Supervisor {
 public:
  // Aborts with the validate() message if the specs are unusable (programming error:
  // LaunchConfig validates first). An empty sink writes the lines to stdout.
  Supervisor(std::vector<ProcessSpec> specs, SupervisorOptions options, LineSink sink = {});
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Runs until the launch ends (see LaunchTermination), every child reaped. Once only.
  LaunchSummary run();

  // Asks run() to stop everything, from any thread or a signal handler.
  void request_stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gust::launch
