#include "gust/msgs/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gust/core/math.hpp"
#include "gust/core/validate.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::msgs {

namespace {

using validate::num;

bool finite(const msg::Vector3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }
double max_abs(const msg::Vector3& v) { return to_eigen(v).cwiseAbs().maxCoeff(); }
bool nonneg(const msg::Vector3& v) { return finite(v) && v.x() >= 0 && v.y() >= 0 && v.z() >= 0; }

std::string vec(const msg::Vector3& v) { return "(" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + ")"; }

std::string check_quaternion(const msg::Quaternion& q, double tolerance) {
  const double n = std::sqrt(q.w() * q.w() + q.x() * q.x() + q.y() * q.y() + q.z() * q.z());
  if (!std::isfinite(n)) return "orientation: non-finite";
  if (std::abs(n - 1.0) > tolerance) return "orientation: |q| = " + num(n) + ", must be 1 +- " + num(tolerance);
  return "";
}

}  // namespace

std::string check_odometry(const msg::Odometry& m, const StateLimits& l) {
  if (!finite(m.position()) || !finite(m.velocity()) || !finite(m.angular_velocity()))
    return "non-finite position, velocity or angular_velocity";
  if (std::string q = check_quaternion(m.orientation(), l.quaternion_tolerance); !q.empty()) return q;
  if (max_abs(m.position()) > l.max_abs_position)
    return "position " + vec(m.position()) + " beyond +-" + num(l.max_abs_position) + " m";
  if (to_eigen(m.velocity()).norm() > l.max_speed)
    return "speed " + num(to_eigen(m.velocity()).norm()) + " m/s above " + num(l.max_speed) + " m/s";
  if (max_abs(m.angular_velocity()) > l.max_body_rate)
    return "angular_velocity " + vec(m.angular_velocity()) + " beyond +-" + num(l.max_body_rate) + " rad/s";
  if (!nonneg(m.position_sigma()) || !nonneg(m.velocity_sigma())) return "negative or non-finite sigma";
  return "";
}

double envelope_from_thrust(double thrust_max) { return std::max(0.0, thrust_max - kGravity); }

std::string check_external_force(const msg::ExternalForce& m, double envelope) {
  if (!finite(m.force())) return "force: non-finite";
  if (!nonneg(m.sigma())) return "sigma " + vec(m.sigma()) + ": must be finite and >= 0";
  if (!finite(m.nominal_force())) return "nominal_force: non-finite";
  if (!nonneg(m.residual_bound())) return "residual_bound " + vec(m.residual_bound()) + ": must be finite and >= 0";
  if (max_abs(m.force()) > envelope)
    return "force " + vec(m.force()) + " outside the physical envelope +-" + num(envelope) + " m/s^2";
  if (m.nominal_valid() && max_abs(m.nominal_force()) > envelope)
    return "nominal_force " + vec(m.nominal_force()) + " outside the physical envelope +-" + num(envelope) +
           " m/s^2";
  return "";
}

std::string check_goal(const msg::Goal& m) {
  if (!std::isfinite(m.x()) || !std::isfinite(m.y()) || !std::isfinite(m.z())) return "non-finite position";
  if (!std::isfinite(m.tolerance()) || m.tolerance() < 0) return "tolerance " + num(m.tolerance()) + ": must be >= 0";
  if (!std::isfinite(m.yaw())) return "non-finite yaw";
  return "";
}

std::string check_reference_path(const msg::ReferencePath& m, const StateLimits& l) {
  const auto& s = m.samples();
  if (s.empty()) return "no samples";
  if (!std::isfinite(m.dt()) || m.dt() <= 0) return "dt " + num(m.dt()) + ": must be > 0";
  if (!finite(m.nominal_force())) return "nominal_force: non-finite";
  for (size_t i = 0; i < s.size(); ++i) {
    const std::string at = "sample " + std::to_string(i) + ": ";
    if (!finite(s[i].position()) || !finite(s[i].velocity()) || !finite(s[i].acceleration()) ||
        !std::isfinite(s[i].yaw()))
      return at + "non-finite";
    if (max_abs(s[i].position()) > l.max_abs_position)
      return at + "position beyond +-" + num(l.max_abs_position) + " m";
    if (to_eigen(s[i].velocity()).norm() > l.max_speed)
      return at + "speed " + num(to_eigen(s[i].velocity()).norm()) + " m/s above " + num(l.max_speed) + " m/s";
    if (i > 0 && s[i].t_ns() <= s[i - 1].t_ns()) return at + "t_ns not after the previous sample's";
  }
  return "";
}

