#include "gust/nmpc/nmpc_component.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "gust/core/math.hpp"
#include "gust/msgs/validate.hpp"

namespace gust::nmpc {

namespace {

bool finite(const msg::Vector3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

bool usable_status(msg::EstimateStatus s) { return s == msg::ESTIMATE_OK || s == msg::ESTIMATE_DEGRADED; }

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

msgs::ForceGateOptions gate_options(const NmpcComponentConfig& c) {
  msgs::ForceGateOptions o;
  o.envelope = c.force_envelope;
  o.reset_after_s = c.force_timeout_s;
  return o;
}

const NmpcComponentConfig& checked(const NmpcComponentConfig& c) {
  if (const std::string bad = c.validate(); !bad.empty()) throw std::invalid_argument("NmpcComponentConfig: " + bad);
  return c;
}

// Euler-angle rates [roll, pitch, yaw]' -> body angular velocity, R = Rz Ry Rx.
Eigen::Vector3d body_rates(const Eigen::Vector3d& euler, const Eigen::Vector3d& rates) {
  const double sr = std::sin(euler.x()), cr = std::cos(euler.x());
  const double sp = std::sin(euler.y()), cp = std::cos(euler.y());
  return {rates.x() - sp * rates.z(), cr * rates.y() + sr * cp * rates.z(), -sr * rates.y() + cr * cp * rates.z()};
}

}  // namespace

// A validated reference path; yaw unwrapped along the samples.
struct NmpcComponent::Path {
  uint32_t id = 0;
  bool reaches_goal = false;
  std::vector<TimeNs> t;
  std::vector<Eigen::Vector3d> p, v, a;
  std::vector<double> yaw;

