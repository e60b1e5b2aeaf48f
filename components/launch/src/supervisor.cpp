#include "gust/launch/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

namespace gust::launch {

const char* to_string(RestartPolicy p) {
  switch (p) {
    case RestartPolicy::kNever: return "never";
    case RestartPolicy::kOnFailure: return "on-failure";
    case RestartPolicy::kAlways: return "always";
  }
  return "?";
}

const char* to_string(LaunchTermination t) {
  switch (t) {
    case LaunchTermination::kAllExited: return "all_exited";
    case LaunchTermination::kEndedBy: return "ended_by";
    case LaunchTermination::kRequiredFailed: return "required_failed";
    case LaunchTermination::kSignal: return "signal";
    case LaunchTermination::kStopRequested: return "stop_requested";
    case LaunchTermination::kStartFailed: return "start_failed";
  }
  return "?";
}

std::string validate(const std::vector<ProcessSpec>& specs) {
  std::set<std::string> names;
  for (size_t i = 0; i < specs.size(); ++i) {
    const ProcessSpec& s = specs[i];
    const std::string where = "processes[" + std::to_string(i) + "] '" + s.name + "': ";
    if (s.name.empty()) return "processes[" + std::to_string(i) + "]: empty name";
    if (s.name.find_first_of("/ \t\n") != std::string::npos || s.name == "launch")
      return where + "a name must not contain '/' or blanks and must not be 'launch' (the supervisor's)";
    if (!names.insert(s.name).second) return where + "a second process with this name";
    if (s.argv.empty() || s.argv[0].empty()) return where + "no program to run";
    if (s.max_restarts < 0) return where + "max_restarts " + std::to_string(s.max_restarts) + " must be >= 0";
    if (!(std::isfinite(s.restart_delay_s) && s.restart_delay_s >= 0))
      return where + "restart_delay_s must be >= 0";
    if (!(std::isfinite(s.restart_delay_max_s) && s.restart_delay_max_s >= s.restart_delay_s))
      return where + "restart_delay_max_s must be >= restart_delay_s";
    if (!(std::isfinite(s.start_delay_s) && s.start_delay_s >= 0)) return where + "start_delay_s must be >= 0";
    if (s.nice < -20 || s.nice > 19) return where + "nice " + std::to_string(s.nice) + " must be in [-20, 19]";
  }
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;

// The signal handler's view: the self-pipe that wakes poll() and the signals seen.
int g_wake_fd = -1;
volatile sig_atomic_t g_signal = 0;
volatile sig_atomic_t g_signal_count = 0;

extern "C" void on_launch_signal(int signo) {
  const int saved = errno;
  if (g_signal == 0) g_signal = signo;
  g_signal_count = g_signal_count + 1;
  if (g_wake_fd >= 0) {
    const char c = 's';
    [[maybe_unused]] const ssize_t n = write(g_wake_fd, &c, 1);
  }
  errno = saved;
}

std::string describe_status(int wait_status) {
  if (WIFEXITED(wait_status)) return "exited with code " + std::to_string(WEXITSTATUS(wait_status));
  if (WIFSIGNALED(wait_status)) {
    const int sig = WTERMSIG(wait_status);
    const char* name = sigabbrev_np(sig);
    return "killed by signal " + std::to_string(sig) + (name ? std::string(" (SIG") + name + ")" : "");
  }
  return "ended (status " + std::to_string(wait_status) + ")";
}

int status_code(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

std::string seconds(double s) {
  std::ostringstream o;
  o << s;
  return o.str();
}

void set_nonblocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }

// Writes all of `s` to fd, retrying on EINTR; gives up on other errors (a log file gone).
void write_all(int fd, const std::string& s) {
  size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

constexpr size_t kMaxLine = 64 * 1024;  // longer lines are cut into pieces of this size

enum class State { kPending, kRunning, kBackoff, kDone };

struct Child {
  ProcessSpec spec;
  State state = State::kPending;
  pid_t pid = -1;
  int out_fd = -1;  // read end of the child's stdout+stderr pipe
  int log_fd = -1;
  std::string partial;
  Clock::time_point next_start;
  double next_delay_s = 0;
  ProcessSummary summary;
};

}  // namespace

struct Supervisor::Impl {
  std::vector<Child> children;
  SupervisorOptions options;
  LineSink sink;
  int wake_read = -1;
  int wake_write = -1;
  int launch_log_fd = -1;
  std::atomic<bool> stop_requested{false};
  bool ran = false;

  bool stopping = false;
  bool killed_all = false;
  Clock::time_point kill_deadline;
  LaunchSummary result;

  void emit(const std::string& line) {
    if (sink) {
      sink(line);
    } else {
      std::fwrite(line.data(), 1, line.size(), stdout);
      std::fputc('\n', stdout);
      std::fflush(stdout);
    }
    if (launch_log_fd >= 0) write_all(launch_log_fd, line + "\n");
  }
  void say(const std::string& text) { emit("[launch] " + text); }

  void child_line(Child& c, const std::string& line) {
    emit("[" + c.spec.name + "] " + line);
    if (c.log_fd >= 0) write_all(c.log_fd, line + "\n");
  }

  // Reads what is available now; returns false at end of file (the fd is then closed).
  bool drain(Child& c) {
    char buf[16384];
    for (int round = 0; round < 64; ++round) {
      const ssize_t n = read(c.out_fd, buf, sizeof(buf));
      if (n > 0) {
        c.partial.append(buf, static_cast<size_t>(n));
        size_t begin = 0;
        for (size_t nl; (nl = c.partial.find('\n', begin)) != std::string::npos; begin = nl + 1)
          child_line(c, c.partial.substr(begin, nl - begin));
        c.partial.erase(0, begin);
        while (c.partial.size() >= kMaxLine) {
          child_line(c, c.partial.substr(0, kMaxLine));
          c.partial.erase(0, kMaxLine);
        }
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
      close_output(c);  // EOF or a read error
      return false;
    }
    return true;
  }

  void close_output(Child& c) {
    if (c.out_fd < 0) return;
    if (!c.partial.empty()) child_line(c, c.partial);
    c.partial.clear();
    close(c.out_fd);
    c.out_fd = -1;
  }

  // Starts c; false (with a message) when it could not be started at all.
  bool start(Child& c) {
    if (c.log_fd < 0 && !options.log_dir.empty()) {
      const std::string path = options.log_dir + "/" + c.spec.name + ".log";
      c.log_fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (c.log_fd < 0) {
        say("cannot open " + path + ": " + std::strerror(errno));
        return false;
      }
    }
    int out[2];
    int exec_status[2];  // close-on-exec: EOF means exec succeeded, else the child's errno
    if (pipe2(out, O_CLOEXEC) != 0) {
      say("cannot create a pipe for " + c.spec.name + ": " + std::strerror(errno));
      return false;
    }
    if (pipe2(exec_status, O_CLOEXEC) != 0) {
      say("cannot create a pipe for " + c.spec.name + ": " + std::strerror(errno));
      close(out[0]);
      close(out[1]);
      return false;
    }
    // Everything the child needs is prepared before fork: after it, only
    // async-signal-safe calls (the tests' process has other threads).
    std::vector<char*> argv;
    for (const auto& a : c.spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const bool search_path = c.spec.argv[0].find('/') == std::string::npos;
    const char* dir = c.spec.working_dir.empty() ? nullptr : c.spec.working_dir.c_str();
    const pid_t parent = getpid();
    sigset_t none;
    sigemptyset(&none);
    const int nice_value = c.spec.nice;
    const std::string nice_failed = "gust_launch: cannot set nice " + std::to_string(nice_value) +
                                    " (needs CAP_SYS_NICE): running at the launch's priority\n";

    const pid_t pid = fork();
    if (pid < 0) {
      say("cannot fork for " + c.spec.name + ": " + std::strerror(errno));
      for (int fd : {out[0], out[1], exec_status[0], exec_status[1]}) close(fd);
      return false;
    }
    if (pid == 0) {
      setpgid(0, 0);
#ifdef __linux__
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);
#endif
      // Dispositions a background shell may have set to ignore survive exec: reset them
      // so the forwarded SIGINT is not lost.
      for (int sig : {SIGINT, SIGTERM, SIGQUIT, SIGHUP, SIGPIPE, SIGCHLD}) signal(sig, SIG_DFL);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      const int null_fd = open("/dev/null", O_RDONLY);
      if (null_fd >= 0) dup2(null_fd, 0);
      dup2(out[1], 1);
      dup2(out[1], 2);
      if (nice_value != 0) {
        errno = 0;
        if (nice(nice_value) == -1 && errno != 0) {
          [[maybe_unused]] const ssize_t w = write(2, nice_failed.data(), nice_failed.size());
        }
      }
      int err = 0;
      if (dir && chdir(dir) != 0) {
        err = errno;
      } else {
        if (search_path)
          execvp(argv[0], argv.data());
        else
          execv(argv[0], argv.data());
        err = errno;
      }
      [[maybe_unused]] const ssize_t n = write(exec_status[1], &err, sizeof(err));
      _exit(127);
    }
    setpgid(pid, pid);  // also here, so signals to the group work whoever runs first
    close(out[1]);
    close(exec_status[1]);
    int err = 0;
    ssize_t got;
    do {
      got = read(exec_status[0], &err, sizeof(err));
    } while (got < 0 && errno == EINTR);
    close(exec_status[0]);
    if (got == static_cast<ssize_t>(sizeof(err))) {
      int st = 0;
      waitpid(pid, &st, 0);
      close(out[0]);
      say("cannot start " + c.spec.name + " (" + c.spec.argv[0] + "): " + std::strerror(err) +
          (dir ? std::string(" (working directory ") + dir + ")" : ""));
      c.summary.last_status = 127;
      return false;
    }
    set_nonblocking(out[0]);
    c.pid = pid;
    c.out_fd = out[0];
    c.state = State::kRunning;
    ++c.summary.starts;
    std::string cmd;
    for (const auto& a : c.spec.argv) cmd += (cmd.empty() ? "" : " ") + a;
    say("started " + c.spec.name + " (pid " + std::to_string(pid) + "): " + cmd);
    return true;
  }

  void begin_stop(LaunchTermination why, int exit_code, const std::string& message, int signo, Clock::time_point now) {
    if (stopping) return;
    stopping = true;
    result.termination = why;
    result.exit_code = exit_code;
    result.message = message;
    kill_deadline = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.stop_timeout_s));
    int running = 0;
    for (auto& c : children) {
      if (c.state == State::kRunning) {
        kill(-c.pid, signo);
        ++running;
      } else {
        c.state = State::kDone;
      }
    }
    say("stopping: " + message + (running ? "; sent SIG" + std::string(sigabbrev_np(signo)) + " to " +
                                                std::to_string(running) + " process(es)"
                                          : ""));
  }

  void kill_remaining(const std::string& why) {
    for (auto& c : children) {
      if (c.state != State::kRunning) continue;
      say(c.spec.name + " " + why + ": SIGKILL");
      kill(-c.pid, SIGKILL);
      c.summary.killed_on_stop = true;
    }
    killed_all = true;
  }

  void on_exit(Child& c, int wait_status, Clock::time_point now) {
    if (c.out_fd >= 0) drain(c);
    close_output(c);  // a grandchild may keep the pipe open: do not wait for its EOF
    c.pid = -1;
    const int code = status_code(wait_status);
    c.summary.last_status = code;
    const std::string what = c.spec.name + " " + describe_status(wait_status);
    if (stopping) {
      c.state = State::kDone;
      say(what);
      return;
    }
    const bool failed = code != 0;
    const bool final_code = WIFEXITED(wait_status) && std::find(c.spec.final_exit_codes.begin(),
                                                                c.spec.final_exit_codes.end(),
                                                                code) != c.spec.final_exit_codes.end();
    const bool wants_restart =
        !final_code &&
        (c.spec.restart == RestartPolicy::kAlways || (c.spec.restart == RestartPolicy::kOnFailure && failed));
    if (wants_restart && c.summary.restarts < c.spec.max_restarts) {
      ++c.summary.restarts;
      c.state = State::kBackoff;
      c.next_start = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.next_delay_s));
      say(what + "; restart " + std::to_string(c.summary.restarts) + "/" + std::to_string(c.spec.max_restarts) +
          " in " + seconds(c.next_delay_s) + " s (restart: " + to_string(c.spec.restart) + ")");
      c.next_delay_s = std::min(c.next_delay_s * 2.0, c.spec.restart_delay_max_s);
      return;
    }
    c.state = State::kDone;
    c.summary.failed_for_good = failed;
    std::string tail;
    if (wants_restart) tail = "; no restart left (" + std::to_string(c.spec.max_restarts) + " used)";
    if (final_code && c.spec.restart != RestartPolicy::kNever)
      tail = "; not restarted: exit code " + std::to_string(code) + " is final (a restart would fail the same way)";
    if (c.spec.ends_launch) {
      say(what + tail);
      begin_stop(LaunchTermination::kEndedBy, code, c.spec.name + " " + describe_status(wait_status) + " (it ends the launch)",
                 SIGINT, now);
    } else if (failed && c.spec.required) {
      say(what + tail);
      begin_stop(LaunchTermination::kRequiredFailed, code,
                 "required process " + c.spec.name + " failed: " + describe_status(wait_status) + tail, SIGINT, now);
    } else if (failed) {
      say(what + tail + "; not required, the launch goes on");
    } else {
      say(what);
    }
  }

  LaunchSummary run() {
    const Clock::time_point t0 = Clock::now();
    for (auto& c : children) {
      c.state = State::kPending;
      c.next_start = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.spec.start_delay_s));
      c.next_delay_s = c.spec.restart_delay_s;
      c.summary = ProcessSummary{};
      c.summary.name = c.spec.name;
    }
    if (!options.log_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(options.log_dir, ec);
      launch_log_fd = open((options.log_dir + "/launch.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (launch_log_fd < 0) say("cannot open " + options.log_dir + "/launch.log: " + std::strerror(errno));
    }

    struct sigaction old_int {}, old_term {}, old_pipe {};
    if (options.handle_signals) {
      g_signal = 0;
      g_signal_count = 0;
      g_wake_fd = wake_write;
      struct sigaction sa {};
      sa.sa_handler = on_launch_signal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESTART;
      sigaction(SIGINT, &sa, &old_int);
      sigaction(SIGTERM, &sa, &old_term);
    }
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGPIPE, &ignore, &old_pipe);  // a closed stdout must not kill the supervisor

    int handled_signals = 0;
    for (;;) {
      Clock::time_point now = Clock::now();
      // Signals and stop requests.
      if (options.handle_signals && g_signal_count > handled_signals) {
        const int signo = g_signal;
        if (!stopping) {
          begin_stop(LaunchTermination::kSignal, 128 + signo,
                     std::string("SIG") + sigabbrev_np(signo) + " received", signo, now);
        } else if (!killed_all) {
          kill_remaining("still running at a second signal");
        }
        handled_signals = g_signal_count;
      }
      if (stop_requested.load() && !stopping) begin_stop(LaunchTermination::kStopRequested, 0, "stop requested", SIGINT, now);

      // Starts and restarts that are due.
      if (!stopping) {
        for (auto& c : children) {
          if ((c.state != State::kPending && c.state != State::kBackoff) || c.next_start > now) continue;
          if (!start(c)) {
            c.state = State::kDone;
            c.summary.failed_for_good = true;
            if (c.spec.required || c.spec.ends_launch) {
              begin_stop(LaunchTermination::kStartFailed, 127, "could not start required process " + c.spec.name, SIGINT,
                         now);
              break;
            }
            say(c.spec.name + " is not required: the launch goes on");
          }
        }
      }

      // Exits.
      for (auto& c : children) {
        if (c.state != State::kRunning) continue;
        int st = 0;
        const pid_t r = waitpid(c.pid, &st, WNOHANG);
        if (r == c.pid) on_exit(c, st, Clock::now());
      }

      bool any_running = false;
      bool all_done = true;
      for (const auto& c : children) {
        any_running = any_running || c.state == State::kRunning;
        all_done = all_done && c.state == State::kDone;
      }
      now = Clock::now();
      if (stopping) {
        if (!any_running) break;
        if (!killed_all && now >= kill_deadline)
          kill_remaining("still running " + seconds(options.stop_timeout_s) + " s after the stop signal");
      } else if (all_done) {
        result.termination = LaunchTermination::kAllExited;
        result.exit_code = 0;
        result.message = children.empty() ? "no processes" : "every process exited";
        say("every process exited");
        break;
      }

      // Wait for output, a signal, or the next deadline (at most 50 ms: exits are polled).
      Clock::time_point wake_at = now + std::chrono::milliseconds(50);
      for (const auto& c : children)
        if (!stopping && (c.state == State::kPending || c.state == State::kBackoff)) wake_at = std::min(wake_at, c.next_start);
      if (stopping && !killed_all) wake_at = std::min(wake_at, kill_deadline);
      std::vector<pollfd> fds;
      fds.push_back({wake_read, POLLIN, 0});
      std::vector<Child*> owners;
      for (auto& c : children)
        if (c.out_fd >= 0) {
          fds.push_back({c.out_fd, POLLIN, 0});
          owners.push_back(&c);
        }
      const auto wait_ms = std::chrono::ceil<std::chrono::milliseconds>(wake_at - now).count();
      const int n = poll(fds.data(), fds.size(), static_cast<int>(std::max<int64_t>(0, wait_ms)));
      if (n > 0) {
        if (fds[0].revents & POLLIN) {
          char buf[64];
          while (read(wake_read, buf, sizeof(buf)) > 0) {
          }
        }
        for (size_t i = 1; i < fds.size(); ++i)
          if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) drain(*owners[i - 1]);
      }
    }

    // Every child is reaped; output still buffered from the last moments is flushed.
    for (auto& c : children) close_output(c);
    sigaction(SIGPIPE, &old_pipe, nullptr);
    if (options.handle_signals) {
      sigaction(SIGINT, &old_int, nullptr);
      sigaction(SIGTERM, &old_term, nullptr);
      g_wake_fd = -1;
    }
    result.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    for (const auto& c : children) result.processes.push_back(c.summary);
    say("ended (" + std::string(to_string(result.termination)) + "): " + result.message + "; exit code " +
        std::to_string(result.exit_code));
    for (auto& c : children)
      if (c.log_fd >= 0) {
        close(c.log_fd);
        c.log_fd = -1;
      }
    if (launch_log_fd >= 0) {
      close(launch_log_fd);
      launch_log_fd = -1;
    }
    return result;
  }
};

