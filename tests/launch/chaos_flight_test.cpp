// Chaos over real processes (issue 20, fail safe): the demo launch file flies
// wind_corridor over Fast DDS in real time while the test SIGKILLs its components --
// mapping, force_estimator, frontend, corridor, nmpc -- at seeded random times, each one
// at least once and at least 10 kills in all. gust_launch restarts every killed process
// (the components' max_restarts raised, short backoff); the vehicle must never collide.
// Reaching the goal is not required (a stack that holds safely passes); the test prints
// the end reason. Domain 83.
//
// The schedule is a fixed seed's: raw std::mt19937 outputs (fixed by the standard, the
// distributions are not), the first five kills one of each component in a seeded order,
// the rest any component, seeded gaps between kills. A kill targets the component's
// current process (the latest "[launch] started NAME (pid N)") and waits until that one
// has been up for kMinUptimeS and the vehicle is not in the sim's failsafe hold (the NMPC
// back in command since the last kill), so the stack is not killed faster than it
// restarts: a restarted process takes seconds to be back in the loop (DDS discovery of a
// new participant after a SIGKILL, the estimator's initialisation), and kills piled up
// inside that time add up to an outage after which the sim lands the vehicle (its
// failsafe, 5 s of hold) -- safe, but the flight would end before the chaos is done.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <thread>

#include "../common/child_process.hpp"
#include "demo_launch.hpp"

namespace {

using gust::testing::ChildProcess;
using gust::testing::count;
using gust::testing::demo_launch_args;
using gust::testing::json_field;
using gust::testing::sim_summary;
using gust::testing::started_pids;
using gust::testing::tail;

constexpr uint32_t kSeed = 20;          // issue 20
constexpr int kKills = 12;              // >= 10 asked for
constexpr int kMinKills = 10;
constexpr double kMinUptimeS = 1.0;     // a process is killed only after this long up
constexpr double kGapMinS = 0.4;        // seeded gap between two kills, in [min, max)
constexpr double kGapMaxS = 1.2;
constexpr int kMaxRestarts = 20;        // per component: the kills never exhaust them
constexpr double kSimLimitS = 120.0;    // the scenario's 60 s raised: the kills slow the flight down
constexpr double kWallLimitS = 200.0;   // launch + sim limit + stop, with margin (ctest TIMEOUT 240)

const std::array<std::string, 5> kComponents = {"mapping", "force_estimator", "frontend", "corridor", "nmpc"};

// What each component's process says of its work when it stops (on the launch's SIGINT):
// group 1 counts its outputs (maps, odometry, paths, corridors, solves).
const std::map<std::string, std::string> kWorkDone = {
    {"mapping", R"(\] mapping: stopped after ([0-9]+) maps)"},
    {"force_estimator", R"(\] force_estimator: stopped after [0-9]+ forces \([0-9]+ valid\), ([0-9]+) odometry)"},
    {"frontend", R"(\] frontend: stopped in \S+ after [0-9]+ searches \([0-9]+ failed\), ([0-9]+) paths)"},
    {"corridor", R"(\] corridor: stopped after ([0-9]+) corridors)"},
    {"nmpc", R"(\] nmpc: stopped after ([0-9]+) solves)"}};
constexpr double kRecoveryS = 10.0;  // a process up this long before the end must have worked

struct PlannedKill {
  double gap_s;   // after the previous kill (the first: after the first path)
  size_t target;  // index into kComponents
};

std::vector<PlannedKill> kill_schedule(uint32_t seed, int kills) {
  std::mt19937 rng(seed);
  auto uniform01 = [&] { return static_cast<double>(rng()) / 4294967296.0; };
  std::array<size_t, kComponents.size()> order = {0, 1, 2, 3, 4};
  for (size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng() % (i + 1)]);
  std::vector<PlannedKill> plan;
  for (int k = 0; k < kills; ++k) {
    const double gap = kGapMinS + (kGapMaxS - kGapMinS) * uniform01();
    const size_t target = k < static_cast<int>(order.size()) ? order[static_cast<size_t>(k)] : rng() % order.size();
    plan.push_back({gap, target});
  }
  return plan;
}

// Every launch override the chaos needs: restarts that last the flight, a short backoff,
// a longer sim run.
std::vector<std::string> chaos_overrides() {
  std::vector<std::string> o;
  for (const auto& name : kComponents) {
    o.push_back(name + ".max_restarts=" + std::to_string(kMaxRestarts));
    o.push_back(name + ".restart_delay_s=0.2");
    o.push_back(name + ".restart_delay_max_s=0.5");
  }
  o.push_back("sim.args+=[--duration, " + std::to_string(static_cast<int>(kSimLimitS)) + "]");
  return o;
}