  // Index i with t[i] <= time < t[i+1] (clamped to [0, n-2]); n >= 2.
  size_t segment(TimeNs time) const {
    const auto it = std::upper_bound(t.begin(), t.end(), time);
    const size_t i = it == t.begin() ? 0 : static_cast<size_t>(it - t.begin()) - 1;
    return std::min(i, t.size() - 2);
  }
  ReferenceStage at(TimeNs time) const {
    ReferenceStage r;
    if (t.size() == 1 || time <= t.front()) {
      r.position = p.front();
      r.velocity = t.size() == 1 ? Eigen::Vector3d::Zero() : v.front();
      r.acceleration = t.size() == 1 ? Eigen::Vector3d::Zero() : a.front();
      r.yaw = yaw.front();
    } else if (time >= t.back()) {  // after the end: at rest at the end
      r.position = p.back();
      r.velocity = Eigen::Vector3d::Zero();
      r.yaw = yaw.back();
    } else {
      const size_t i = segment(time);
      const double w = static_cast<double>(time - t[i]) / static_cast<double>(t[i + 1] - t[i]);
      r.position = (1.0 - w) * p[i] + w * p[i + 1];
      r.velocity = (1.0 - w) * v[i] + w * v[i + 1];
      r.acceleration = (1.0 - w) * a[i] + w * a[i + 1];
      r.yaw = (1.0 - w) * yaw[i] + w * yaw[i + 1];
    }
    return r;
  }
  size_t nearest(TimeNs time) const {
    if (t.size() == 1 || time <= t.front()) return 0;
    if (time >= t.back()) return t.size() - 1;
    const size_t i = segment(time);
    return time - t[i] <= t[i + 1] - time ? i : i + 1;
  }
};

struct NmpcComponent::CorridorData {
  uint32_t path_id = 0;
  uint32_t revision = 0;
  std::vector<StagePolytope> polytopes;
  std::vector<uint32_t> sample_polytope;
};

NmpcComponent::NmpcComponent(Bus& bus, const NmpcComponentConfig& config)
    : bus_(bus),
      config_(checked(config)),
      solver_(config_.nmpc),
      dead_band_(config_.force_dead_band, config_.force_dead_band_hysteresis),
      force_gate_(gate_options(config_)) {
  setpoint_pub_ = bus_.advertise<msg::TrajectorySetpoint>("trajectory_setpoint",
                                                          AdvertiseOptions{{}, msgs::kNmpcSetpointStrength});
  prediction_pub_ = bus_.advertise<msg::NmpcPrediction>("nmpc_prediction");
  status_pub_ = bus_.advertise<msg::NmpcStatus>("nmpc_status");
  bus_.subscribe<msg::Odometry>("odometry", [this](const msg::Odometry& m) { on_odometry(m); });
  bus_.subscribe<msg::ExternalForce>("external_force", [this](const msg::ExternalForce& m) { on_force(m); });
  bus_.subscribe<msg::ReferencePath>("reference_path", [this](const msg::ReferencePath& m) { on_path(m); });
  bus_.subscribe<msg::Corridor>("corridor", [this](const msg::Corridor& m) { on_corridor(m); });
  bus_.timer(from_hz(config_.control_rate_hz), [this] { on_cycle(); });
  bus_.timer(from_hz(config_.setpoint_rate_hz), [this] { on_setpoint_tick(); });
}

NmpcComponent::~NmpcComponent() = default;

void NmpcComponent::warn(const std::string& what) {
  if (!warn_limiter_.allow(bus_.now())) return;
  if (warn_limiter_.suppressed() > 0)
    spdlog::warn("nmpc: {} ({} more warnings suppressed)", what, warn_limiter_.suppressed());
  else
    spdlog::warn("nmpc: {}", what);
}

// ---- inputs -------------------------------------------------------------------------

void NmpcComponent::on_odometry(const msg::Odometry& m) {
  if (const std::string bad = msgs::check_odometry(m); !bad.empty()) {
    ++counters_.rejected_odometry;
    warn("rejected odometry: " + bad);
    return;
  }
  const Eigen::Quaterniond qe = msgs::to_eigen(m.orientation()).normalized();
  if (!usable_status(m.status())) {
    ++counters_.unusable_odometry;
    return;
  }
  const Eigen::Vector3d euler = quaternion_to_euler(qe);
  odometry_.segment<3>(kPos) = msgs::to_eigen(m.position());
  odometry_.segment<3>(kVel) = msgs::to_eigen(m.velocity());
  odometry_[kRoll] = euler.x();
  odometry_[kPitch] = euler.y();
  // Continuous yaw: the warm start and the yaw references follow it across +-pi.
  odometry_[kYaw] = have_yaw_ ? odometry_[kYaw] + wrap_angle(euler.z() - odometry_[kYaw]) : euler.z();
  have_yaw_ = true;
  have_odometry_ = true;
  odometry_received_ = bus_.now();
  odometry_stamp_ = m.header().stamp_ns();
}

void NmpcComponent::on_force(const msg::ExternalForce& m) {
  if (!config_.use_force_estimate) return;
  if (!m.valid() || !usable_status(m.status())) {
    ++counters_.unusable_forces;
    return;
  }
  if (std::string bad = force_gate_.check(m); !bad.empty()) {
    ++counters_.rejected_forces;
    force_refused_ = "external_force refused: " + bad;
    force_refused_at_ = bus_.now();
    warn(force_refused_);
    return;
  }
  force_refused_.clear();  // reported while estimates are being refused, not after
  // The nominal force of the statistics when there are any, else the raw estimate.
  const bool stats = m.nominal_valid();
  const Eigen::Vector3d raw = msgs::to_eigen(stats ? m.nominal_force() : m.force());
  Eigen::Vector3d f = dead_band_.apply(raw);
  for (int i = 0; i < 3; ++i) f[i] = std::clamp(f[i], -config_.force_bound, config_.force_bound);
  force_ = f;
  // What the reachable set must cover: the residual around the nominal, plus the part of
  // the nominal that the dead band and the clamp left out of the model.
  if (config_.adaptive_disturbance_bound && stats) {
    const Eigen::Vector3d w = msgs::to_eigen(m.residual_bound()) + (raw - f).cwiseAbs();
    force_bound_ = w.cwiseMax(config_.disturbance_bound_min).cwiseMin(config_.disturbance_bound_max);
  } else {
    force_bound_ = Eigen::Vector3d::Constant(config_.nmpc.frs.disturbance_bound);
  }
  if (config_.nominal_within_bound && stats) {
    // The band force_ +- force_bound_ holds the latest estimate (config comment).
    const Eigen::Vector3d est = msgs::to_eigen(m.force());
    for (int i = 0; i < 3; ++i) {
      const double off = est[i] - force_[i], band = config_.model_force_band * force_bound_[i];
      if (std::abs(off) > band)
        force_[i] = std::clamp(force_[i] + off - std::copysign(band, off), -config_.force_bound,
                               config_.force_bound);
    }
  }
  have_force_ = true;
  force_received_ = bus_.now();
}

void NmpcComponent::on_path(const msg::ReferencePath& m) {
  const auto& s = m.samples();
  const char* problem = nullptr;
  if (s.empty()) problem = "no samples";
  for (size_t i = 0; !problem && i < s.size(); ++i) {
    if (!finite(s[i].position()) || !finite(s[i].velocity()) || !finite(s[i].acceleration()) ||
        !std::isfinite(s[i].yaw()))
      problem = "non-finite sample";
    else if (i > 0 && s[i].t_ns() <= s[i - 1].t_ns())
      problem = "sample times not strictly increasing";
  }
  if (problem) {
    ++counters_.rejected_paths;
    warn("rejected reference_path " + std::to_string(m.path_id()) + ": " + problem + " (keeping the previous one)");
    return;
  }
  auto path = std::make_unique<Path>();
  path->id = m.path_id();
  path->reaches_goal = m.reaches_goal();
  path->t.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    path->t.push_back(s[i].t_ns());
    path->p.push_back(msgs::to_eigen(s[i].position()));
    path->v.push_back(msgs::to_eigen(s[i].velocity()));
    path->a.push_back(msgs::to_eigen(s[i].acceleration()));
    path->yaw.push_back(i == 0 ? s[i].yaw() : path->yaw.back() + wrap_angle(s[i].yaw() - path->yaw.back()));
  }
  path_ = std::move(path);
  path_received_ = bus_.now();
  holding_ = false;
  // The previous path's corridor stays as the fallback until this path has its own; the
  // same path received again (a re-delivery) keeps its corridor if it still holds it.
  std::unique_ptr<CorridorData> same;
  if (corridor_ && corridor_->path_id == path_->id)
    same = std::move(corridor_);
  else if (corridor_)
    fallback_ = std::move(corridor_);
  corridor_failed_.clear();
  if (same)
    adopt(std::move(same));
  else if (pending_corridor_ && pending_corridor_->path_id == path_->id)
    adopt(std::move(pending_corridor_));
  pending_corridor_.reset();
}

std::string NmpcComponent::holds_path(const CorridorData& c) const {
  if (c.sample_polytope.size() != path_->t.size())
    return std::to_string(c.sample_polytope.size()) + " sample polytopes for " + std::to_string(path_->t.size()) +
           " samples";
  for (size_t i = 0; i < path_->p.size(); ++i) {
    const StagePolytope& poly = c.polytopes[c.sample_polytope[i]];
    for (int j = 0; j < poly.count; ++j)
      if (poly.halfspaces[j].normal.dot(path_->p[i]) > poly.halfspaces[j].offset + kHoldTolerance)
        return "sample " + std::to_string(i) + " outside its polytope " + std::to_string(c.sample_polytope[i]);
  }
  return "";
}

void NmpcComponent::adopt(std::unique_ptr<CorridorData> c) {
  if (const std::string bad = holds_path(*c); !bad.empty()) {
    ++counters_.rejected_corridors;
    corridor_failed_ = "corridor for path " + std::to_string(c->path_id) + " does not hold it: " + bad;
    warn("rejected " + corridor_failed_);
    if (corridor_) fallback_ = std::move(corridor_);
    return;
  }
  if (corridor_) fallback_ = std::move(corridor_);
  corridor_ = std::move(c);
  corridor_failed_.clear();
}

void NmpcComponent::on_corridor(const msg::Corridor& m) {
  // Only the current path's corridor is adopted; one for an earlier path is stale or
  // stray, one for a later path waits for that path.
  const bool current = path_ && m.path_id() == path_->id;
  if (path_ && m.path_id() < path_->id) {
    ++counters_.rejected_corridors;
    warn("ignored corridor for path " + std::to_string(m.path_id()) + ": the current path is " +
         std::to_string(path_->id));
    return;
  }
  const std::string problem = msgs::check_corridor(m, kMaxHalfspaces);
  if (!problem.empty()) {
    ++counters_.rejected_corridors;
    warn("rejected corridor for path " + std::to_string(m.path_id()) + ": " + problem);
    if (current) {
      // The current path has no valid corridor any more (an empty one is a failed build,
      // e.g. a new map blocks it): brake inside the last valid polytopes.
      corridor_failed_ = "corridor for path " + std::to_string(m.path_id()) + " unusable: " + problem;
      if (corridor_) fallback_ = std::move(corridor_);
    }
    return;
  }
  auto c = std::make_unique<CorridorData>();
  c->path_id = m.path_id();
  c->revision = m.revision();
  c->polytopes.resize(m.polytopes().size());
  for (size_t i = 0; i < m.polytopes().size(); ++i) {
    const auto& hs = m.polytopes()[i].halfspaces();
    StagePolytope& out = c->polytopes[i];
    out.count = static_cast<int>(hs.size());
    for (size_t j = 0; j < hs.size(); ++j) {
      out.halfspaces[j].normal = msgs::to_eigen(hs[j].normal());
      out.halfspaces[j].offset = hs[j].offset();
    }
  }
  c->sample_polytope.assign(m.sample_polytope().begin(), m.sample_polytope().end());
  if (current)
    adopt(std::move(c));
  else
    pending_corridor_ = std::move(c);
}

Eigen::Vector3d NmpcComponent::nominal_force(TimeNs now) const {
  if (!have_force_ || now - force_received_ > from_sec(config_.force_timeout_s)) return Eigen::Vector3d::Zero();
  return force_;
}

Eigen::Vector3d NmpcComponent::disturbance_bound(TimeNs now) const {
  if (!config_.use_force_estimate || !config_.adaptive_disturbance_bound)
    return Eigen::Vector3d::Constant(config_.nmpc.frs.disturbance_bound);
  // No usable estimate: the force is unknown, cover the most the bound allows.
  if (!have_force_ || now - force_received_ > from_sec(config_.force_timeout_s))
    return Eigen::Vector3d::Constant(config_.disturbance_bound_max);
  // Estimates being refused (a jump beyond their uncertainty, until it persists as a step):
  // the force is in doubt just the same, whatever the last accepted bound was.
  if (!force_refused_.empty() && now - force_refused_at_ <= from_sec(config_.force_timeout_s))
    return Eigen::Vector3d::Constant(config_.disturbance_bound_max);
  return force_bound_;
}

// ---- control cycle ------------------------------------------------------------------

namespace {
bool contains(const StagePolytope& poly, const Eigen::Vector3d& p) {
  for (int j = 0; j < poly.count; ++j)
    if (poly.halfspaces[j].normal.dot(p) > poly.halfspaces[j].offset) return false;
  return true;
}
}  // namespace

int NmpcComponent::holding_polytope(const CorridorData& c, const Eigen::Vector3d& p, int preferred) {
  if (preferred >= 0 && preferred < static_cast<int>(c.polytopes.size()) && contains(c.polytopes[preferred], p))
    return preferred;
  for (size_t j = 0; j < c.polytopes.size(); ++j)
    if (contains(c.polytopes[j], p)) return static_cast<int>(j);
  return -1;
}

namespace {
// m: how far inside a polytope, tightened by the safe ellipsoid q, p lies (< 0: outside).
double tightened_depth(const StagePolytope& poly, const Eigen::Vector3d& p, const Mat3& q) {
  double depth = std::numeric_limits<double>::infinity();
  for (int i = 0; i < poly.count; ++i) {
    const Eigen::Vector3d& a = poly.halfspaces[i].normal;
    const double n = a.norm();
    depth = std::min(depth, (poly.halfspaces[i].offset - a.dot(p) - std::sqrt(std::max(0.0, a.dot(q * a)))) / n);
  }
  return depth;
}
}  // namespace

uint32_t NmpcComponent::choose_stage_polytope(const CorridorData& c, uint32_t lowest, uint32_t idx,
                                              const Eigen::Vector3d& p_ref, const Eigen::Vector3d& p_hat,
                                              const Mat3& q) {
  uint32_t j = idx;
  if (!contains(c.polytopes[idx], p_hat)) {
    // A vehicle lagging its reference: the stage's predicted position (the last solution)
    // is outside the polytope of its reference sample; the stage takes the latest earlier
    // polytope that holds it (never one before the previous stage's). Constraining it into
    // a polytope ahead would yank it across the corridor's faces instead of along the path.
    for (uint32_t i = idx; i-- > lowest;)
      if (contains(c.polytopes[i], p_hat)) {
        j = i;
        break;
      }
  } else if (idx + 1 < c.polytopes.size() && contains(c.polytopes[idx + 1], p_hat)) {
    // The reference has left the tightened interior of its sample's polytope (the samples
    // stay on a polytope while they are inside it, the safe ellipsoid's margin is not in
    // that rule): held there, the stage would stop at the face and the vehicle trail the
    // reference (issue 22: 0.5 m behind it after each switch on the ellipse). The next
    // polytope, when it holds the prediction and the reference deeper, takes the stage.
    const double here = tightened_depth(c.polytopes[idx], p_ref, q);
    if (here < 0.0 && tightened_depth(c.polytopes[idx + 1], p_ref, q) > here + kStageSwitchMargin) j = idx + 1;
  }
  return std::max(j, lowest);
}

void NmpcComponent::build_reference(TimeNs t0, const Eigen::Vector3d& p_meas, const Eigen::Vector3d& v_meas) {
  const TimeNs ts = from_sec(config_.nmpc.model.ts);
  const TimeNs now = bus_.now();
  // Constraints, in order of preference: the current path's corridor; the last valid
  // polytopes that hold the vehicle (an earlier corridor); none (only at rest, or braking
  // when nothing valid holds the vehicle any more).
  const CorridorData* corridor = path_ && corridor_ && corridor_->path_id == path_->id ? corridor_.get() : nullptr;
  const CorridorData* fallback = nullptr;
  int fallback_start = -1;
  if (!corridor && fallback_) {
    fallback_start = holding_polytope(*fallback_, p_meas, fallback_polytope_);
    if (fallback_start >= 0) fallback = fallback_.get();
  }
  source_ = corridor ? msg::CONSTRAINT_CORRIDOR : fallback ? msg::CONSTRAINT_PREVIOUS_CORRIDOR : msg::CONSTRAINT_NONE;
  if (fallback) ++counters_.corridor_fallbacks;

  // Brake to a hold when the path has no valid corridor and waiting is not safe.
  std::string brake_reason;
  if (path_ && !corridor) {
    if (!corridor_failed_.empty())
      brake_reason = corridor_failed_;
    else if (!fallback)
      brake_reason = "no corridor for path " + std::to_string(path_->id) + " yet and no earlier polytope holds the vehicle";
    else if (now - path_received_ > from_sec(config_.corridor_wait_s))
      brake_reason = fmt("no corridor for path %.0f within %.2f s", path_->id, config_.corridor_wait_s);
  }
  if (!brake_reason.empty() && !braking_) {
    braking_ = true;
    ++counters_.brake_events;
    // Hold where a 2 m/s^2 stop ends, when the holding polytope allows it.
    const double speed = v_meas.norm();
    brake_position_ = p_meas + v_meas * (speed / (2.0 * kStopDeceleration));
    if (fallback && !contains(fallback->polytopes[fallback_start], brake_position_)) brake_position_ = p_meas;
    if (!fallback) brake_position_ = p_meas;
    brake_yaw_ = wrap_angle(odometry_[kYaw]);
    spdlog::warn("nmpc: braking to a hold at ({:.2f}, {:.2f}, {:.2f}): {}", brake_position_.x(), brake_position_.y(),
                 brake_position_.z(), brake_reason);
  } else if (brake_reason.empty() && braking_) {
    braking_ = false;
    spdlog::info("nmpc: corridor for path {} adopted, tracking again", path_ ? path_->id : 0);
  }
  brake_reason_ = brake_reason;

  int fallback_idx = fallback_start;
  for (int k = 0; k <= kN; ++k) {
    const TimeNs tk = t0 + k * ts;
    stage_polytope_[k] = 0;
    problem_.corridor[k].count = 0;
    if (!path_ || braking_) {
      problem_.reference[k].position = braking_ ? brake_position_ : hold_position_;
      problem_.reference[k].velocity.setZero();
      problem_.reference[k].acceleration.setZero();
      problem_.reference[k].yaw = braking_ ? brake_yaw_ : hold_yaw_;
    } else {
      problem_.reference[k] = path_->at(tk);
    }
    Eigen::Vector3d p_hat;
    const bool have_hat = prediction_position(tk, &p_hat);
    if (corridor && !braking_) {
      Mat3 q_hat = Mat3::Zero();
      prediction_ellipsoid(tk, &q_hat);
      const Eigen::Vector3d& p_ref = problem_.reference[k].position;
      stage_polytope_[k] = choose_stage_polytope(*corridor, k > 0 ? stage_polytope_[k - 1] : 0,
                                                 corridor->sample_polytope[path_->nearest(tk)], p_ref,
                                                 have_hat ? p_hat : p_ref, q_hat);
      problem_.corridor[k] = corridor->polytopes[stage_polytope_[k]];
    } else if (fallback) {
      // The earlier polytopes: each stage in one that holds its predicted position,
      // starting from the one holding the vehicle (consecutive polytopes overlap).
      if (k > 0 && have_hat) {
        const int j = holding_polytope(*fallback, p_hat, fallback_idx);
        if (j >= 0) fallback_idx = j;
      }
      stage_polytope_[k] = static_cast<uint32_t>(fallback_idx);
      problem_.corridor[k] = fallback->polytopes[static_cast<size_t>(fallback_idx)];
    }
  }
  fallback_polytope_ = fallback_start;
  problem_.path_end_in_horizon = !path_ || braking_ || (path_->reaches_goal && path_->t.back() <= t0 + kN * ts);
}

bool NmpcComponent::prediction_position(TimeNs t, Eigen::Vector3d* p) const {
  if (!have_prediction_) return false;
  const double tau = std::clamp(to_sec(t - prediction_t0_) / config_.nmpc.model.ts, 0.0, static_cast<double>(kN));
  const int k = std::min(static_cast<int>(tau), kN - 1);
  const double w = tau - k;
  *p = (1.0 - w) * prediction_.x[k].segment<3>(kPos) + w * prediction_.x[k + 1].segment<3>(kPos);
  return true;
}

void NmpcComponent::prediction_ellipsoid(TimeNs t, Mat3* q) const {
  if (!have_prediction_) return;
  const double tau = std::clamp(to_sec(t - prediction_t0_) / config_.nmpc.model.ts, 0.0, static_cast<double>(kN));
  *q = prediction_.safe_ellipsoid[static_cast<size_t>(std::lround(tau))];
}

void NmpcComponent::on_cycle() {
  const TimeNs now = bus_.now();
  const TimeNs period = from_hz(config_.control_rate_hz);
  const TimeNs timeout = from_sec(config_.odometry_timeout_s);
  if (!have_odometry_ || now - odometry_received_ > timeout) {
    ++counters_.skipped_cycles;
    if (have_odometry_) warn("no fresh odometry: not solving");
    if (have_prediction_ && !blind_stop_) begin_blind_stop(now);
    publish_status(now, msg::NMPC_FAILED, "no fresh odometry", false, 0.0);
    return;
  }
  if (blind_stop_) {
    blind_stop_ = false;
    spdlog::info("nmpc: odometry back, solving again");
  }
  const TimeNs t0 = std::clamp(odometry_stamp_, now - timeout, now);
  const Eigen::Vector3d p_meas = odometry_.segment<3>(kPos);

  // Odometry against where the last prediction said the vehicle would be now.
  double odometry_deviation = 0.0;
  Eigen::Vector3d p_pred;
  if (prediction_position(t0, &p_pred)) odometry_deviation = (p_meas - p_pred).norm();

  // A gap of more than one cycle: the one-stage shift of the warm start no longer fits.
  if (solved_before_ && now - last_solve_ > period + period / 2) solver_.reset();
  const bool fresh_warm_start = solved_before_ && now - last_solve_ <= period + period / 2;

  if (!path_ && !holding_) {
    holding_ = true;
    hold_position_ = p_meas;
    hold_yaw_ = wrap_angle(odometry_[kYaw]);
    spdlog::info("nmpc: no reference path, holding at ({:.2f}, {:.2f}, {:.2f})", hold_position_.x(),
                 hold_position_.y(), hold_position_.z());
  }
  problem_.x0 = odometry_;
  if (fresh_warm_start && have_prediction_ && !config_.use_measured_attitude) {
    // The commanded roll / pitch at t0: constant rates over a stage.
    const double tau = std::clamp(to_sec(t0 - prediction_t0_), 0.0, kN * config_.nmpc.model.ts);
    const int k = std::min(static_cast<int>(tau / config_.nmpc.model.ts), kN - 1);
    const double s = tau - k * config_.nmpc.model.ts;
    problem_.x0[kRoll] = prediction_.x[k][kRoll] + prediction_.u[k][0] * s;
    problem_.x0[kPitch] = prediction_.x[k][kPitch] + prediction_.u[k][1] * s;
  }
  problem_.last_input = fresh_warm_start && have_prediction_ ? prediction_.u[0] : Input::Zero();
  problem_.nominal_force = nominal_force(now);
  problem_.disturbance_bound = disturbance_bound(now);
  build_reference(t0, p_meas, odometry_.segment<3>(kVel));

  summary_ = solver_.solve_rti(problem_, &prediction_);
  if (qp_observer_) qp_observer_(solver_.last_qp(), solver_.last_qp_solution(), summary_);
  last_solve_ = now;
  solved_before_ = true;
  ++counters_.solves;
  if (summary_.reduced_tube_stages > 0) ++counters_.reduced_tube_cycles;
  const bool failed = summary_.termination != NmpcTermination::kRtiStep;
  if (summary_.termination != NmpcTermination::kInvalidInput) {
    // A failed QP leaves the shifted previous solution: still the best plan there is.
    have_prediction_ = true;
    prediction_t0_ = t0;
    prediction_force_ = problem_.nominal_force;
  }
  if (failed) {
    ++counters_.failed_solves;
    ++consecutive_failures_;
    warn(std::string("solve failed: ") + summary_.message);
  } else {
    consecutive_failures_ = 0;
  }

  msg::NmpcHealth health = path_ ? msg::NMPC_OK : msg::NMPC_IDLE;
  std::string reason = path_ ? "tracking path " + std::to_string(path_->id) : "no reference path: holding position";
  if (failed) {
    health = msg::NMPC_FAILED;
    reason = std::string(to_string(summary_.termination)) + ": " + summary_.message;
  } else if (!summary_.usable) {
    health = msg::NMPC_DEGRADED;
    reason = fmt("corridor violation %.3f m > %.3f m", summary_.max_violation, config_.nmpc.usable_violation);
  } else if (braking_) {
    health = msg::NMPC_DEGRADED;
    reason = "braking to a hold: " + brake_reason_;
  } else if (path_ && source_ != msg::CONSTRAINT_CORRIDOR) {
    health = msg::NMPC_DEGRADED;
    reason = "waiting for the corridor of path " + std::to_string(path_->id) + ": inside the previous polytopes";
  } else if (!force_refused_.empty() && now - force_refused_at_ <= from_sec(config_.force_timeout_s)) {
    health = msg::NMPC_DEGRADED;
    reason = force_refused_;
  } else if (summary_.total_ms > config_.cycle_budget_ms) {
    health = msg::NMPC_DEGRADED;
    reason = fmt("cycle took %.1f ms > %.1f ms budget", summary_.total_ms, config_.cycle_budget_ms);
  }

  bool replan = false;
  if (path_) {
    double worst = 0.0, worst_excess = -1.0, worst_tube = 0.0;
    int worst_k = 0;
    if (have_prediction_)
      for (int k = 0; k <= kN; ++k) {
        const double d = (prediction_.x[k].segment<3>(kPos) - problem_.reference[k].position).norm();
        double tube = 0.0;
        if (config_.replan_distance_covers_tube && d > config_.replan_reference_distance) {
          const Eigen::SelfAdjointEigenSolver<Mat3> eig(prediction_.safe_ellipsoid[k], Eigen::EigenvaluesOnly);
          if (eig.info() == Eigen::Success)
            tube = std::max(0.0, std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff())) -
                                     config_.nmpc.frs.body_radius);
        }
        const double excess = d - config_.replan_reference_distance - tube;
        if (excess > worst_excess) worst_excess = excess, worst = d, worst_k = k, worst_tube = tube;
      }
    if (consecutive_failures_ > config_.max_consecutive_failures) {
      replan = true;
      reason = std::to_string(consecutive_failures_) + " consecutive solver failures (" + reason + ")";
    } else if (odometry_deviation > config_.replan_odometry_distance) {
      replan = true;
      reason = fmt("odometry %.2f m from the prediction (> %.2f m)", odometry_deviation,
                   config_.replan_odometry_distance);
    } else if (worst_excess > 0.0) {
      replan = true;
      reason = fmt("prediction %.2f m from the reference at stage %.0f", worst, worst_k) +
               (worst_tube > 0.0 ? fmt(" (> %.2f m", config_.replan_reference_distance) +
                                       fmt(" + %.2f m its reachable set explains)", worst_tube)
                                 : fmt(" (> %.2f m)", config_.replan_reference_distance));
    }
  }
  if (replan) ++counters_.replan_requests;
  const double tracking_error = (problem_.reference[0].position - p_meas).norm();
  if (summary_.termination != NmpcTermination::kInvalidInput) publish_prediction(t0);
  publish_status(t0, health, reason, replan, tracking_error);
}

