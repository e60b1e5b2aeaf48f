#include "gust/frontend/frontend_component.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <span>
#include <sstream>
#include <stdexcept>

#include "gust/core/math.hpp"
#include "gust/frontend/clearance.hpp"
#include "gust/frontend/occupancy_checker.hpp"
#include "gust/core/validate.hpp"

namespace gust::frontend {

namespace {
using validate::num;


msg::PlannerState to_msg(PlannerState s) {
  switch (s) {
    case PlannerState::kWaitGoal: return msg::PLANNER_WAIT_GOAL;
    case PlannerState::kPlan: return msg::PLANNER_PLAN;
    case PlannerState::kExecute: return msg::PLANNER_EXECUTE;
    case PlannerState::kReplan: return msg::PLANNER_REPLAN;
    case PlannerState::kHold: return msg::PLANNER_HOLD;
    case PlannerState::kDone: return msg::PLANNER_DONE;
  }
  return msg::PLANNER_HOLD;
}

bool finite(const msg::Vector3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

bool usable_status(msg::EstimateStatus s) {
  return s == msg::ESTIMATE_OK || s == msg::ESTIMATE_DEGRADED;
}

// Position on a uniformly sampled path at `t` (ns), linear between samples, held beyond
// the ends.
Eigen::Vector3d position_at(const SampledPath& path, TimeNs t) {
  const auto& pts = path.points;
  if (pts.size() == 1 || t <= pts.front().stamp) return pts.front().p;
  if (t >= pts.back().stamp) return pts.back().p;
  const double s = to_sec(t - pts.front().stamp) / path.dt;
  const size_t k = std::min(static_cast<size_t>(s), pts.size() - 2);
  const double w = std::clamp(s - static_cast<double>(k), 0.0, 1.0);
  return (1.0 - w) * pts[k].p + w * pts[k + 1].p;
}

double yaw_at(const SampledPath& path, TimeNs t) {
  const auto& pts = path.points;
  size_t k = 0;
  while (k + 1 < pts.size() && pts[k + 1].stamp <= t) ++k;
  return pts[k].yaw;
}

}  // namespace

// ---- config -------------------------------------------------------------------------

std::string FrontendComponentConfig::validate() const {
  if (std::string bad = frontend.validate(); !bad.empty()) return bad;
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(tick_rate_hz, 1.0, 200.0)) return "tick_rate_hz = " + num(tick_rate_hz) + ": must be in [1, 200] Hz";
  if (!in(odometry_timeout_s, 0.01, 10.0))
    return "odometry_timeout_s = " + num(odometry_timeout_s) + ": must be in [0.01, 10] s";
  if (!(in(hold_deceleration, 0.0, 30.0) && hold_deceleration > 0.0))
    return "hold_deceleration = " + num(hold_deceleration) + ": must be in (0, 30] m/s^2";
  if (!in(hold_duration_s, 0.1, 60.0))
    return "hold_duration_s = " + num(hold_duration_s) + ": must be in [0.1, 60] s";
  if (!(in(force_envelope, 0.0, 100.0) && force_envelope > 0.0))
    return "force_envelope = " + num(force_envelope) + ": must be in (0, 100] m/s^2";
  if (!in(corridor_inflation_radius, 0.0, 5.0))
    return "corridor_inflation_radius = " + num(corridor_inflation_radius) + ": must be in [0, 5] m";
  if (std::string bad = geofence.validate(); !bad.empty()) return bad;
  if (tube_stage < 0 || tube_stage > 100) return "tube_stage = " + std::to_string(tube_stage) + ": must be in [0, 100]";
  if (!in(tube_max_radius, 0.0, 5.0))
    return "tube_max_radius = " + num(tube_max_radius) + ": must be in [0, 5] m";
  return "";
}

FrontendComponentConfig FrontendComponentConfig::load(const ConfigNode& root) {
  FrontendComponentConfig c;
  c.frontend = FrontendConfig::load(root);
  c.tick_rate_hz = root.get<double>("tick_rate_hz", c.tick_rate_hz, in_range(1.0, 200.0));
  c.require_map = root.get<bool>("require_map", c.require_map);
  c.odometry_timeout_s = root.get<double>("odometry_timeout_s", c.odometry_timeout_s, in_range(0.01, 10.0));
  c.hold_deceleration = root.get<double>("hold_deceleration", c.hold_deceleration,
                                         [](const double& v) -> std::string {
                                           return v > 0.0 && v <= 30.0 ? "" : "a value in (0, 30]";
                                         });
  c.hold_duration_s = root.get<double>("hold_duration_s", c.hold_duration_s, in_range(0.1, 60.0));
  c.map_policy = mapping::OccupancyPolicy::load(root.child("map_policy"), c.map_policy);
  c.use_force_estimate = root.get<bool>("use_force_estimate", c.use_force_estimate);
  c.force_envelope = root.get<double>("force_envelope", c.force_envelope,
                                      [](const double& v) -> std::string {
                                        return v > 0.0 && v <= 100.0 ? "" : "a value in (0, 100] m/s^2";
                                      });
  c.corridor_inflation_radius =
      root.get<double>("corridor_inflation_radius", c.corridor_inflation_radius, in_range(0.0, 5.0));
  c.geofence = Geofence::load(root.child("geofence"));
  c.tube_stage = root.get<int>("tube_stage", c.tube_stage, in_range(0, 100));
  c.tube_max_radius = root.get<double>("tube_max_radius", c.tube_max_radius, in_range(0.0, 5.0));
  return c;
}

FrontendComponentConfig FrontendComponentConfig::load_file(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  FrontendComponentConfig c = load(root);
  root.finish();
  return c;
}

// ---- component ----------------------------------------------------------------------

namespace {
const FrontendComponentConfig& checked(const FrontendComponentConfig& c) {
  if (const std::string bad = c.validate(); !bad.empty())
    throw std::invalid_argument("FrontendComponentConfig: " + bad);
  return c;
}
msgs::ForceGateOptions gate_options(const FrontendComponentConfig& c) {
  msgs::ForceGateOptions o;
  o.envelope = c.force_envelope;
  return o;
}
FrontendComponentConfig wrap(const FrontendConfig& c) {
  FrontendComponentConfig out;
  out.frontend = c;
  return out;
}
}  // namespace

FrontendComponent::FrontendComponent(Bus& bus, const FrontendConfig& config)
    : FrontendComponent(bus, wrap(config)) {}

FrontendComponent::FrontendComponent(Bus& bus, const FrontendComponentConfig& config)
    : bus_(bus),
      config_(checked(config)),
      astar_(config_.frontend.search),
      fsm_(config_.frontend.replan),
      force_gate_(gate_options(config_)) {
  path_pub_ = bus_.advertise<msg::ReferencePath>("reference_path");
  status_pub_ = bus_.advertise<msg::PlannerStatus>("planner_status");
  bus_.subscribe<msg::Goal>("goal", [this](const msg::Goal& m) { on_goal(m); });
  bus_.subscribe<msg::Odometry>("odometry", [this](const msg::Odometry& m) { on_odometry(m); });
  bus_.subscribe<msg::ExternalForce>("external_force", [this](const msg::ExternalForce& m) { on_force(m); });
  bus_.subscribe<msg::OccupancyMap>("occupancy_map", [this](const msg::OccupancyMap& m) { on_map(m); });
  bus_.subscribe<msg::NmpcStatus>("nmpc_status", [this](const msg::NmpcStatus& m) { on_nmpc_status(m); });
  bus_.subscribe<msg::NmpcPrediction>("nmpc_prediction",
                                      [this](const msg::NmpcPrediction& m) { on_prediction(m); });
  bus_.timer(from_hz(config_.tick_rate_hz), [this] { on_tick(); });
  // The initial state, so a late joiner sees WAIT_GOAL rather than nothing.
  publish_status(Transition{bus_.now(), PlannerState::kWaitGoal, PlannerState::kWaitGoal,
                            TransitionReason::kNewGoal, "started, waiting for a goal"},
                 /*initial=*/true);
}

void FrontendComponent::warn(const std::string& what) {
  if (!warn_limiter_.allow(bus_.now())) return;
  if (warn_limiter_.suppressed() > 0)
    spdlog::warn("frontend: {} ({} more warnings suppressed)", what, warn_limiter_.suppressed());
  else
    spdlog::warn("frontend: {}", what);
}

void FrontendComponent::on_goal(const msg::Goal& m) {
  if (const std::string bad = msgs::check_goal(m); !bad.empty()) {
    ++counters_.rejected_goals;
    warn("rejected goal " + std::to_string(m.id()) + ": " + bad);
    return;
  }
  const Eigen::Vector3d p(m.x(), m.y(), m.z());
  if (!config_.geofence.contains(p)) {
    ++counters_.refused_goals;
    pending_goal_.reset();  // an earlier goal of this tick is superseded too
    std::ostringstream why;
    why.precision(4);
    why << "(" << p.x() << ", " << p.y() << ", " << p.z() << ") is outside the geofence "
        << config_.geofence.describe();
    const StepOutput out = fsm_.refuse_goal(bus_.now(), m.id(), why.str());
    if (out.transition) {
      if (out.transition->to == PlannerState::kHold) {
        VehicleState from;
        Eigen::Vector3d end;
        publish_hold(bus_.now(), predict(bus_.now(), &from, &end) ? from : odometry_);
      }
      publish_status(*out.transition);
    }
    return;
  }
  pending_goal_ = GoalInput{m.id(), p, m.tolerance()};
}

void FrontendComponent::on_odometry(const msg::Odometry& m) {
  const auto& q = m.orientation();
  if (const std::string bad = msgs::check_odometry(m); !bad.empty()) {
    ++counters_.rejected_odometry;
    warn("rejected odometry: " + bad);
    return;
  }
  if (!usable_status(m.status())) {
    ++counters_.unusable_odometry;
    return;
  }
  odometry_.p = msgs::to_eigen(m.position());
  odometry_.v = msgs::to_eigen(m.velocity());
  odometry_.a = Eigen::Vector3d::Zero();
  odometry_yaw_ = yaw_of(msgs::to_eigen(q));  // a unit quaternion (check_odometry)
  have_odometry_ = true;
  odometry_received_ = bus_.now();
}

void FrontendComponent::on_force(const msg::ExternalForce& m) {
  if (!config_.use_force_estimate) return;
  if (const std::string bad = msgs::check_external_force(m, config_.force_envelope); !bad.empty()) {
    ++counters_.rejected_forces;
    warn("refused external_force: " + bad);
    force_refusal_ = bad;
    return;
  }
  if (!m.valid() || !usable_status(m.status())) {
    ++counters_.unusable_forces;
    return;
  }
  // The raw estimate feeds the jump stop.
  force_ = msgs::to_eigen(m.force());
  force_pending_ = true;
  if (const std::string gated = force_gate_.check(m); !gated.empty()) {
    ++counters_.gated_forces;
    warn("external_force not used for the nominal: " + gated);
    return;
  }
  if (!m.nominal_valid()) {
    ++counters_.forces_without_nominal;
    return;
  }
  nominal_force_ = msgs::to_eigen(m.nominal_force());
  residual_bound_ = msgs::to_eigen(m.residual_bound());
  nominal_pending_ = true;
}

void FrontendComponent::on_map(const msg::OccupancyMap& m) {
  std::string error;
  try {
    auto view = mapping::OccupancyView::parse(
        std::span<const uint8_t>(m.octomap_binary().data(), m.octomap_binary().size()), m.resolution(),
        msgs::to_eigen(m.min_bound()), msgs::to_eigen(m.max_bound()), config_.map_policy, &error);
    if (!view) {
      ++counters_.rejected_maps;
      warn("rejected occupancy_map revision " + std::to_string(m.revision()) + ": " + error +
           " (keeping the previous map)");
      return;
    }
    // The clearance rule (clearance.hpp): the radius that keeps every accepted path
    // coverable by the corridor on a map of this voxel.
    const SearchOptions& configured = config_.frontend.search;
    const double radius =
        search_check_radius(configured, config_.corridor_inflation_radius, view->resolution(),
                            config_.force_envelope, config_.frontend.reference_dt);
    if (radius != astar_.options().inflation_radius) {
      SearchOptions raised = configured;
      raised.inflation_radius = radius;
      astar_ = KinodynamicAstar(raised);
      spdlog::info("frontend: checking at {:.3f} m on {:.3f} m voxels (search.inflation_radius {:.3f}, "
                   "corridor {:.3f})",
                   radius, view->resolution(), configured.inflation_radius, config_.corridor_inflation_radius);
    }
    map_check_spacing_ = max_check_spacing(radius, config_.corridor_inflation_radius, view->resolution(), 0.0);
    auto new_view = std::make_unique<mapping::OccupancyView>(std::move(*view));
    auto new_checker = std::make_unique<InflatedViewChecker>(*new_view, radius);
    auto new_fenced = std::make_unique<FencedChecker>(*new_checker, config_.geofence);
    // Checkers first: the old checkers point into the old view.
    tube_fenced_.reset();
    tube_checker_.reset();
    tube_checker_stale_ = true;
    fenced_ = std::move(new_fenced);
    checker_ = std::move(new_checker);
    view_ = std::move(new_view);
  } catch (const std::exception& e) {
    ++counters_.rejected_maps;
    warn(std::string("rejected occupancy_map: ") + e.what() + " (keeping the previous map)");
    return;
  }
  ++counters_.maps;
  map_unchecked_ = true;
}

void FrontendComponent::on_nmpc_status(const msg::NmpcStatus& m) {
  if (!std::isfinite(m.tracking_error()) || !std::isfinite(m.solve_ms())) {
    ++counters_.rejected_nmpc_status;
    warn("rejected nmpc_status with non-finite fields");
    return;
  }
  // About an older path: already superseded by the latest reference_path.
  if (path_id_ == 0 || m.path_id() != path_id_) return;
  if (m.replan_request()) nmpc_replan_request_ = true;
  nmpc_failures_ = std::max(nmpc_failures_, m.consecutive_failures());
  if (m.replan_request() || m.consecutive_failures() > 0) nmpc_reason_ = m.reason();
}

void FrontendComponent::on_prediction(const msg::NmpcPrediction& m) {
  const auto& st = m.stages();
  bool ok = st.size() >= 2;
  for (size_t k = 0; ok && k < st.size(); ++k) {
    ok = finite(st[k].position()) && finite(st[k].velocity());
    if (ok && k > 0) ok = st[k].t_ns() > st[k - 1].t_ns();
  }
  if (!ok) {
    ++counters_.rejected_predictions;
    warn("rejected nmpc_prediction: fewer than 2 stages, non-increasing stage times or non-finite states");
    return;
  }
  prediction_ = m;
}

double FrontendComponent::tube_radius() const {
  const int k = config_.tube_stage;
  if (k <= 0 || !prediction_ || !view_ || static_cast<size_t>(k) >= prediction_->stages().size()) return 0.0;
  const auto& q = prediction_->stages()[static_cast<size_t>(k)].safe_ellipsoid();
  Eigen::Matrix3d safe;
  safe << q[0], q[1], q[2], q[1], q[3], q[4], q[2], q[4], q[5];
  const double r = tube_check_radius(safe, check_radius(), config_.tube_max_radius, config_.frontend.search,
                                     config_.corridor_inflation_radius, view_->resolution(), config_.force_envelope,
                                     config_.frontend.reference_dt);
  return r > check_radius() + 1e-9 ? r : 0.0;
}

bool FrontendComponent::predict(TimeNs now, VehicleState* state, Eigen::Vector3d* end) const {
  if (!prediction_) return false;
  const auto& st = prediction_->stages();
  const TimeNs first = st.front().t_ns();
  // A prediction stamped slightly ahead of this clock (another host) still counts from
  // its first stage, up to one stage spacing.
  if (now < first - (st[1].t_ns() - first) || now > st.back().t_ns()) return false;
  size_t k = 0;
  while (k + 2 < st.size() && st[k + 1].t_ns() <= now) ++k;
  const double span = to_sec(st[k + 1].t_ns() - st[k].t_ns());
  const double w = std::clamp(to_sec(now - st[k].t_ns()) / span, 0.0, 1.0);
  const Eigen::Vector3d p0 = msgs::to_eigen(st[k].position()), p1 = msgs::to_eigen(st[k + 1].position());
  const Eigen::Vector3d v0 = msgs::to_eigen(st[k].velocity()), v1 = msgs::to_eigen(st[k + 1].velocity());
  state->p = (1.0 - w) * p0 + w * p1;
  state->v = (1.0 - w) * v0 + w * v1;
  state->a = (v1 - v0) / span;  // total acceleration over the stage (the model's force included)
  *end = msgs::to_eigen(st.back().position());
  return true;
}

bool FrontendComponent::map_hits_path(TimeNs now) {
  if (!map_unchecked_ || !checker_ || path_.points.empty() || fsm_.state() != PlannerState::kExecute)
    return false;
  if (map_checked_before_ && now - last_map_check_ < from_hz(config_.frontend.replan.map_check_rate_hz))
    return false;
  map_unchecked_ = false;
  map_checked_before_ = true;
  last_map_check_ = now;
  // Every map_check_stride-th sample from now, and points between them at most
  // map_check_spacing_ apart: with stride 1, the polyline the corridor's seed check sees.
  std::vector<Eigen::Vector3d> pts;
  const size_t stride = static_cast<size_t>(config_.frontend.replan.map_check_stride);
  size_t first = 0;
  while (first < path_.points.size() && path_.points[first].stamp < now) ++first;
  for (size_t i = first; i < path_.points.size(); i += stride) pts.push_back(path_.points[i].p);
  if (first < path_.points.size() && (path_.points.size() - 1 - first) % stride != 0)
    pts.push_back(path_.points.back().p);
  const int piece = first_blocked_piece(pts, *checker_, check_radius(), map_check_spacing_);
  if (piece < 0) return false;
  const int k = static_cast<int>(std::min(first + static_cast<size_t>(piece) * stride, path_.points.size() - 1));
  ++counters_.map_hits;
  spdlog::info("frontend: map blocks path {} at sample {} ({:.2f}, {:.2f}, {:.2f})", path_id_, k,
               path_.points[static_cast<size_t>(k)].p.x(), path_.points[static_cast<size_t>(k)].p.y(),
               path_.points[static_cast<size_t>(k)].p.z());
  return true;
}

void FrontendComponent::on_tick() {
  const TimeNs now = bus_.now();
  const bool odometry_fresh =
      have_odometry_ && now - odometry_received_ <= from_sec(config_.odometry_timeout_s);
  const bool map_ready = checker_ || !config_.require_map;
  if (!odometry_fresh || !map_ready) {
    if (pending_goal_ || fsm_.state() != PlannerState::kWaitGoal)
      warn(std::string("not planning: ") + (!odometry_fresh ? "no fresh odometry" : "no occupancy_map yet"));
    return;
  }

  PlannerInputs in;
  in.now = now;
  in.new_goal = pending_goal_;
  in.force_valid = force_pending_;
  in.force = force_;
  in.nominal_valid = nominal_pending_;
  in.nominal_force = nominal_force_;
  in.residual_bound = residual_bound_;
  in.force_refused = force_refusal_.has_value();
  if (force_refusal_) in.force_refusal = *force_refusal_;
  in.path_hit_by_map = map_hits_path(now);
  in.nmpc_replan_request = nmpc_replan_request_;
  in.nmpc_consecutive_failures = nmpc_failures_;
  in.nmpc_reason = nmpc_reason_;
  in.odometry = odometry_;
  in.prediction_valid = predict(now, &in.prediction_now, &in.prediction_end);
  if (in.prediction_valid && !path_.points.empty())
    in.tracking_error = (position_at(path_, now) - in.prediction_now.p).norm();
  pending_goal_.reset();
  force_pending_ = false;
  nominal_pending_ = false;
  force_refusal_.reset();
  nmpc_replan_request_ = false;
  nmpc_failures_ = 0;

  const StepOutput out = fsm_.step(in);
  if (out.transition) {
    if (out.transition->to == PlannerState::kHold)
      publish_hold(now, in.prediction_valid ? in.prediction_now : in.odometry);
    publish_status(*out.transition);
  }
  if (out.plan) run_search(*out.plan, now);
}

void FrontendComponent::run_search(const PlanRequest& request, TimeNs now) {
  SearchProblem problem = request.problem;
  problem.goal_v = Eigen::Vector3d::Zero();
  problem.start_yaw = request.replan && !path_.points.empty() ? yaw_at(path_, now) : odometry_yaw_;
  const CollisionChecker& checker = fenced_ ? static_cast<const CollisionChecker&>(*fenced_)
                                            : static_cast<const CollisionChecker&>(fenced_empty_world_);
  // The tube clearance first (file comment), then the check radius.
  bool searched = false;
  if (const double tube = tube_radius(); tube > 0.0 && view_) {
    if (!tube_astar_ || tube_astar_->options().inflation_radius != tube) {
      SearchOptions o = astar_.options();
      o.inflation_radius = tube;
      tube_astar_ = std::make_unique<KinodynamicAstar>(o);
      tube_checker_stale_ = true;
    }
    if (tube_checker_stale_) {
      tube_fenced_.reset();
      tube_checker_ = std::make_unique<InflatedViewChecker>(*view_, tube);
      tube_fenced_ = std::make_unique<FencedChecker>(*tube_checker_, config_.geofence);
      tube_checker_stale_ = false;
    }
    ++counters_.tube_searches;
    last_summary_ = tube_astar_->search(problem, *tube_fenced_, &result_);
    searched = last_summary_.usable;
    if (!searched) {
      ++counters_.tube_fallbacks;
      spdlog::debug("frontend: no path at the tube clearance {:.2f} m ({}): searching at {:.3f} m", tube,
                    last_summary_.brief(), check_radius());
    }
  }
  if (!searched) last_summary_ = astar_.search(problem, checker, &result_);
  map_unchecked_ = false;  // the new path is planned on the newest map
  ++counters_.searches;
  if (!last_summary_.usable) {
    ++counters_.failed_searches;
    warn("search failed: " + last_summary_.brief());
  }
  const StepOutput r = fsm_.report(now, last_summary_, result_);
  if (r.transition && r.transition->to == PlannerState::kExecute) {
    SampledPath sampled = result_.sample_uniform(config_.frontend.reference_dt);
    publish_path(sampled, now);
  } else if (r.transition && r.transition->to == PlannerState::kHold) {
    VehicleState from;
    from.p = problem.start_p;
    from.v = problem.start_v;
    publish_hold(now, from);
  }
  if (r.transition) publish_status(*r.transition);
}

void FrontendComponent::publish_path(const SampledPath& path, TimeNs now) {
  if (path.points.empty()) return;
  path_ = path;
  ++path_id_;
  msg::ReferencePath m;
  m.header(msgs::make_header(now, path_seq_++, "world"));
  m.path_id(path_id_);
  m.goal_id(fsm_.goal() ? fsm_.goal()->id : 0);
  m.reaches_goal(path.reaches_goal);
  m.dt(path.dt);
  m.nominal_force(msgs::to_msg(path.nominal_force));
  m.samples().reserve(path.points.size());
  for (const PathPoint& pt : path.points) {
    msg::PathSample s;
    s.t_ns(pt.stamp);
    s.position(msgs::to_msg(pt.p));
    s.velocity(msgs::to_msg(pt.v));
    s.acceleration(msgs::to_msg(pt.a));
    s.yaw(pt.yaw);
    m.samples().push_back(s);
  }
  path_pub_.publish(m);
  ++counters_.paths;
}

void FrontendComponent::publish_hold(TimeNs now, const VehicleState& from) {
  // Brake every axis to rest at the same time, the fastest at hold_deceleration, then rest.
  const double dt = config_.frontend.reference_dt;
  const Eigen::Vector3d p0 = from.p.allFinite() ? from.p : odometry_.p;
  const Eigen::Vector3d v0 = from.v.allFinite() ? from.v : Eigen::Vector3d::Zero();
  const double vmax = v0.cwiseAbs().maxCoeff();
  const double t_stop = vmax / config_.hold_deceleration;
  const Eigen::Vector3d a = t_stop > 0.0 ? Eigen::Vector3d(-v0 / t_stop) : Eigen::Vector3d::Zero();
  const double yaw = !path_.points.empty() ? yaw_at(path_, now) : odometry_yaw_;
  SampledPath hold;
  hold.start_time = now;
  hold.dt = dt;
  hold.nominal_force = fsm_.accepted_force();
  hold.reaches_goal = false;
  const int n = static_cast<int>(std::ceil((t_stop + config_.hold_duration_s) / dt - 1e-9));
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    const double ts = std::min(t, t_stop);
    PathPoint pt;
    pt.t = t;
    pt.stamp = now + from_sec(t);
    pt.p = p0 + v0 * ts + 0.5 * a * ts * ts;
    pt.v = t < t_stop ? Eigen::Vector3d(v0 + a * t) : Eigen::Vector3d::Zero();
    pt.a = t < t_stop ? a : Eigen::Vector3d::Zero();
    pt.yaw = yaw;
    hold.points.push_back(pt);
  }
  spdlog::info("frontend: HOLD path from ({:.2f}, {:.2f}, {:.2f}) at {:.2f} m/s, stopping in {:.2f} s", p0.x(),
               p0.y(), p0.z(), v0.norm(), t_stop);
  publish_path(hold, now);
}

void FrontendComponent::publish_status(const Transition& t, bool initial) {
  const PlannerStatusView& s = fsm_.status();
  msg::PlannerStatus m;
  m.header(msgs::make_header(t.time, status_seq_++, "world"));
  m.state(to_msg(t.to));
  m.previous(to_msg(t.from));
  m.reason(initial ? t.message : std::string(to_string(t.reason)) + ": " + t.message);
  m.goal_id(s.goal_id);
  m.path_id(path_id_);
  m.replans(s.replans);
  m.search_ms(s.search_ms);
  status_pub_.publish(m);
  if (!initial) spdlog::info("frontend: {} -> {} ({})", to_string(t.from), to_string(t.to), m.reason());
}

}  // namespace gust::frontend
