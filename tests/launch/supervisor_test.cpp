// Supervisor with small /bin/sh processes: prefixing, log files, restart policies and
// their cap, required failures, ends_launch, SIGINT forwarding and the SIGKILL fallback.
#include "gust/launch/supervisor.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

namespace {

using gust::launch::LaunchSummary;
using gust::launch::LaunchTermination;
using gust::launch::ProcessSpec;
using gust::launch::RestartPolicy;
using gust::launch::Supervisor;
using gust::launch::SupervisorOptions;

ProcessSpec sh(const std::string& name, const std::string& script) {
  ProcessSpec s;
  s.name = name;
  s.argv = {"/bin/sh", "-c", script};
  s.restart_delay_s = 0.01;
  s.restart_delay_max_s = 0.05;
  return s;
}

// A process that says "ready" and then runs until SIGINT, which it reports.
const char* kUntilInterrupted = "trap 'echo got INT; exit 0' INT; echo ready; while :; do sleep 0.05; done";

// Runs a supervisor, keeping every line (thread-safe, so other threads can wait on them).
class SupervisedRun {
 public:
  SupervisedRun(std::vector<ProcessSpec> specs, SupervisorOptions options = {})
      : supervisor_(std::move(specs), options_with_timeout(options), [this](const std::string& line) {
          std::lock_guard<std::mutex> lock(mutex_);
          lines_.push_back(line);
        }) {}
  static SupervisorOptions options_with_timeout(SupervisorOptions o) {
    if (o.stop_timeout_s == SupervisorOptions{}.stop_timeout_s) o.stop_timeout_s = 3.0;
    return o;
  }
  LaunchSummary run() { return supervisor_.run(); }
  Supervisor& supervisor() { return supervisor_; }

  std::vector<std::string> lines() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }
  std::string text() const {
    std::string out;
    for (const auto& l : lines()) out += l + "\n";
    return out;
  }
  int count(const std::string& line) const {
    const auto l = lines();
    return static_cast<int>(std::count(l.begin(), l.end(), line));
  }
  int index_of(const std::string& prefix) const {
    const auto l = lines();
    for (size_t i = 0; i < l.size(); ++i)
      if (l[i].rfind(prefix, 0) == 0) return static_cast<int>(i);
    return -1;
  }
  // Blocks until `line` has been printed `times` times (false after 10 s).
  bool wait_for(const std::string& line, int times = 1) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < end) {
      if (count(line) >= times) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
  Supervisor supervisor_;
};

const gust::launch::ProcessSummary& process(const LaunchSummary& s, const std::string& name) {
  for (const auto& p : s.processes)
    if (p.name == name) return p;
  ADD_FAILURE() << "no process " << name;
  return s.processes.front();
}

TEST(Supervisor, PrefixesEveryLineOfStdoutAndStderrWithTheProcessName) {
  SupervisedRun r({sh("one", "printf 'a\\nb\\n'; printf 'no newline'"), sh("two", "echo oops >&2; echo '' ; echo last")});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kAllExited) << r.text();
  EXPECT_EQ(s.exit_code, 0);
  EXPECT_EQ(r.count("[one] a"), 1) << r.text();
  EXPECT_EQ(r.count("[one] b"), 1) << r.text();
  EXPECT_EQ(r.count("[one] no newline"), 1) << "a last partial line is flushed:\n" << r.text();
  EXPECT_EQ(r.count("[two] oops"), 1) << r.text();
  EXPECT_EQ(r.count("[two] "), 1) << "empty lines stay lines:\n" << r.text();
  EXPECT_LT(r.index_of("[one] a"), r.index_of("[one] b"));
  EXPECT_GE(r.index_of("[launch] started one (pid "), 0) << r.text();
  EXPECT_GE(r.index_of("[launch] one exited with code 0"), 0) << r.text();
  for (const auto& l : r.lines()) EXPECT_EQ(l.front(), '[') << l;
}