void NmpcComponent::publish_prediction(TimeNs t0) {
  const TimeNs ts = from_sec(config_.nmpc.model.ts);
  msg::NmpcPrediction m;
  m.header(msgs::make_header(t0, prediction_seq_++, "world"));
  m.path_id(path_ ? path_->id : 0);
  m.corridor_revision(corridor_ && path_ && corridor_->path_id == path_->id ? corridor_->revision : 0);
  m.dt(config_.nmpc.model.ts);
  m.stages().resize(kN + 1);
  for (int k = 0; k <= kN; ++k) {
    msg::NmpcStage& s = m.stages()[static_cast<size_t>(k)];
    const State& x = prediction_.x[k];
    const Input& u = prediction_.u[std::min(k, kN - 1)];
    s.t_ns(t0 + k * ts);
    s.position(msgs::to_msg(Eigen::Vector3d(x.segment<3>(kPos))));
    s.velocity(msgs::to_msg(Eigen::Vector3d(x.segment<3>(kVel))));
    s.euler(msgs::to_msg(Eigen::Vector3d(x[kRoll], x[kPitch], x[kYaw])));
    s.euler_rate_cmd(msgs::to_msg(Eigen::Vector3d(u.head<3>())));
    s.thrust_cmd(u[kThrust]);
    const Mat3& q = prediction_.safe_ellipsoid[k];
    s.safe_ellipsoid({q(0, 0), q(0, 1), q(0, 2), q(1, 1), q(1, 2), q(2, 2)});
    s.polytope(stage_polytope_[k]);
  }
  prediction_pub_.publish(m);
}