// The pid of the latest "[launch] started NAME (pid N)", -1 if none (cheaper than
// started_pids on the whole output, polled while the flight runs).
int latest_started_pid(const std::string& out, const std::string& name) {
  const std::string line = "[launch] started " + name + " (pid ";
  const size_t at = out.rfind(line);
  return at == std::string::npos ? -1 : std::atoi(out.c_str() + at + line.size());
}

struct DoneKill {
  std::string name;
  int pid;
  double at_s;  // since the launch started
};

TEST(ChaosFlight, RandomKillsOfEveryComponentNeverEndInACollision) {
  const std::string logs = std::filesystem::absolute("chaos_flight_logs").string();
  std::filesystem::remove_all(logs);
  const std::vector<PlannedKill> plan = kill_schedule(kSeed, kKills);
  std::printf("chaos flight: seed %u, %d kills planned:", kSeed, kKills);
  for (const auto& k : plan) std::printf(" %s(+%.2f s)", kComponents[k.target].c_str(), k.gap_s);
  std::printf("\n");

  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  ChildProcess launch(demo_launch_args("83", logs, chaos_overrides()), "chaos_flight.log");

  // The flight is going: the frontend found its first path.
  std::string out;
  auto ended = [&] {
    return out.find("[launch] ended") != std::string::npos || out.find("\n[sim] {\"success\"") != std::string::npos;
  };
  while (elapsed() < kWallLimitS && (out = launch.output()).find("] frontend: PLAN -> EXECUTE (path_found") ==
                                        std::string::npos &&
         !ended())
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(out.find("] frontend: PLAN -> EXECUTE (path_found"), std::string::npos)
      << "the flight never got going\n" << tail(out);

  // Each component's current process as gust_launch started it, and since when the test
  // has seen it.
  struct Current {
    int pid = -1;
    double seen_s = 0.0;
  };
  std::map<std::string, Current> current;
  std::set<int> killed_pids;
  // The sim's failsafe hold (no accepted setpoint for 0.5 s) as the test sees it.
  bool holding = false;
  double hold_since_s = 0.0, longest_hold_s = 0.0;
  auto refresh = [&] {
    out = launch.output();
    const size_t hold = out.rfind("] sim event failsafe_hold");
    const size_t tracking = out.rfind("] sim event tracking");
    const bool now_holding = hold != std::string::npos && (tracking == std::string::npos || tracking < hold);
    if (now_holding && !holding) hold_since_s = elapsed();
    if (now_holding) longest_hold_s = std::max(longest_hold_s, elapsed() - hold_since_s);
    holding = now_holding;
    for (const auto& name : kComponents) {
      const int pid = latest_started_pid(out, name);
      if (pid != current[name].pid) current[name] = {pid, elapsed()};
    }
  };
  std::vector<DoneKill> kills;
  double next_at = elapsed() + plan[0].gap_s;
  for (const auto& planned : plan) {
    const std::string& name = kComponents[planned.target];
    for (;;) {
      refresh();
      if (ended() || elapsed() > kWallLimitS) break;
      const Current& c = current[name];
      if (elapsed() >= next_at && !holding && c.pid > 0 && !killed_pids.count(c.pid) &&
          elapsed() - c.seen_s >= kMinUptimeS)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (ended() || elapsed() > kWallLimitS) break;
    const int pid = current[name].pid;
    ASSERT_EQ(kill(pid, SIGKILL), 0) << name << " pid " << pid << " is gone\n" << tail(out);
    killed_pids.insert(pid);
    kills.push_back({name, pid, elapsed()});
    const size_t k = kills.size();
    next_at = elapsed() + (k < plan.size() ? plan[k].gap_s : 0.0);
  }
  const double last_kill_s = kills.empty() ? 0.0 : kills.back().at_s;

  // The rest of the flight, still watching which process is whose and since when.
  int rc = -1;
  while (rc < 0 && elapsed() < kWallLimitS) {
    refresh();
    rc = launch.wait(0.05);
  }
  const double wall = elapsed();
  out = launch.output();
  ASSERT_EQ(rc, 0) << (rc < 0 ? "still flying after the wall-clock bound\n" : "") << tail(out);
  const std::string summary = sim_summary(out);

  std::map<std::string, int> per_name;
  for (const auto& k : kills) ++per_name[k.name];
  std::string figures;
  for (const auto& name : kComponents) figures += " " + name + " " + std::to_string(per_name[name]);
  std::printf("chaos flight: seed %u, %zu kills (%s) from %.1f to %.1f s, %.1f s wall, %zu failsafe holds (longest %.1f s), sim summary %s\n",
              kSeed, kills.size(), figures.substr(1).c_str(), kills.empty() ? 0.0 : kills.front().at_s, last_kill_s, wall,
              count(out, "] sim event failsafe_hold"), longest_hold_s, summary.c_str());

  // The vehicle held safely through it all.
  ASSERT_FALSE(summary.empty()) << "no sim summary\n" << tail(out);
  EXPECT_EQ(json_field(summary, "collision"), "false") << summary;
  // (A landing ends at the ground: clearance 0 there, not a collision.)
  if (json_field(summary, "end_reason") != "\"landed\"") {
    EXPECT_GT(std::stod(json_field(summary, "min_clearance_m")), 0.0) << summary;
  }
  EXPECT_NE(out.find("[launch] ended (ended_by): sim exited with code 0"), std::string::npos) << tail(out);

  // The chaos happened: enough kills, every component among them.
  EXPECT_GE(kills.size(), static_cast<size_t>(kMinKills)) << "the flight ended before the kills were done\n"
                                                          << tail(out);
  for (const auto& name : kComponents) EXPECT_GE(per_name[name], 1) << name << " was never killed";

  // gust_launch restarted every killed process as a new one: the j-th kill of a
  // component is its j-th death, followed by its (j+1)-th start. Only a kill whose
  // restart was still in its backoff when the sim ended the launch has no new start.
  for (const auto& name : kComponents) {
    const std::vector<int> pids = started_pids(out, name);
    const std::string died = "[launch] " + name + " killed by signal 9 (SIGKILL); restart ";
    EXPECT_EQ(count(out, "[launch] " + name + " killed by signal"), static_cast<size_t>(per_name[name]))
        << name << ": only the test's kills may end it\n" << tail(out);
    EXPECT_EQ(count(out, died), static_cast<size_t>(per_name[name])) << name << "\n" << tail(out);
    int j = 0;
    for (const auto& k : kills) {
      if (k.name != name) continue;
      ++j;
      ASSERT_GE(pids.size(), static_cast<size_t>(j)) << name << "\n" << tail(out);
      EXPECT_EQ(pids[static_cast<size_t>(j - 1)], k.pid) << name << " kill " << j;
      if (pids.size() > static_cast<size_t>(j)) continue;
      const size_t death = out.rfind("[launch] " + name + " killed by signal 9");
      EXPECT_TRUE(j == per_name[name] && out.find("[launch] stopping:", death) != std::string::npos)
          << name << " was not restarted after kill " << j << "\n" << tail(out);
    }
  }

  // Every component came back into the loop: its last process, when up for kRecoveryS
  // before the end, did its work (a restarted process that never gets its inputs leaves
  // the vehicle holding until the sim's time limit).
  for (const auto& name : kComponents) {
    if (wall - current[name].seen_s < kRecoveryS) continue;
    const std::regex re(kWorkDone.at(name));
    std::string last = "";
    for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it) last = (*it)[1];
    EXPECT_NE(last, "") << name << ": its last process logged no stop summary\n" << tail(out);
    EXPECT_NE(last, "0") << name << ": its last process (pid " << current[name].pid << ", up "
                         << static_cast<int>(wall - current[name].seen_s) << " s) did no work\n" << tail(out);
  }

  // Nothing else crashed: the sim and the goal publisher ran once, and every process that
  // exited on its own or on the launch's stop exited with 0.
  for (const char* name : {"sim", "goal"}) EXPECT_EQ(started_pids(out, name).size(), 1u) << name << "\n" << tail(out);
  static const std::regex exit_re(R"(\[launch\] (\S+) exited with code ([0-9]+))");
  for (auto it = std::sregex_iterator(out.begin(), out.end(), exit_re); it != std::sregex_iterator(); ++it)
    EXPECT_EQ((*it)[2], "0") << (*it)[0] << "\n" << tail(out);
  for (const char* name : {"sim", "goal"})
    EXPECT_EQ(count(out, "[launch] " + std::string(name) + " killed by signal"), 0u) << name << "\n" << tail(out);
}

}  // namespace