TEST(Supervisor, LogFilesHoldEachProcessesLinesUnprefixedAndTheLaunchLogEverything) {
  const auto dir = std::filesystem::temp_directory_path() / ("gust_launch_logs_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  SupervisorOptions o;
  o.log_dir = (dir / "nested").string();  // created by the supervisor
  SupervisedRun r({sh("talker", "echo hello; echo world >&2")}, o);
  EXPECT_EQ(r.run().exit_code, 0) << r.text();
  std::ifstream talker(dir / "nested" / "talker.log");
  std::stringstream t;
  t << talker.rdbuf();
  EXPECT_EQ(t.str(), "hello\nworld\n");
  std::ifstream launch(dir / "nested" / "launch.log");
  std::stringstream l;
  l << launch.rdbuf();
  EXPECT_NE(l.str().find("[talker] hello\n"), std::string::npos) << l.str();
  EXPECT_NE(l.str().find("[launch] talker exited with code 0\n"), std::string::npos) << l.str();
  std::filesystem::remove_all(dir);
}

TEST(Supervisor, OnFailureRestartsUpToTheCapThenGivesUp) {
  ProcessSpec crash = sh("crash", "echo run; exit 3");
  crash.restart = RestartPolicy::kOnFailure;
  crash.max_restarts = 2;
  crash.required = false;
  SupervisedRun r({crash});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kAllExited) << r.text();
  EXPECT_EQ(s.exit_code, 0) << "not required: the launch itself succeeded\n" << r.text();
  EXPECT_EQ(r.count("[crash] run"), 3) << r.text();
  const auto& p = process(s, "crash");
  EXPECT_EQ(p.starts, 3);
  EXPECT_EQ(p.restarts, 2);
  EXPECT_EQ(p.last_status, 3);
  EXPECT_TRUE(p.failed_for_good);
  EXPECT_GE(r.index_of("[launch] crash exited with code 3; restart 1/2 in 0.01 s"), 0) << r.text();
  EXPECT_GE(r.index_of("[launch] crash exited with code 3; restart 2/2 in 0.02 s"), 0) << "backoff doubles\n"
                                                                                        << r.text();
  EXPECT_GE(r.index_of("[launch] crash exited with code 3; no restart left (2 used); not required"), 0) << r.text();
}

TEST(Supervisor, AFinalExitCodeIsNeverRestarted) {
  ProcessSpec misconfigured = sh("misconfigured", "echo 'bad key'; exit 2");
  misconfigured.restart = RestartPolicy::kAlways;
  misconfigured.final_exit_codes = {2};
  SupervisedRun r({sh("worker", kUntilInterrupted), misconfigured});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kRequiredFailed) << r.text();
  EXPECT_EQ(s.exit_code, 2);
  EXPECT_EQ(process(s, "misconfigured").starts, 1) << r.text();
  EXPECT_GE(r.index_of("[launch] misconfigured exited with code 2; not restarted: exit code 2 is final"), 0)
      << r.text();
}

TEST(Supervisor, OnFailureRestartsAProcessKilledBySignal) {
  ProcessSpec victim = sh("victim", "echo up; kill -9 $$");
  victim.restart = RestartPolicy::kOnFailure;
  victim.max_restarts = 1;
  victim.required = false;
  SupervisedRun r({victim});
  const LaunchSummary s = r.run();
  EXPECT_EQ(process(s, "victim").starts, 2) << r.text();
  EXPECT_EQ(process(s, "victim").last_status, 128 + 9);
  EXPECT_GE(r.index_of("[launch] victim killed by signal 9 (SIGKILL); restart 1/1"), 0) << r.text();
}

TEST(Supervisor, NeverRestartsEvenAfterAFailureAndOnFailureNotAfterACleanExit) {
  ProcessSpec never = sh("never", "echo once; exit 4");
  never.restart = RestartPolicy::kNever;
  never.required = false;
  ProcessSpec clean = sh("clean", "echo once");
  clean.restart = RestartPolicy::kOnFailure;
  SupervisedRun r({never, clean});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.exit_code, 0) << r.text();
  EXPECT_EQ(process(s, "never").starts, 1);
  EXPECT_TRUE(process(s, "never").failed_for_good);
  EXPECT_EQ(process(s, "clean").starts, 1);
  EXPECT_FALSE(process(s, "clean").failed_for_good);
  EXPECT_EQ(r.count("[never] once"), 1);
  EXPECT_EQ(r.count("[clean] once"), 1);
}

TEST(Supervisor, AlwaysRestartsCleanExitsToo) {
  ProcessSpec loop = sh("loop", "echo tick");
  loop.restart = RestartPolicy::kAlways;
  loop.max_restarts = 3;
  SupervisedRun r({loop});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.exit_code, 0) << r.text();
  EXPECT_EQ(r.count("[loop] tick"), 4) << r.text();
  EXPECT_FALSE(process(s, "loop").failed_for_good) << "its last exit was clean";
}