void NmpcComponent::publish_status(TimeNs t0, msg::NmpcHealth health, const std::string& reason, bool replan,
                                   double tracking_error) {
  msg::NmpcStatus m;
  m.header(msgs::make_header(t0, status_seq_++, "world"));
  m.health(health);
  m.path_id(path_ ? path_->id : 0);
  m.solve_ms(summary_.rti_ms);
  m.cycle_ms(summary_.total_ms);
  m.qp_iterations(static_cast<uint32_t>(summary_.qp_iterations));
  m.sqp_iterations(static_cast<uint32_t>(summary_.sqp_iterations));
  m.kkt_residual(summary_.kkt_residual);
  m.max_violation(summary_.max_violation);
  m.tracking_error(tracking_error);
  m.consecutive_failures(static_cast<uint32_t>(consecutive_failures_));
  m.replan_request(replan);
  m.reason(reason);
  m.constraint_source(source_);
  m.braking(braking_);
  m.disturbance_bound(msgs::to_msg(Eigen::Vector3d(problem_.disturbance_bound.cwiseMax(0.0))));
  m.corridor_fallbacks(static_cast<uint32_t>(counters_.corridor_fallbacks));
  m.brake_events(static_cast<uint32_t>(counters_.brake_events));
  m.rejected_corridors(static_cast<uint32_t>(counters_.rejected_corridors));
  m.refused_forces(static_cast<uint32_t>(counters_.rejected_forces));
  m.min_tube_share(summary_.min_tube_share);
  m.reduced_tube_cycles(static_cast<uint32_t>(counters_.reduced_tube_cycles));
  status_pub_.publish(m);
}