Supervisor::Supervisor(std::vector<ProcessSpec> specs, SupervisorOptions options, LineSink sink)
    : impl_(std::make_unique<Impl>()) {
  const std::string problem = validate(specs);
  if (!problem.empty()) {
    std::fprintf(stderr, "gust::launch::Supervisor: %s\n", problem.c_str());
    std::abort();
  }
  if (!(std::isfinite(options.stop_timeout_s) && options.stop_timeout_s >= 0)) {
    std::fprintf(stderr, "gust::launch::Supervisor: stop_timeout_s must be >= 0\n");
    std::abort();
  }
  for (auto& s : specs) {
    Child c;
    c.spec = std::move(s);
    impl_->children.push_back(std::move(c));
  }
  impl_->options = std::move(options);
  impl_->sink = std::move(sink);
  int wake[2];
  if (pipe2(wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    std::perror("gust::launch::Supervisor: pipe2");
    std::abort();
  }
  impl_->wake_read = wake[0];
  impl_->wake_write = wake[1];
}

Supervisor::~Supervisor() {
  close(impl_->wake_read);
  close(impl_->wake_write);
}

LaunchSummary Supervisor::run() {
  if (impl_->ran) {
    std::fprintf(stderr, "gust::launch::Supervisor::run: called twice\n");
    std::abort();
  }
  impl_->ran = true;
  return impl_->run();
}

void Supervisor::request_stop() {
  impl_->stop_requested.store(true);
  const char c = 'r';
  [[maybe_unused]] const ssize_t n = write(impl_->wake_write, &c, 1);
}

}  // namespace gust::launch