TEST(Supervisor, RequiredFailureStopsTheOthersWithSigintAndExitsWithItsCode) {
  ProcessSpec bad = sh("bad", "sleep 0.5; echo giving up; exit 5");
  bad.required = true;
  SupervisedRun r({sh("worker", kUntilInterrupted), bad});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kRequiredFailed) << r.text();
  EXPECT_EQ(s.exit_code, 5);
  EXPECT_NE(s.message.find("required process bad failed: exited with code 5"), std::string::npos) << s.message;
  EXPECT_EQ(r.count("[worker] got INT"), 1) << r.text();
  EXPECT_EQ(process(s, "worker").last_status, 0);
  EXPECT_FALSE(process(s, "worker").killed_on_stop);
}

TEST(Supervisor, RequiredFailureAfterTheRestartCapIsNonZero) {
  ProcessSpec bad = sh("bad", "sleep 0.5; exit 1");
  bad.restart = RestartPolicy::kOnFailure;
  bad.max_restarts = 2;
  SupervisedRun r({sh("worker", kUntilInterrupted), bad});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kRequiredFailed) << r.text();
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_EQ(process(s, "bad").starts, 3);
  EXPECT_EQ(r.count("[worker] got INT"), 1) << r.text();
}

TEST(Supervisor, AnEndsLaunchProcessStopsEverythingAndGivesItsExitCode) {
  ProcessSpec sim = sh("sim", "sleep 0.5; echo '{\"done\":true}'; exit 7");
  sim.ends_launch = true;
  ProcessSpec late = sh("late", "echo should not start");
  late.start_delay_s = 30;
  SupervisedRun r({sh("component", kUntilInterrupted), sim, late});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kEndedBy) << r.text();
  EXPECT_EQ(s.exit_code, 7);
  EXPECT_EQ(r.count("[sim] {\"done\":true}"), 1) << r.text();
  EXPECT_EQ(r.count("[component] got INT"), 1) << r.text();
  EXPECT_EQ(process(s, "late").starts, 0) << "pending processes are not started once stopping";
  EXPECT_LT(s.wall_time_s, 20.0);
}

TEST(Supervisor, SigintIsForwardedToEveryProcessAndTheLaunchExits130) {
  SupervisedRun r({sh("a", kUntilInterrupted), sh("b", kUntilInterrupted)});
  std::thread interrupter([&] {
    if (r.wait_for("[a] ready") && r.wait_for("[b] ready")) kill(getpid(), SIGINT);
  });
  const LaunchSummary s = r.run();
  interrupter.join();
  EXPECT_EQ(s.termination, LaunchTermination::kSignal) << r.text();
  EXPECT_EQ(s.exit_code, 130);
  EXPECT_EQ(r.count("[a] got INT"), 1) << r.text();
  EXPECT_EQ(r.count("[b] got INT"), 1) << r.text();
  EXPECT_GE(r.index_of("[launch] stopping: SIGINT received; sent SIGINT to 2 process(es)"), 0) << r.text();
  for (const auto& p : s.processes) {
    EXPECT_EQ(p.last_status, 0) << p.name;
    EXPECT_FALSE(p.killed_on_stop) << p.name;
  }
  // The handlers are restored: the test process still has its default SIGINT action.
  struct sigaction now {};
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

TEST(Supervisor, SigtermIsForwardedAsSigterm) {
  SupervisedRun r({sh("t", "trap 'echo got TERM; exit 0' TERM; echo ready; while :; do sleep 0.05; done")});
  std::thread terminator([&] {
    if (r.wait_for("[t] ready")) kill(getpid(), SIGTERM);
  });
  const LaunchSummary s = r.run();
  terminator.join();
  EXPECT_EQ(s.exit_code, 128 + SIGTERM) << r.text();
  EXPECT_EQ(r.count("[t] got TERM"), 1) << r.text();
}

TEST(Supervisor, AProcessIgnoringSigintIsKilledAfterTheStopTimeout) {
  SupervisorOptions o;
  o.stop_timeout_s = 0.3;
  SupervisedRun r({sh("stubborn", "trap '' INT; echo ready; while :; do sleep 0.05; done"), sh("polite", kUntilInterrupted)}, o);
  std::thread stopper([&] {
    if (r.wait_for("[stubborn] ready")) r.supervisor().request_stop();
  });
  const LaunchSummary s = r.run();
  stopper.join();
  EXPECT_EQ(s.termination, LaunchTermination::kStopRequested) << r.text();
  EXPECT_EQ(s.exit_code, 0);
  EXPECT_TRUE(process(s, "stubborn").killed_on_stop) << r.text();
  EXPECT_EQ(process(s, "stubborn").last_status, 128 + SIGKILL);
  EXPECT_FALSE(process(s, "polite").killed_on_stop);
  EXPECT_GE(r.index_of("[launch] stubborn still running 0.3 s after the stop signal: SIGKILL"), 0) << r.text();
}

TEST(Supervisor, StartDelaysOrderTheStarts) {
  ProcessSpec second = sh("second", "echo second");
  second.start_delay_s = 0.3;
  SupervisedRun r({second, sh("first", "echo first")});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.exit_code, 0);
  EXPECT_LT(r.index_of("[launch] started first"), r.index_of("[launch] started second")) << r.text();
  EXPECT_GE(s.wall_time_s, 0.3);
}

