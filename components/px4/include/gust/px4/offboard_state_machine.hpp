// The offboard handshake with PX4, as a plain state machine: time is an argument,
// nothing is sent from here, the caller (Px4Component) turns its outputs into
// offboard_control_mode / vehicle_command samples.
//
// What PX4 requires (PX4 v1.16 offboard mode): an OffboardControlMode stream at >= 2 Hz
// before it accepts a switch to offboard and all the time while in it; when the stream
// stops for COM_OF_LOSS_T (default 1 s) PX4 leaves offboard for its own failsafe
// (COM_OBL_RC_ACT: position hold, land, RTL ...).
//
// States (msg::OffboardState, published on `offboard_status`):
//   kWaitingForPx4        no vehicle_status within px4_timeout_s (yet, or lost). Nothing sent:
//                         a lost link also stops the heartbeat, and PX4, which no longer
//                         hears Gust either, takes its offboard-loss failsafe.
//   kWaitingForSetpoints  PX4 is there, no live NMPC setpoint stream: no heartbeat (PX4
//                         would fly stale setpoints).
//   kStreamingHeartbeat   setpoints live: heartbeat + setpoints flow; after
//                         stream_before_switch_s (PX4 wants a steady stream first) ->
//                         kRequestingOffboard when engage = auto. engage = manual stays
//                         here until PX4 reports offboard (a pilot switched).
//   kRequestingOffboard   VEHICLE_CMD_DO_SET_MODE (custom, main mode OFFBOARD) every
//                         command_retry_s until vehicle_status shows nav_state OFFBOARD.
//   kArming               VEHICLE_CMD_COMPONENT_ARM_DISARM (arm) every command_retry_s
//                         until vehicle_status shows armed (engage = auto only).
//   kOffboard             PX4 in offboard and armed: it flies Gust's setpoints.
//   kPx4Hold              PX4 left offboard by itself (pilot, PX4 failsafe, disarm): Gust
//                         never asks for offboard again on its own, also not after a link
//                         loss (once it has flown the vehicle, engage = auto is spent); it
//                         keeps streaming so a pilot can switch back (-> kOffboard), and
//                         reports the hold.
//   kGustFailed           no NMPC setpoint for setpoint_timeout_s while streaming: Gust
//                         asks PX4 for Hold at once (VEHICLE_CMD_DO_SET_MODE AUTO/LOITER,
//                         every command_retry_s while PX4 is still in offboard), so the
//                         vehicle brakes now instead of flying the last setpoint, and the
//                         heartbeat STOPS, so PX4's offboard-loss failsafe takes over after
//                         COM_OF_LOSS_T even if PX4 refuses or never hears the Hold. Latched: a restarted NMPC does not put the
//                         vehicle back into offboard by itself (restart gust_px4, or a
//                         pilot re-engages); when PX4 is no longer in offboard the state
//                         is reported but nothing else changes.
// A command PX4 acknowledges with a rejection is counted and retried at command_retry_s.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gust/core/time.hpp"

namespace gust::px4 {

enum class OffboardState {
  kWaitingForPx4,
  kWaitingForSetpoints,
  kStreamingHeartbeat,
  kRequestingOffboard,
  kArming,
  kOffboard,
  kPx4Hold,
  kGustFailed,
};
const char* to_string(OffboardState s);

enum class Engage { kAuto, kManual };

struct OffboardOptions {
  Engage engage = Engage::kAuto;
  double px4_timeout_s = 3.0;           // s without vehicle_status: PX4 is gone (PX4 sends >= 1 Hz)
  double setpoint_timeout_s = 0.3;      // s without an NMPC setpoint: Gust failed
  double stream_before_switch_s = 1.0;  // s of heartbeat before asking for offboard
  double command_retry_s = 0.5;         // s between repeated commands
  double heartbeat_rate_hz = 10.0;      // PX4 needs >= 2 Hz
  std::string validate() const;         // "" or "field = value: must be rule"
};

struct OffboardTransition {
  OffboardState from, to;
  TimeNs at;
  std::string reason;
};

// What the caller sends now.
struct OffboardCommand {
  uint32_t command = 0;  // kCmdDoSetMode or kCmdComponentArmDisarm (px4_topics.hpp)
  float param1 = 0, param2 = 0, param3 = 0;
};

class OffboardStateMachine {
 public:
  explicit OffboardStateMachine(const OffboardOptions& options = {});

  // PX4's vehicle_status at Gust time `now`.
  void on_vehicle_status(uint8_t nav_state, bool armed, TimeNs now);
  // An NMPC trajectory_setpoint arrived (and passed its checks) at `now`.
  void on_setpoint(TimeNs now);
  // PX4 acknowledged a command: result (px4_topics.hpp kResult*).
  void on_command_ack(uint32_t command, uint8_t result, TimeNs now);
  // Timeouts and retries due at `now`; call at least at the heartbeat rate.
  // Returns the command to send now, if any.
  std::optional<OffboardCommand> update(TimeNs now);

  OffboardState state() const { return state_; }
  OffboardState previous() const { return previous_; }
  const std::string& reason() const { return reason_; }
  // offboard_control_mode (and the setpoints) should be sent in this state.
  bool heartbeat() const;
  // Whether a heartbeat is due at `now` (at heartbeat_rate_hz while heartbeat()); marks it sent.
  bool heartbeat_due(TimeNs now);
  // Transitions since the last call, in order.
  std::vector<OffboardTransition> take_transitions();

  uint8_t nav_state() const { return nav_state_; }  // 255 before any vehicle_status
  bool armed() const { return armed_; }
  uint64_t commands_sent() const { return commands_sent_; }
  uint64_t commands_rejected() const { return commands_rejected_; }
  uint64_t hold_requests() const { return hold_requests_; }  // DO_SET_MODE Hold sent in kGustFailed

 private:
  void go(OffboardState to, TimeNs at, std::string reason);
  void follow_px4(TimeNs now);
  std::optional<OffboardCommand> hold_request(TimeNs now, bool px4_live);
  // cmd when command_retry_s has passed since the last command sent (then counted), else none.
  std::optional<OffboardCommand> send_at_retry_rate(const OffboardCommand& cmd, TimeNs now);

  OffboardOptions options_;
  OffboardState state_ = OffboardState::kWaitingForPx4;
  OffboardState previous_ = OffboardState::kWaitingForPx4;
  std::string reason_ = "started";
  std::vector<OffboardTransition> transitions_;
  bool have_status_ = false;
  TimeNs last_status_ = 0;
  uint8_t nav_state_ = 255;
  bool armed_ = false;
  bool have_setpoint_ = false;
  TimeNs last_setpoint_ = 0;
  TimeNs streaming_since_ = 0;
  bool engaged_once_ = false;  // has been in kOffboard: never requests offboard again
  std::optional<TimeNs> last_command_;
  std::optional<TimeNs> next_heartbeat_;
  uint64_t commands_sent_ = 0;
  uint64_t commands_rejected_ = 0;
  uint64_t hold_requests_ = 0;
};

}  // namespace gust::px4
