// gust/px4/offboard_state_machine.hpp: the offboard handshake's transitions on explicit
// time, against a scripted PX4.
#include "gust/px4/offboard_state_machine.hpp"

#include <gtest/gtest.h>

#include "gust/px4/px4_topics.hpp"

namespace gust::px4 {
namespace {

constexpr TimeNs kMs = kNsPerMs;

// Drives the machine at 100 Hz: setpoints (while `setpoints`), vehicle_status at 5 Hz
// with PX4's current mode; a PX4 that follows the commands when `px4_obeys`.
struct Harness {
  OffboardStateMachine machine;
  TimeNs t = 0;
  bool setpoints = true;
  bool px4_obeys = true;
  uint8_t nav_state = kNavStateAutoLoiter;
  bool armed = false;
  int heartbeats = 0;
  std::vector<OffboardCommand> commands;

  explicit Harness(const OffboardOptions& o = {}) : machine(o) {}
  void run_for(TimeNs dt) {
    const TimeNs end = t + dt;
    for (; t < end; t += 10 * kMs) {
      if (t % (200 * kMs) == 0) machine.on_vehicle_status(nav_state, armed, t);
      if (setpoints) machine.on_setpoint(t);
      if (auto c = machine.update(t)) {
        commands.push_back(*c);
        if (px4_obeys && c->command == kCmdDoSetMode)
          nav_state = c->param2 == kPx4CustomMainModeAuto ? kNavStateAutoLoiter : kNavStateOffboard;
        if (px4_obeys && c->command == kCmdComponentArmDisarm) armed = true;
      }
      if (machine.heartbeat_due(t)) ++heartbeats;
    }
  }
};

std::vector<OffboardState> states(const std::vector<OffboardTransition>& ts) {
  std::vector<OffboardState> s;
  for (const auto& t : ts) s.push_back(t.to);
  return s;
}

TEST(OffboardStateMachine, StreamsTheHeartbeatThenSwitchesToOffboardAndArms) {
  Harness h;
  h.setpoints = false;
  h.run_for(500 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kWaitingForSetpoints);
  EXPECT_EQ(h.heartbeats, 0) << "no heartbeat before Gust commands";
  EXPECT_TRUE(h.commands.empty());
  h.setpoints = true;
  h.run_for(500 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kStreamingHeartbeat);
  EXPECT_TRUE(h.commands.empty()) << "no switch before stream_before_switch_s of heartbeat";
  h.run_for(1500 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kOffboard);
  ASSERT_EQ(h.commands.size(), 2u);
  EXPECT_EQ(h.commands[0].command, kCmdDoSetMode);
  EXPECT_EQ(h.commands[0].param1, 1.0f);
  EXPECT_EQ(h.commands[0].param2, 6.0f) << "PX4_CUSTOM_MAIN_MODE_OFFBOARD";
  EXPECT_EQ(h.commands[1].command, kCmdComponentArmDisarm);
  EXPECT_EQ(h.commands[1].param1, 1.0f);
  EXPECT_EQ(states(h.machine.take_transitions()),
            (std::vector<OffboardState>{OffboardState::kWaitingForSetpoints, OffboardState::kStreamingHeartbeat,
                                        OffboardState::kRequestingOffboard, OffboardState::kArming,
                                        OffboardState::kOffboard}));
  // The heartbeat runs at 10 Hz from the first setpoint on: PX4 needs >= 2 Hz.
  EXPECT_NEAR(h.heartbeats, 20, 1);
}

TEST(OffboardStateMachine, RepeatsTheModeCommandUntilPx4Switches) {
  Harness h;
  h.px4_obeys = false;
  h.run_for(3000 * kMs);  // 1 s streaming, then 2 s of requests every 0.5 s
  EXPECT_EQ(h.machine.state(), OffboardState::kRequestingOffboard);
  EXPECT_EQ(h.commands.size(), 4u);
  for (const auto& c : h.commands) EXPECT_EQ(c.command, kCmdDoSetMode);
  h.machine.on_command_ack(kCmdDoSetMode, kResultTemporarilyRejected, h.t);
  EXPECT_EQ(h.machine.commands_rejected(), 1u);
}

TEST(OffboardStateMachine, ANmpcTimeoutStopsTheHeartbeatAndLatches) {
  Harness h;
  h.run_for(2500 * kMs);
  ASSERT_EQ(h.machine.state(), OffboardState::kOffboard);
  h.px4_obeys = false;
  h.setpoints = false;
  h.run_for(290 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kOffboard) << "within setpoint_timeout_s (0.3 s)";
  h.run_for(20 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kGustFailed);
  EXPECT_FALSE(h.machine.heartbeat());
  EXPECT_NE(h.machine.reason().find("heartbeat stopped"), std::string::npos) << h.machine.reason();
  // Hold is asked of PX4 at once (AUTO/LOITER), again every command_retry_s while PX4
  // (which does not obey here) stays in offboard.
  ASSERT_FALSE(h.commands.empty());
  EXPECT_EQ(h.commands.back().command, kCmdDoSetMode);
  EXPECT_EQ(h.commands.back().param2, kPx4CustomMainModeAuto);
  EXPECT_EQ(h.commands.back().param3, kPx4CustomSubModeAutoLoiter);
  EXPECT_EQ(h.machine.hold_requests(), 1u);
  h.setpoints = false;
  h.run_for(1000 * kMs);
  EXPECT_EQ(h.machine.hold_requests(), 3u) << "retried at 0.5 s";
  h.nav_state = kNavStateAutoLoiter;  // PX4's failsafe (or the Hold) took over
  h.run_for(1000 * kMs);
  EXPECT_LE(h.machine.hold_requests(), 4u) << "no more Hold requests once PX4 left offboard";
  const uint64_t holds = h.machine.hold_requests();
  const int beats = h.heartbeats;
  h.setpoints = true;  // a restarted NMPC
  h.run_for(3000 * kMs);
  EXPECT_EQ(h.heartbeats, beats) << "no heartbeat after the failure: PX4's failsafe keeps the vehicle";
  EXPECT_EQ(h.machine.state(), OffboardState::kGustFailed);
  EXPECT_EQ(h.machine.hold_requests(), holds);
}

TEST(OffboardStateMachine, LeavingOffboardIsAHoldThatIsNeverUndoneByGust) {
  Harness h;
  h.run_for(2500 * kMs);
  ASSERT_EQ(h.machine.state(), OffboardState::kOffboard);
  h.machine.take_transitions();
  const size_t sent = h.commands.size();
  h.nav_state = kNavStateAutoLoiter;  // the pilot (or PX4's failsafe) took over
  h.run_for(3000 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kPx4Hold);
  EXPECT_NE(h.machine.reason().find("PX4 left offboard (nav_state 4)"), std::string::npos) << h.machine.reason();
  EXPECT_EQ(h.commands.size(), sent) << "Gust does not ask for offboard again";
  EXPECT_TRUE(h.machine.heartbeat()) << "so the pilot can switch back";
  h.nav_state = kNavStateOffboard;
  h.run_for(300 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kOffboard);
  EXPECT_EQ(states(h.machine.take_transitions()),
            (std::vector<OffboardState>{OffboardState::kPx4Hold, OffboardState::kOffboard}));
}

TEST(OffboardStateMachine, ManualEngageOnlyStreamsAndALostPx4IsReported) {
  OffboardOptions o;
  o.engage = Engage::kManual;
  Harness h(o);
  h.run_for(5000 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kStreamingHeartbeat);
  EXPECT_TRUE(h.commands.empty());
  h.nav_state = kNavStateOffboard;
  h.armed = true;
  h.run_for(300 * kMs);
  EXPECT_EQ(h.machine.state(), OffboardState::kOffboard);
  // vehicle_status stops: after px4_timeout_s (3 s) PX4 is gone.
  OffboardStateMachine& m = h.machine;
  m.on_setpoint(h.t + 3100 * kMs);
  m.update(h.t + 3100 * kMs);
  EXPECT_EQ(m.state(), OffboardState::kWaitingForPx4);
  EXPECT_FALSE(m.heartbeat());
}

TEST(OffboardStateMachine, AfterALinkLossGustNeverReEngagesByItself) {
  Harness h;
  h.run_for(2500 * kMs);
  ASSERT_EQ(h.machine.state(), OffboardState::kOffboard);
  // No vehicle_status for 4 s (the link), meanwhile PX4 left offboard.
  OffboardStateMachine& m = h.machine;
  for (TimeNs t = h.t; t < h.t + 4000 * kMs; t += 10 * kMs) {
    m.on_setpoint(t);
    EXPECT_FALSE(m.update(t));
  }
  EXPECT_EQ(m.state(), OffboardState::kWaitingForPx4);
  h.t += 4000 * kMs;
  h.nav_state = kNavStateAutoLoiter;
  const size_t sent = h.commands.size();
  h.run_for(3000 * kMs);
  EXPECT_EQ(m.state(), OffboardState::kPx4Hold) << m.reason();
  EXPECT_EQ(h.commands.size(), sent);
  // Back with PX4 still in offboard instead, it simply goes on.
  Harness g;
  g.run_for(2500 * kMs);
  for (TimeNs t = g.t; t < g.t + 4000 * kMs; t += 10 * kMs) {
    g.machine.on_setpoint(t);
    g.machine.update(t);
  }
  g.t += 4000 * kMs;
  g.run_for(500 * kMs);
  EXPECT_EQ(g.machine.state(), OffboardState::kOffboard);
}

TEST(OffboardStateMachine, OptionsAreValidated) {
  OffboardOptions o;
  EXPECT_EQ(o.validate(), "");
  o.heartbeat_rate_hz = 1.0;
  EXPECT_EQ(o.validate(), "heartbeat_rate_hz = 1: must be in [2, 100] (PX4 needs >= 2 Hz)");
}

}  // namespace
}  // namespace gust::px4