TEST(Supervisor, AMissingProgramFailsALaunchThatRequiresIt) {
  ProcessSpec missing;
  missing.name = "ghost";
  missing.argv = {"/nonexistent/gust_ghost", "--flag"};
  SupervisedRun r({sh("worker", kUntilInterrupted), missing});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.termination, LaunchTermination::kStartFailed) << r.text();
  EXPECT_EQ(s.exit_code, 127);
  EXPECT_GE(r.index_of("[launch] cannot start ghost (/nonexistent/gust_ghost): No such file or directory"), 0)
      << r.text();
  EXPECT_EQ(r.count("[worker] got INT"), r.count("[worker] ready")) << r.text();
}

TEST(Supervisor, AMissingOptionalProgramIsReportedAndTheLaunchGoesOn) {
  ProcessSpec missing;
  missing.name = "ghost";
  missing.argv = {"gust_no_such_program_on_path"};
  missing.required = false;
  SupervisedRun r({missing, sh("worker", "echo worked")});
  const LaunchSummary s = r.run();
  EXPECT_EQ(s.exit_code, 0) << r.text();
  EXPECT_EQ(r.count("[worker] worked"), 1) << r.text();
  EXPECT_TRUE(process(s, "ghost").failed_for_good);
}

TEST(Supervisor, WorkingDirectoryIsTheSpecs) {
  ProcessSpec pwd = sh("pwd", "pwd");
  pwd.working_dir = "/tmp";
  SupervisedRun r({pwd});
  r.run();
  EXPECT_EQ(r.count("[pwd] /tmp"), 1) << r.text();
}

TEST(Supervisor, NiceIsAddedToTheChildsPriority) {
  ProcessSpec lower = sh("lower", "cut -d' ' -f19 /proc/self/stat");  // field 19: nice
  lower.nice = 3;
  SupervisedRun r({lower});
  r.run();
  const int expected = getpriority(PRIO_PROCESS, 0) + 3;
  EXPECT_EQ(r.count("[lower] " + std::to_string(std::min(expected, 19))), 1) << r.text();
}

TEST(Supervisor, ValidateNamesTheProblem) {
  EXPECT_EQ(gust::launch::validate({sh("a", "true"), sh("b", "true")}), "");
  EXPECT_EQ(gust::launch::validate({sh("a", "true"), sh("a", "true")}), "processes[1] 'a': a second process with this name");
  ProcessSpec empty = sh("e", "");
  empty.argv.clear();
  EXPECT_EQ(gust::launch::validate({empty}), "processes[0] 'e': no program to run");
  EXPECT_NE(gust::launch::validate({sh("launch", "true")}).find("must not be 'launch'"), std::string::npos);
  ProcessSpec backoff = sh("b", "true");
  backoff.restart_delay_max_s = 0.001;
  EXPECT_EQ(gust::launch::validate({backoff}), "processes[0] 'b': restart_delay_max_s must be >= restart_delay_s");
  ProcessSpec greedy = sh("g", "true");
  greedy.nice = -21;
  EXPECT_EQ(gust::launch::validate({greedy}), "processes[0] 'g': nice -21 must be in [-20, 19]");
}

TEST(SupervisorDeathTest, UnusableSpecsAbortNamingTheProblem) {
  EXPECT_DEATH(Supervisor({sh("a", "true"), sh("a", "true")}, {}), "a second process with this name");
}

}  // namespace