std::string check_corridor(const msg::Corridor& m, int max_halfspaces, const StateLimits& l) {
  const auto& polys = m.polytopes();
  if (polys.empty()) return "no polytopes";
  for (size_t i = 0; i < polys.size(); ++i) {
    const auto& hs = polys[i].halfspaces();
    const std::string at = "polytope " + std::to_string(i) + ": ";
    if (hs.size() < 4 || hs.size() > static_cast<size_t>(max_halfspaces))
      return at + std::to_string(hs.size()) + " halfspaces, must be 4.." + std::to_string(max_halfspaces);
    for (size_t j = 0; j < hs.size(); ++j) {
      const double n = to_eigen(hs[j].normal()).norm();
      if (!std::isfinite(n) || !std::isfinite(hs[j].offset())) return at + "non-finite halfspace " + std::to_string(j);
      if (std::abs(n - 1.0) > 1e-3) return at + "normal " + std::to_string(j) + " has length " + num(n) + ", must be 1";
      if (std::abs(hs[j].offset()) > l.max_abs_position)
        return at + "offset " + num(hs[j].offset()) + " beyond +-" + num(l.max_abs_position) + " m";
    }
  }
  for (size_t k = 0; k < m.sample_polytope().size(); ++k)
    if (m.sample_polytope()[k] >= polys.size())
      return "sample_polytope[" + std::to_string(k) + "] = " + std::to_string(m.sample_polytope()[k]) +
             " out of range (" + std::to_string(polys.size()) + " polytopes)";
  return "";
}

std::string check_corridor_holds_path(const msg::Corridor& c, const msg::ReferencePath& path, double tolerance) {
  if (c.path_id() != path.path_id())
    return "corridor is for path " + std::to_string(c.path_id()) + ", not " + std::to_string(path.path_id());
  const auto& s = path.samples();
  if (c.sample_polytope().size() != s.size())
    return std::to_string(c.sample_polytope().size()) + " sample polytopes for " + std::to_string(s.size()) +
           " samples";
  for (size_t k = 0; k < s.size(); ++k) {
    const uint32_t idx = c.sample_polytope()[k];
    if (idx >= c.polytopes().size()) return "sample_polytope[" + std::to_string(k) + "] out of range";
    const Eigen::Vector3d p = to_eigen(s[k].position());
    for (const auto& h : c.polytopes()[idx].halfspaces()) {
      const double excess = to_eigen(h.normal()).dot(p) - h.offset();
      if (!(excess <= tolerance))
        return "sample " + std::to_string(k) + " is " + num(excess) + " m outside its polytope " + std::to_string(idx);
    }
  }
  return "";
}

std::string ForceGateOptions::validate() const {
  using validate::pos;
  if (!pos(envelope)) return "envelope = " + num(envelope) + ": must be > 0";
  if (!validate::nonneg(jump_floor)) return "jump_floor = " + num(jump_floor) + ": must be >= 0";
  if (!pos(jump_sigmas)) return "jump_sigmas = " + num(jump_sigmas) + ": must be > 0";
  if (confirm_count < 1 || confirm_count > 100)
    return "confirm_count = " + std::to_string(confirm_count) + ": must be in [1, 100]";
  if (!pos(reset_after_s)) return "reset_after_s = " + num(reset_after_s) + ": must be > 0";
  return "";
}

ForceGate::ForceGate(const ForceGateOptions& options) : options_(options) {}

namespace {
// Largest per-axis jump in units of the allowed jump; <= 1 is consistent.
double jump_ratio(const Eigen::Vector3d& f0, const Eigen::Vector3d& s0, const Eigen::Vector3d& f1,
                  const Eigen::Vector3d& s1, const ForceGateOptions& o) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double allowed = std::max(o.jump_floor, o.jump_sigmas * std::hypot(s0[i], s1[i]));
    worst = std::max(worst, std::abs(f1[i] - f0[i]) / std::max(allowed, 1e-12));
  }
  return worst;
}
}  // namespace

std::string ForceGate::check(const msg::ExternalForce& m) {
  if (std::string bad = check_external_force(m, options_.envelope); !bad.empty()) {
    ++refused_;
    return bad;
  }
  const TimeNs t = m.header().stamp_ns();
  const Eigen::Vector3d f = to_eigen(m.force()), s = to_eigen(m.sigma());
  const bool fresh = !have_ || t - stamp_ > from_sec(options_.reset_after_s) || t < stamp_;
  if (!fresh && jump_ratio(force_, sigma_, f, s, options_) > 1.0) {
    // A persistent new level is a step; a lone outlier is not.
    const bool consistent = pending_ > 0 && jump_ratio(pending_force_, pending_sigma_, f, s, options_) <= 1.0;
    pending_ = consistent ? pending_ + 1 : 1;
    pending_force_ = f;
    pending_sigma_ = s;
    if (pending_ < options_.confirm_count) {
      ++refused_;
      char buf[160];
      std::snprintf(buf, sizeof(buf), "force jumped by %.2f m/s^2 beyond its uncertainty (%d of %d to confirm a step)",
                    (f - force_).cwiseAbs().maxCoeff(), pending_, options_.confirm_count);
      return buf;
    }
  }
  have_ = true;
  stamp_ = t;
  force_ = f;
  sigma_ = s;
  pending_ = 0;
  return "";
}

}  // namespace gust::msgs
