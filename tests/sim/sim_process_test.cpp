// gust_sim as a process over DDS: every run ends with SIM_FINISHED on sim_events, and a
// reader that is matched when the run ends has it before gust_sim exits (the sim waits
// for the acknowledgment). Domains 30 (runs to their end) and 31 (SIGTERM).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <vector>

#include "../common/child_process.hpp"
#include "gust/core/dds_bus.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::sim {
namespace {

using gust::testing::ChildProcess;
const std::string kHover = GUST_SOURCE_DIR "/config/scenarios/hover.yaml";

std::string log_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gust_sim_process_" + std::to_string(getpid()) + "_" + name))
      .string();
}

struct EventListener {
  explicit EventListener(int domain) : bus(options(domain)) {
    bus.subscribe<msg::SimEvent>("sim_events", [this](const msg::SimEvent& e) { events.push_back(e); });
  }
  static DdsBusOptions options(int domain) {
    DdsBusOptions o;
    o.domain_id = domain;
    o.participant_name = "sim_events_listener";
    return o;
  }
  // Spins until `sim` exits (its code) or timeout_s (-1), then handles what arrived.
  int spin_until_exit(ChildProcess& sim, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int code = -1;
    while (std::chrono::steady_clock::now() < end && (code = sim.wait(0.03)) < 0) bus.spin_once(20 * kNsPerMs);
    drain();
    return code;
  }
  void drain() {
    for (int i = 0; i < 10; ++i) bus.spin_once(10 * kNsPerMs);
  }
  const msg::SimEvent* finished() const {
    for (const auto& e : events)
      if (e.kind() == msg::SIM_FINISHED) return &e;
    return nullptr;
  }
  DdsBus bus;
  std::vector<msg::SimEvent> events;
};

TEST(GustSimProcess, SimFinishedReachesAMatchedReaderInEveryRun) {
  EventListener listener(30);
  constexpr int kRuns = 6;
  int received = 0;
  for (int run = 0; run < kRuns; ++run) {
    SCOPED_TRACE("run " + std::to_string(run));
    listener.events.clear();
    // 4 s of flight: time for discovery to match the listener on a loaded machine (a run
    // that ends before the reader is matched has no one to deliver to).
    ChildProcess sim({GUST_SIM, "--scenario", kHover, "--domain", "30", "--duration", "4"},
                     log_path("run" + std::to_string(run) + ".log"));
    ASSERT_EQ(listener.spin_until_exit(sim, 60.0), 0) << sim.output();
    const msg::SimEvent* done = listener.finished();
    ASSERT_NE(done, nullptr) << sim.output();
    ++received;
    // --duration is the run's time limit: a hover without goals that lasted succeeds.
    EXPECT_NE(done->summary_json().find("\"end_reason\":\"timeout\""), std::string::npos) << done->summary_json();
    EXPECT_NE(done->summary_json().find("\"finished\":true"), std::string::npos) << done->summary_json();
    EXPECT_NE(sim.output().find("SIM_FINISHED acknowledged by 1 sim_events reader"), std::string::npos)
        << sim.output();
  }
  EXPECT_EQ(received, kRuns);
}

TEST(GustSimProcess, ASignalEndsTheRunWithSimFinishedInterrupted) {
  EventListener listener(31);
  for (int run = 0; run < 2; ++run) {
    SCOPED_TRACE("run " + std::to_string(run));
    listener.events.clear();
    ChildProcess sim({GUST_SIM, "--scenario", kHover, "--domain", "31"}, log_path("term" + std::to_string(run) + ".log"));
    // Let it fly a little (SIM_STARTED seen), then SIGTERM as gust_launch's stop would.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (listener.events.empty() && std::chrono::steady_clock::now() < end) listener.bus.spin_once(20 * kNsPerMs);
    ASSERT_FALSE(listener.events.empty()) << sim.output();
    EXPECT_EQ(sim.stop(), 0) << sim.output();
    listener.drain();
    const msg::SimEvent* done = listener.finished();
    ASSERT_NE(done, nullptr) << sim.output();
    EXPECT_EQ(done->description(), "interrupted");
    EXPECT_NE(done->summary_json().find("\"end_reason\":\"interrupted\""), std::string::npos) << done->summary_json();
    EXPECT_NE(done->summary_json().find("\"success\":false"), std::string::npos) << done->summary_json();
  }
}

}  // namespace
}  // namespace gust::sim
