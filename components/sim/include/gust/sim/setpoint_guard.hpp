// SetpointGuard: what a vehicle accepts as a command, and what it does without one.
//
// The vehicle side of trajectory_setpoint (the sim's command input today, a flight
// controller bridge later): plain C++, time and state as inputs, no bus, no clock.
//
//   SetpointGuard guard(config, geofence);
//   on a candidate:  guard.update(now) first (timeouts are observed there), then
//                    SetpointVerdict v = guard.check(candidate, now, vehicle);
//                    if (v.accepted) fly it; else count / warn v.reason
//                    v.transition: WAITING/HOLD/LAND -> TRACKING (the stream is back)
//   on a timer:      for (auto& t : guard.update(now)) command hold / land at t.at
//   at touchdown:    guard.touched_down(now)
//
// check() accepts a candidate only if, in this order (the first failed rule is the
// reason): source_id == accepted_source; every field finite; the stamp is at most
// max_stamp_lead_s ahead of now (future) and at most max_stamp_age_s behind it (stale);
// the position is inside the geofence box, within max_distance_from_vehicle_m of the
// vehicle and, while TRACKING, within max_position_jump_m of the previous accepted
// setpoint; |velocity| <= max_speed_mps; |acceleration| <= max_acceleration_mps2;
// |yaw_rate| <= max_yaw_rate_radps; the tilt of the commanded thrust direction
// (acceleration + g e_z, which must point up) and, when attitude_valid, of the attitude
// <= max_tilt_deg; when attitude_valid, thrust in [min_thrust_mps2, max_thrust_mps2].
// A rejected candidate changes nothing but its counter: it is not a setpoint, so a
// stream of rejected candidates is a lost stream.
//
// Failsafe (PX4's offboard loss: COM_OF_LOSS_T, then the failsafe action), explicit
// state and times:
//   WAITING  no setpoint accepted yet: the vehicle holds where it started (no timeout)
//   TRACKING flying the accepted setpoints
//   HOLD     no accepted setpoint for setpoint_timeout_s: brake to a stop and hold
//   LAND     land_timeout_s in HOLD without an accepted setpoint: descend to the ground
//   LANDED   touched down (touched_down()): final, every candidate is rejected
// An accepted setpoint in HOLD or LAND resumes TRACKING. Transition times are exact
// (the deadline that expired), however late update() is called.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gust/core/config.hpp"
#include "gust/core/time.hpp"
#include "gust/core/validate.hpp"

namespace gust::sim {

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// The keys of gust_sim's `setpoint_guard:` section (config/sim.yaml).
struct SetpointGuardConfig {
  std::string accepted_source = "nmpc";     // `accepted_source`: the only source_id flown
  double setpoint_timeout_s = 0.5;          // s without an accepted setpoint -> HOLD, in (0, 10]
  double land_timeout_s = 5.0;              // s in HOLD -> LAND, in (0, 600]
  double max_stamp_lead_s = 0.1;            // s a stamp may be ahead of now, in [0, 1]
  double max_stamp_age_s = 0.3;             // s a stamp may be behind now, in (0, 10]
  double max_position_jump_m = 1.0;         // m from the previous accepted setpoint (TRACKING), > 0
  double max_distance_from_vehicle_m = 3.0; // m from the vehicle, > 0
  double max_speed_mps = 8.0;               // m/s, |velocity|, > 0
  double max_acceleration_mps2 = 20.0;      // m/s^2, |acceleration| (excl. gravity), > 0
  double max_yaw_rate_radps = 3.0;          // rad/s, > 0
  double max_tilt_deg = 75.0;               // deg, thrust direction and attitude, in (0, 90)
  double min_thrust_mps2 = 0.0;             // m/s^2, mass-normalised (attitude_valid), >= 0
  double max_thrust_mps2 = 30.0;            // m/s^2, > min_thrust_mps2
  // `geofence: {min: [x, y, z], max: [x, y, z]}`; absent: the world bounds shrunk by
  // geofence_margin_m (and the ground plane z = 0 raised by it), see default_geofence().
  std::optional<Box> geofence;
  double geofence_margin_m = 0.3;           // m, >= 0