// ---- setpoints ----------------------------------------------------------------------

State NmpcComponent::sample_prediction(double tau, Input* u) const {
  const double ts = config_.nmpc.model.ts;
  tau = std::clamp(tau, 0.0, kN * ts);
  const int k = std::min(static_cast<int>(tau / ts), kN - 1);
  const double s = tau - k * ts, w = s / ts;
  const State& x0 = prediction_.x[k];
  const State& x1 = prediction_.x[k + 1];
  *u = prediction_.u[k];
  // Cubic Hermite on p with the stages' velocities as end slopes; v its derivative.
  const double w2 = w * w, w3 = w2 * w;
  const Eigen::Vector3d p0 = x0.segment<3>(kPos), p1 = x1.segment<3>(kPos);
  const Eigen::Vector3d v0 = x0.segment<3>(kVel), v1 = x1.segment<3>(kVel);
  State x = x0;
  x.segment<3>(kPos) =
      (2 * w3 - 3 * w2 + 1) * p0 + (w3 - 2 * w2 + w) * ts * v0 + (-2 * w3 + 3 * w2) * p1 + (w3 - w2) * ts * v1;
  x.segment<3>(kVel) =
      ((6 * w2 - 6 * w) * p0 + (3 * w2 - 4 * w + 1) * ts * v0 + (-6 * w2 + 6 * w) * p1 + (3 * w2 - 2 * w) * ts * v1) /
      ts;
  x.segment<3>(kRoll) = x0.segment<3>(kRoll) + u->head<3>() * s;  // constant rates over the stage
  return x;
}

