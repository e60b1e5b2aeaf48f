#include "gust/px4/offboard_state_machine.hpp"

#include <cstdio>

#include "gust/core/validate.hpp"
#include "gust/px4/px4_topics.hpp"

namespace gust::px4 {

namespace {

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f s", s);
  return buf;
}

}  // namespace

const char* to_string(OffboardState s) {
  switch (s) {
    case OffboardState::kWaitingForPx4:
      return "WAITING_FOR_PX4";
    case OffboardState::kWaitingForSetpoints:
      return "WAITING_FOR_SETPOINTS";
    case OffboardState::kStreamingHeartbeat:
      return "STREAMING_HEARTBEAT";
    case OffboardState::kRequestingOffboard:
      return "REQUESTING_OFFBOARD";
    case OffboardState::kArming:
      return "ARMING";
    case OffboardState::kOffboard:
      return "OFFBOARD";
    case OffboardState::kPx4Hold:
      return "PX4_HOLD";
    case OffboardState::kGustFailed:
      return "GUST_FAILED";
  }
  return "?";
}

std::string OffboardOptions::validate() const {
  using namespace gust::validate;
  if (!in_open_lo(px4_timeout_s, 0.0, 60.0)) return "px4_timeout_s = " + num(px4_timeout_s) + ": must be in (0, 60]";
  if (!in_open_lo(setpoint_timeout_s, 0.0, 10.0))
    return "setpoint_timeout_s = " + num(setpoint_timeout_s) + ": must be in (0, 10]";
  if (!in(stream_before_switch_s, 0.0, 60.0))
    return "stream_before_switch_s = " + num(stream_before_switch_s) + ": must be in [0, 60]";
  if (!in_open_lo(command_retry_s, 0.0, 60.0))
    return "command_retry_s = " + num(command_retry_s) + ": must be in (0, 60]";
  // PX4 needs the heartbeat at >= 2 Hz.
  if (!in(heartbeat_rate_hz, 2.0, 100.0))
    return "heartbeat_rate_hz = " + num(heartbeat_rate_hz) + ": must be in [2, 100] (PX4 needs >= 2 Hz)";
  return "";
}

OffboardStateMachine::OffboardStateMachine(const OffboardOptions& options) : options_(options) {}

void OffboardStateMachine::on_vehicle_status(uint8_t nav_state, bool armed, TimeNs now) {
  have_status_ = true;
  last_status_ = now;
  nav_state_ = nav_state;
  armed_ = armed;
}

void OffboardStateMachine::on_setpoint(TimeNs now) {
  have_setpoint_ = true;
  last_setpoint_ = now;
}

void OffboardStateMachine::on_command_ack(uint32_t command, uint8_t result, TimeNs now) {
  (void)command;
  (void)now;
  if (result != kResultAccepted && result != kResultInProgress) ++commands_rejected_;
}

bool OffboardStateMachine::heartbeat() const {
  switch (state_) {
    case OffboardState::kStreamingHeartbeat:
    case OffboardState::kRequestingOffboard:
    case OffboardState::kArming:
    case OffboardState::kOffboard:
    case OffboardState::kPx4Hold:
      return true;
    default:
      return false;
  }
}

bool OffboardStateMachine::heartbeat_due(TimeNs now) {
  if (!heartbeat()) {
    next_heartbeat_.reset();
    return false;
  }
  // On a grid of the heartbeat period from the first one, a tenth of it early allowed
  // (the caller's timer runs at the heartbeat rate; its ticks may jitter).
  const TimeNs period = from_hz(options_.heartbeat_rate_hz);
  if (next_heartbeat_ && now < *next_heartbeat_ - period / 10) return false;
  next_heartbeat_ = next_heartbeat_ && *next_heartbeat_ + period > now ? *next_heartbeat_ + period : now + period;
  return true;
}

std::vector<OffboardTransition> OffboardStateMachine::take_transitions() {
  std::vector<OffboardTransition> t;
  t.swap(transitions_);
  return t;
}

void OffboardStateMachine::go(OffboardState to, TimeNs at, std::string reason) {
  if (to == state_) return;
  transitions_.push_back({state_, to, at, reason});
  previous_ = state_;
  state_ = to;
  reason_ = std::move(reason);
  last_command_.reset();  // a state that commands sends at once
  if (to == OffboardState::kStreamingHeartbeat) streaming_since_ = at;
  if (to == OffboardState::kOffboard) engaged_once_ = true;
}