  // First field that breaks its rule (single-field and cross-field), or nullopt.
  std::optional<ConfigIssue> validate() const;
  // Reads the keys above (all optional) from `node`; throws gust::ConfigError naming the
  // file, key, value and rule. Unknown keys are rejected by the caller's finish().
  static SetpointGuardConfig load(const ConfigNode& node);
};

// The configured geofence, else [world_min + margin, world_max - margin] with z_min at
// least margin above the ground (z = 0) when there is one. Throws std::invalid_argument
// when the margin leaves no room.
Box resolve_geofence(const SetpointGuardConfig& config, const Eigen::Vector3d& world_min,
                     const Eigen::Vector3d& world_max, bool ground);

// A candidate, converted from the message (world frame, SI).
struct SetpointCandidate {
  std::string source_id;
  TimeNs stamp = 0;  // bus time the setpoint is for
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // excl. gravity
  double yaw = 0.0;
  double yaw_rate = 0.0;
  bool attitude_valid = false;
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d body_rates = Eigen::Vector3d::Zero();
  double thrust = 0.0;  // m/s^2, mass-normalised
};

struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s, world
};

enum class RejectReason {
  kWrongSource,
  kNonFinite,
  kFutureStamp,
  kStaleStamp,
  kOutsideGeofence,
  kFarFromVehicle,
  kPositionJump,
  kSpeed,
  kAcceleration,
  kYawRate,
  kTilt,
  kThrust,
  kLanded,
};
inline constexpr int kRejectReasonCount = 13;
const char* to_string(RejectReason r);  // "wrong_source", "non_finite", ...

enum class FailsafeState { kWaiting, kTracking, kHold, kLand, kLanded };
const char* to_string(FailsafeState s);  // "waiting", "tracking", "hold", "land", "landed"

struct FailsafeTransition {
  FailsafeState from = FailsafeState::kWaiting;
  FailsafeState to = FailsafeState::kWaiting;
  TimeNs at = 0;       // bus time it happened
  std::string reason;  // e.g. "no accepted setpoint for 0.5 s"
};

struct SetpointVerdict {
  bool accepted = false;
  std::optional<RejectReason> reason;    // when rejected
  std::string detail;                    // when rejected: the values, e.g. "|v| = 12 m/s > 8"
  std::optional<FailsafeTransition> transition;  // when accepting changed the state
};

class SetpointGuard {
 public:
  // Throws std::invalid_argument naming the field when config.validate() fails or the
  // geofence is empty.
  SetpointGuard(const SetpointGuardConfig& config, const Box& geofence);

  SetpointVerdict check(const SetpointCandidate& sp, TimeNs now, const VehicleState& vehicle);
  // Timeouts up to `now`, in order (TRACKING -> HOLD -> LAND may both expire at once).
  std::vector<FailsafeTransition> update(TimeNs now);
  // The vehicle has touched down: LANDED, final (nullopt when already LANDED).
  std::optional<FailsafeTransition> touched_down(TimeNs now);

  FailsafeState state() const { return state_; }
  // Bus time the current state began (0 in WAITING).
  TimeNs state_since() const { return since_; }
  const std::optional<SetpointCandidate>& last_accepted() const { return last_; }
  TimeNs last_accepted_time() const { return last_time_; }  // receive time

  uint64_t accepted() const { return accepted_; }
  uint64_t rejected(RejectReason r) const { return rejected_[static_cast<size_t>(r)]; }
  uint64_t rejected_total() const;
  const SetpointGuardConfig& config() const { return config_; }
  const Box& geofence() const { return geofence_; }

 private:
  std::optional<std::pair<RejectReason, std::string>> first_violation(const SetpointCandidate& sp, TimeNs now,
                                                                      const VehicleState& vehicle) const;
  FailsafeTransition go(FailsafeState to, TimeNs at, std::string reason);

  SetpointGuardConfig config_;
  Box geofence_;
  FailsafeState state_ = FailsafeState::kWaiting;
  TimeNs since_ = 0;
  std::optional<SetpointCandidate> last_;
  TimeNs last_time_ = 0;
  uint64_t accepted_ = 0;
  std::array<uint64_t, kRejectReasonCount> rejected_{};
};

}  // namespace gust::sim
