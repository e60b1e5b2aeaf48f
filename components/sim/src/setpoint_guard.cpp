#include "gust/sim/setpoint_guard.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>

#include "gust/core/math.hpp"

namespace gust::sim {

namespace {

using validate::in;
using validate::in_open_lo;
using validate::issue;
using validate::nonneg;
using validate::num;
using validate::pos;

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

// Angle between a direction and world z, deg.
double tilt_deg(const Eigen::Vector3d& up) { return std::acos(std::clamp(up.normalized().z(), -1.0, 1.0)) * 180.0 / M_PI; }

std::string vec(const Eigen::Vector3d& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

}  // namespace

const char* to_string(RejectReason r) {
  switch (r) {
    case RejectReason::kWrongSource: return "wrong_source";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kFutureStamp: return "future_stamp";
    case RejectReason::kStaleStamp: return "stale_stamp";
    case RejectReason::kOutsideGeofence: return "outside_geofence";
    case RejectReason::kFarFromVehicle: return "far_from_vehicle";
    case RejectReason::kPositionJump: return "position_jump";
    case RejectReason::kSpeed: return "speed";
    case RejectReason::kAcceleration: return "acceleration";
    case RejectReason::kYawRate: return "yaw_rate";
    case RejectReason::kTilt: return "tilt";
    case RejectReason::kThrust: return "thrust";
    case RejectReason::kLanded: return "landed";
  }
  return "unknown";
}

const char* to_string(FailsafeState s) {
  switch (s) {
    case FailsafeState::kWaiting: return "waiting";
    case FailsafeState::kTracking: return "tracking";
    case FailsafeState::kHold: return "hold";
    case FailsafeState::kLand: return "land";
    case FailsafeState::kLanded: return "landed";
  }
  return "unknown";
}

std::optional<ConfigIssue> SetpointGuardConfig::validate() const {
  if (accepted_source.empty()) return ConfigIssue{"accepted_source", "'' must be a non-empty source id"};
  if (!in_open_lo(setpoint_timeout_s, 0, 10)) return issue("setpoint_timeout_s", setpoint_timeout_s, "in (0, 10]");
  if (!in_open_lo(land_timeout_s, 0, 600)) return issue("land_timeout_s", land_timeout_s, "in (0, 600]");
  if (!in(max_stamp_lead_s, 0, 1)) return issue("max_stamp_lead_s", max_stamp_lead_s, "in [0, 1]");
  if (!in_open_lo(max_stamp_age_s, 0, 10)) return issue("max_stamp_age_s", max_stamp_age_s, "in (0, 10]");
  if (!pos(max_position_jump_m)) return issue("max_position_jump_m", max_position_jump_m, "> 0");
  if (!pos(max_distance_from_vehicle_m))
    return issue("max_distance_from_vehicle_m", max_distance_from_vehicle_m, "> 0");
  if (!pos(max_speed_mps)) return issue("max_speed_mps", max_speed_mps, "> 0");
  if (!pos(max_acceleration_mps2)) return issue("max_acceleration_mps2", max_acceleration_mps2, "> 0");
  if (!pos(max_yaw_rate_radps)) return issue("max_yaw_rate_radps", max_yaw_rate_radps, "> 0");
  if (!(pos(max_tilt_deg) && max_tilt_deg < 90)) return issue("max_tilt_deg", max_tilt_deg, "in (0, 90)");
  if (!nonneg(min_thrust_mps2)) return issue("min_thrust_mps2", min_thrust_mps2, ">= 0");
  if (!(std::isfinite(max_thrust_mps2) && max_thrust_mps2 > min_thrust_mps2))
    return issue("max_thrust_mps2", max_thrust_mps2, "> min_thrust_mps2 (" + num(min_thrust_mps2) + ")");
  if (!nonneg(geofence_margin_m)) return issue("geofence_margin_m", geofence_margin_m, ">= 0");
  if (geofence) {
    if (!finite(geofence->min)) return ConfigIssue{"geofence.min", vec(geofence->min) + " must be finite"};
    if (!finite(geofence->max)) return ConfigIssue{"geofence.max", vec(geofence->max) + " must be finite"};
    if (!(geofence->max.array() > geofence->min.array()).all())
      return ConfigIssue{"geofence.max", vec(geofence->max) + " must be > geofence.min " + vec(geofence->min) +
                                             " on every axis"};
  }
  return std::nullopt;
}

SetpointGuardConfig SetpointGuardConfig::load(const ConfigNode& node) {
  SetpointGuardConfig c;
  c.accepted_source = node.get<std::string>("accepted_source", c.accepted_source);
  c.setpoint_timeout_s = node.get<double>("setpoint_timeout_s", c.setpoint_timeout_s);
  c.land_timeout_s = node.get<double>("land_timeout_s", c.land_timeout_s);
  c.max_stamp_lead_s = node.get<double>("max_stamp_lead_s", c.max_stamp_lead_s);
  c.max_stamp_age_s = node.get<double>("max_stamp_age_s", c.max_stamp_age_s);
  c.max_position_jump_m = node.get<double>("max_position_jump_m", c.max_position_jump_m);
  c.max_distance_from_vehicle_m = node.get<double>("max_distance_from_vehicle_m", c.max_distance_from_vehicle_m);
  c.max_speed_mps = node.get<double>("max_speed_mps", c.max_speed_mps);
  c.max_acceleration_mps2 = node.get<double>("max_acceleration_mps2", c.max_acceleration_mps2);
  c.max_yaw_rate_radps = node.get<double>("max_yaw_rate_radps", c.max_yaw_rate_radps);
  c.max_tilt_deg = node.get<double>("max_tilt_deg", c.max_tilt_deg);
  c.min_thrust_mps2 = node.get<double>("min_thrust_mps2", c.min_thrust_mps2);
  c.max_thrust_mps2 = node.get<double>("max_thrust_mps2", c.max_thrust_mps2);
  c.geofence_margin_m = node.get<double>("geofence_margin_m", c.geofence_margin_m);
  if (node.has("geofence")) {
    const ConfigNode g = node.child("geofence");
    c.geofence = Box{g.required<Eigen::Vector3d>("min"), g.required<Eigen::Vector3d>("max")};
  }
  if (const auto bad = c.validate()) node.fail(bad->key, bad->message);
  return c;
}

Box resolve_geofence(const SetpointGuardConfig& config, const Eigen::Vector3d& world_min,
                     const Eigen::Vector3d& world_max, bool ground) {
  if (config.geofence) return *config.geofence;
  const double m = config.geofence_margin_m;
  Box b{world_min.array() + m, world_max.array() - m};
  if (ground) b.min.z() = std::max(b.min.z(), m);
  if (!(b.max.array() > b.min.array()).all())
    throw std::invalid_argument("setpoint_guard.geofence_margin_m = " + num(m) + " leaves no room in the world bounds " +
                                vec(world_min) + " .. " + vec(world_max));
  return b;
}

SetpointGuard::SetpointGuard(const SetpointGuardConfig& config, const Box& geofence)
    : config_(config), geofence_(geofence) {
  if (const auto bad = config.validate())
    throw std::invalid_argument("SetpointGuard: " + bad->key + " = " + bad->message);
  if (!finite(geofence.min) || !finite(geofence.max) || !(geofence.max.array() > geofence.min.array()).all())
    throw std::invalid_argument("SetpointGuard: geofence " + vec(geofence.min) + " .. " + vec(geofence.max) +
                                " must be finite with max > min on every axis");
}

uint64_t SetpointGuard::rejected_total() const { return std::accumulate(rejected_.begin(), rejected_.end(), uint64_t{0}); }

std::optional<std::pair<RejectReason, std::string>> SetpointGuard::first_violation(
    const SetpointCandidate& sp, TimeNs now, const VehicleState& vehicle) const {
  using R = RejectReason;
  auto bad = [](R r, std::string d) { return std::optional<std::pair<R, std::string>>({r, std::move(d)}); };
  if (state_ == FailsafeState::kLanded) return bad(R::kLanded, "the vehicle has landed");
  if (sp.source_id != config_.accepted_source)
    return bad(R::kWrongSource, "source_id '" + sp.source_id + "', accepted '" + config_.accepted_source + "'");
  const bool att_finite = !sp.attitude_valid || (sp.attitude.coeffs().allFinite() && finite(sp.body_rates) &&
                                                 std::isfinite(sp.thrust) && sp.attitude.norm() > 1e-6);
  if (!finite(sp.position) || !finite(sp.velocity) || !finite(sp.acceleration) || !std::isfinite(sp.yaw) ||
      !std::isfinite(sp.yaw_rate) || !att_finite)
    return bad(R::kNonFinite, "a field is NaN, infinite or a zero quaternion");
  const double lead = to_sec(sp.stamp - now);
  if (lead > config_.max_stamp_lead_s)
    return bad(R::kFutureStamp, "stamp " + num(lead) + " s ahead of now > " + num(config_.max_stamp_lead_s));
  if (-lead > config_.max_stamp_age_s)
    return bad(R::kStaleStamp, "stamp " + num(-lead) + " s old > " + num(config_.max_stamp_age_s));
  if (!geofence_.contains(sp.position))
    return bad(R::kOutsideGeofence,
               "position " + vec(sp.position) + " outside " + vec(geofence_.min) + " .. " + vec(geofence_.max));
  const double d_vehicle = (sp.position - vehicle.position).norm();
  if (d_vehicle > config_.max_distance_from_vehicle_m)
    return bad(R::kFarFromVehicle,
               num(d_vehicle) + " m from the vehicle > " + num(config_.max_distance_from_vehicle_m));
  if (state_ == FailsafeState::kTracking && last_) {
    const double jump = (sp.position - last_->position).norm();
    if (jump > config_.max_position_jump_m)
      return bad(R::kPositionJump,
                 num(jump) + " m from the previous setpoint > " + num(config_.max_position_jump_m));
  }
  if (sp.velocity.norm() > config_.max_speed_mps)
    return bad(R::kSpeed, "|v| = " + num(sp.velocity.norm()) + " m/s > " + num(config_.max_speed_mps));
  if (sp.acceleration.norm() > config_.max_acceleration_mps2)
    return bad(R::kAcceleration,
               "|a| = " + num(sp.acceleration.norm()) + " m/s^2 > " + num(config_.max_acceleration_mps2));
  if (std::abs(sp.yaw_rate) > config_.max_yaw_rate_radps)
    return bad(R::kYawRate, "|yaw_rate| = " + num(std::abs(sp.yaw_rate)) + " rad/s > " +
                                num(config_.max_yaw_rate_radps));
  const Eigen::Vector3d thrust_dir = sp.acceleration + kGravity * Eigen::Vector3d::UnitZ();
  if (!(thrust_dir.z() > 0) || tilt_deg(thrust_dir) > config_.max_tilt_deg)
    return bad(R::kTilt, "the acceleration asks for a tilt of " + num(tilt_deg(thrust_dir)) + " deg > " +
                             num(config_.max_tilt_deg));
  if (sp.attitude_valid) {
    const double att_tilt = tilt_deg(sp.attitude.normalized().toRotationMatrix().col(2));
    if (att_tilt > config_.max_tilt_deg)
      return bad(R::kTilt, "attitude tilt " + num(att_tilt) + " deg > " + num(config_.max_tilt_deg));
    if (sp.thrust < config_.min_thrust_mps2 || sp.thrust > config_.max_thrust_mps2)
      return bad(R::kThrust, "thrust " + num(sp.thrust) + " m/s^2 outside [" + num(config_.min_thrust_mps2) + ", " +
                                 num(config_.max_thrust_mps2) + "]");
  }
  return std::nullopt;
}

FailsafeTransition SetpointGuard::go(FailsafeState to, TimeNs at, std::string reason) {
  FailsafeTransition t{state_, to, at, std::move(reason)};
  state_ = to;
  since_ = at;
  return t;
}

SetpointVerdict SetpointGuard::check(const SetpointCandidate& sp, TimeNs now, const VehicleState& vehicle) {
  SetpointVerdict v;
  if (auto bad = first_violation(sp, now, vehicle)) {
    ++rejected_[static_cast<size_t>(bad->first)];
    v.reason = bad->first;
    v.detail = std::move(bad->second);
    return v;
  }
  v.accepted = true;
  ++accepted_;
  last_ = sp;
  last_time_ = now;
  if (state_ != FailsafeState::kTracking)
    v.transition = go(FailsafeState::kTracking, now,
                      std::string(state_ == FailsafeState::kWaiting ? "first accepted setpoint"
                                                                    : "accepted setpoints again") +
                          " from '" + sp.source_id + "': tracking");
  return v;
}

std::vector<FailsafeTransition> SetpointGuard::update(TimeNs now) {
  std::vector<FailsafeTransition> out;
  if (state_ == FailsafeState::kTracking) {
    const TimeNs due = last_time_ + from_sec(config_.setpoint_timeout_s);
    if (now >= due)
      out.push_back(go(FailsafeState::kHold, due,
                       "no accepted setpoint for " + num(config_.setpoint_timeout_s) + " s: holding"));
  }
  if (state_ == FailsafeState::kHold) {
    const TimeNs due = since_ + from_sec(config_.land_timeout_s);
    if (now >= due)
      out.push_back(go(FailsafeState::kLand, due,
                       "no accepted setpoint for " + num(config_.land_timeout_s) + " s in hold: landing"));
  }
  return out;
}

std::optional<FailsafeTransition> SetpointGuard::touched_down(TimeNs now) {
  if (state_ == FailsafeState::kLanded) return std::nullopt;
  return go(FailsafeState::kLanded, now, "touched down");
}

}  // namespace gust::sim