void NmpcComponent::begin_blind_stop(TimeNs now) {
  blind_stop_ = true;
  blind_t0_ = now;
  blind_tau0_ = std::clamp(to_sec(now - prediction_t0_), 0.0, kN * config_.nmpc.model.ts);
  Input u;
  const State x = sample_prediction(blind_tau0_, &u);
  const double speed = x.segment<3>(kVel).norm();
  blind_duration_ = std::max(speed / kStopDeceleration, 1e-3);
  spdlog::warn("nmpc: odometry lost: stopping along the last prediction from {:.2f} m/s at ({:.2f}, {:.2f}, {:.2f})",
               speed, x[kPos], x[kPos + 1], x[kPos + 2]);
}

// The blind stop's time along the prediction, t s after it began: tau0 + t - t^2 / (2 T)
// up to T (the speed scaled by 1 - t / T), then still.
double NmpcComponent::blind_stop_tau(double t) const {
  const double s = std::clamp(t, 0.0, blind_duration_);
  return blind_tau0_ + s - s * s / (2.0 * blind_duration_);
}

void NmpcComponent::on_setpoint_tick() {
  if (!have_prediction_) return;
  const TimeNs now = bus_.now();
  const double horizon = kN * config_.nmpc.model.ts;
  const double tau = std::max(0.0, to_sec(now - prediction_t0_));
  msg::TrajectorySetpoint sp;
  sp.header(msgs::make_header(now, setpoint_seq_++, "world"));
  sp.source_id(msgs::kNmpcSetpointSource);
  if (blind_stop_) {
    // Odometry lost: along the last prediction's path, slowing down to a stop.
    const double t = to_sec(now - blind_t0_), dt = 0.01;
    auto velocity_at = [&](double ti) {
      Input u;
      const double scale = std::max(0.0, 1.0 - ti / blind_duration_);
      return Eigen::Vector3d(sample_prediction(blind_stop_tau(ti), &u).segment<3>(kVel) * scale);
    };
    Input u;
    const State x = sample_prediction(blind_stop_tau(t), &u);
    const Eigen::Vector3d v = velocity_at(t);
    const Eigen::Vector3d a = t >= blind_duration_ ? Eigen::Vector3d::Zero() : Eigen::Vector3d((velocity_at(t + dt) - v) / dt);
    sp.position(msgs::to_msg(Eigen::Vector3d(x.segment<3>(kPos))));
    sp.velocity(msgs::to_msg(v));
    sp.acceleration(msgs::to_msg(Eigen::Vector3d(a - prediction_force_)));
    sp.yaw(wrap_angle(x[kYaw]));
    sp.yaw_rate(0.0);
    sp.attitude_valid(false);
  } else if (tau >= horizon) {
    // Past the prediction (odometry lost): rest at its last stage against the known force.
    const State& x = prediction_.x[kN];
    sp.position(msgs::to_msg(Eigen::Vector3d(x.segment<3>(kPos))));
    sp.velocity(msgs::to_msg(Eigen::Vector3d::Zero()));
    sp.acceleration(msgs::to_msg(Eigen::Vector3d(-prediction_force_)));
    sp.yaw(wrap_angle(x[kYaw]));
    sp.yaw_rate(0.0);
    sp.attitude_valid(false);
  } else {
    Input u;
    const State x = sample_prediction(tau, &u);
    // Attitude, thrust and a_cmd `setpoint_lead_s` ahead: the tracking controller reaches
    // a commanded attitude only after its attitude response time.
    Input u_lead;
    const State x_lead = sample_prediction(std::min(tau + config_.setpoint_lead_s, horizon), &u_lead);
    // a_cmd = T r3 - kd (I - r3 r3^T) v - g e3: the model's dv/dt without the external force.
    const Eigen::Vector3d a_cmd =
        dynamics(config_.nmpc.model, x_lead, u_lead, Eigen::Vector3d::Zero()).segment<3>(kVel);
    const Eigen::Vector3d euler = x_lead.segment<3>(kRoll);
    sp.position(msgs::to_msg(Eigen::Vector3d(x.segment<3>(kPos))));
    sp.velocity(msgs::to_msg(Eigen::Vector3d(x.segment<3>(kVel))));
    sp.acceleration(msgs::to_msg(a_cmd));
    sp.yaw(wrap_angle(x[kYaw]));
    sp.yaw_rate(u[2]);
    sp.attitude(msgs::to_msg(euler_to_quaternion(euler)));
    sp.body_rates(msgs::to_msg(body_rates(euler, u_lead.head<3>())));
    sp.thrust(u_lead[kThrust]);
    sp.attitude_valid(true);
  }
  setpoint_pub_.publish(sp);
  ++counters_.setpoints;
}

}  // namespace gust::nmpc