void OffboardStateMachine::follow_px4(TimeNs now) {
  const bool offboard = nav_state_ == kNavStateOffboard;
  const std::string nav = "nav_state " + std::to_string(nav_state_);
  switch (state_) {
    case OffboardState::kStreamingHeartbeat:
      if (offboard && armed_) {
        go(OffboardState::kOffboard, now, "PX4 is in offboard and armed");
      } else if (engaged_once_) {
        // PX4 was in offboard with Gust before (then the link dropped, or it left): whoever
        // took it out decides; Gust does not ask again by itself.
        go(OffboardState::kPx4Hold, now, "PX4 is not in offboard (" + nav + ") after Gust flew it: no re-engage");
      } else if (options_.engage == Engage::kAuto) {
        if (offboard)
          go(OffboardState::kArming, now, "PX4 is in offboard, disarmed");
        else if (now - streaming_since_ >= from_sec(options_.stream_before_switch_s))
          go(OffboardState::kRequestingOffboard, now,
             "heartbeat for " + seconds(options_.stream_before_switch_s) + ": asking for offboard");
      }
      break;
    case OffboardState::kRequestingOffboard:
      if (offboard) go(armed_ ? OffboardState::kOffboard : OffboardState::kArming, now, "PX4 switched to offboard");
      break;
    case OffboardState::kArming:
      if (!offboard)
        go(OffboardState::kPx4Hold, now, "PX4 left offboard while arming (" + nav + ")");
      else if (armed_)
        go(OffboardState::kOffboard, now, "PX4 armed in offboard");
      break;
    case OffboardState::kOffboard:
      if (!offboard)
        go(OffboardState::kPx4Hold, now, "PX4 left offboard (" + nav + "): Gust holds, PX4 flies");
      else if (!armed_)
        go(OffboardState::kPx4Hold, now, "PX4 disarmed in offboard");
      break;
    case OffboardState::kPx4Hold:
      if (offboard && armed_) go(OffboardState::kOffboard, now, "PX4 back in offboard (switched by the pilot)");
      break;
    default:
      break;
  }
}

std::optional<OffboardCommand> OffboardStateMachine::send_at_retry_rate(const OffboardCommand& cmd, TimeNs now) {
  if (last_command_ && now - *last_command_ < from_sec(options_.command_retry_s)) return std::nullopt;
  last_command_ = now;
  ++commands_sent_;
  return cmd;
}

std::optional<OffboardCommand> OffboardStateMachine::hold_request(TimeNs now, bool px4_live) {
  // Only while PX4 still flies offboard: once it left (Hold, its failsafe, a pilot) it decides.
  if (!px4_live || nav_state_ != kNavStateOffboard) return std::nullopt;
  auto cmd = send_at_retry_rate(
      {kCmdDoSetMode, kModeFlagCustomModeEnabled, kPx4CustomMainModeAuto, kPx4CustomSubModeAutoLoiter}, now);
  if (cmd) ++hold_requests_;
  return cmd;
}

std::optional<OffboardCommand> OffboardStateMachine::update(TimeNs now) {
  const bool px4_live = have_status_ && now - last_status_ <= from_sec(options_.px4_timeout_s);
  const bool setpoints_live = have_setpoint_ && now - last_setpoint_ <= from_sec(options_.setpoint_timeout_s);
  if (state_ == OffboardState::kGustFailed) return hold_request(now, px4_live);  // latched (see the header)
  if (!px4_live) {
    if (state_ != OffboardState::kWaitingForPx4)
      go(OffboardState::kWaitingForPx4, now,
         "no vehicle_status for " + seconds(options_.px4_timeout_s) + ": PX4 link lost");
    return std::nullopt;
  }
  if (state_ == OffboardState::kWaitingForPx4)
    go(OffboardState::kWaitingForSetpoints, now, "PX4 vehicle_status received");
  if (state_ == OffboardState::kWaitingForSetpoints) {
    if (!setpoints_live) return std::nullopt;
    go(OffboardState::kStreamingHeartbeat, now, "NMPC setpoints flow: heartbeat on");
  }
  if (!setpoints_live) {
    go(OffboardState::kGustFailed, now,
       "no NMPC setpoint for " + seconds(options_.setpoint_timeout_s) +
           ": heartbeat stopped and Hold asked of PX4 (it brakes now; its offboard-loss failsafe is the backstop)");
    return hold_request(now, true);
  }
  follow_px4(now);

  std::optional<OffboardCommand> cmd;
  if (state_ == OffboardState::kRequestingOffboard)
    cmd = OffboardCommand{kCmdDoSetMode, kModeFlagCustomModeEnabled, kPx4CustomMainModeOffboard};
  else if (state_ == OffboardState::kArming)
    cmd = OffboardCommand{kCmdComponentArmDisarm, 1.0f, 0.0f};
  if (!cmd) return std::nullopt;
  return send_at_retry_rate(*cmd, now);
}

}  // namespace gust::px4
