#include "gust/sim/simulator.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace gust::sim {

namespace {

enum Stream : uint64_t { kImuStream = 10, kRotorStream, kPoseStream, kDepthStream, kFieldStream };

TimeNs physics_step_ns(const Scenario& s) {
  if (!(s.physics.rate_hz >= 500.0))
    throw std::invalid_argument("Simulator: physics.rate_hz must be >= 500");
  return static_cast<TimeNs>(std::llround(1e9 / s.physics.rate_hz));
}

TimeNs stamp_of(int64_t k, double rate_hz) {
  return static_cast<TimeNs>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

// Moves the leading elements whose release time is <= t.
template <class T, class Release>
void move_released(std::vector<T>* from, std::vector<T>* to, TimeNs t, Release release) {
  size_t n = 0;
  while (n < from->size() && release((*from)[n]) <= t) ++n;
  if (n == 0) return;
  to->insert(to->end(), std::make_move_iterator(from->begin()),
             std::make_move_iterator(from->begin() + static_cast<std::ptrdiff_t>(n)));
  from->erase(from->begin(), from->begin() + static_cast<std::ptrdiff_t>(n));
}

}  // namespace

const char* to_string(SimEvent::Kind k) {
  switch (k) {
    case SimEvent::Kind::kStarted: return "started";
    case SimEvent::Kind::kCollision: return "collision";
    case SimEvent::Kind::kGoalReached: return "goal_reached";
    case SimEvent::Kind::kTimeout: return "timeout";
    case SimEvent::Kind::kFinished: return "finished";
    case SimEvent::Kind::kInfo: return "info";
    case SimEvent::Kind::kTracking: return "tracking";
    case SimEvent::Kind::kFailsafeHold: return "failsafe_hold";
    case SimEvent::Kind::kFailsafeLand: return "failsafe_land";
  }
  return "unknown";
}

std::string Summary::to_json() const {
  std::string j = "{";
  j += "\"success\":" + std::string(success ? "true" : "false");
  j += ",\"collision\":" + std::string(collision ? "true" : "false");
  j += ",\"finished\":" + std::string(finished ? "true" : "false");
  j += ",\"end_reason\":\"" + escape(end_reason) + "\"";
  j += ",\"goals_reached\":" + std::to_string(goals_reached);
  j += ",\"goals_total\":" + std::to_string(goals_total);
  j += ",\"time_to_goal_s\":" + num(time_to_goal_s);
  j += ",\"path_length_m\":" + num(path_length_m);
  j += ",\"min_clearance_m\":" + num(min_clearance_m);
  j += ",\"control_cost\":" + num(control_cost);
  j += ",\"max_tracking_error_m\":" + num(max_tracking_error_m);
  j += ",\"sim_time_s\":" + num(sim_time_s);
  j += "}";
  return j;
}

Simulator::Simulator(const Scenario& scenario)
    : scenario_(scenario),
      world_(scenario.world),
      field_(scenario.forces, derive_seed(scenario.seed, kFieldStream), physics_step_ns(scenario)),
      quad_(scenario.vehicle, scenario.forces.payload.mass_kg),
      autopilot_(scenario.autopilot, scenario.model, scenario.start_position, scenario.start_yaw),
      imu_(scenario.sensors.imu, derive_seed(scenario.seed, kImuStream)),
      rotor_sensor_(scenario.sensors.rotor_speeds, derive_seed(scenario.seed, kRotorStream)),
      pose_sensor_(scenario.sensors.pose, derive_seed(scenario.seed, kPoseStream)),
      depth_sensor_(scenario.sensors.depth, derive_seed(scenario.seed, kDepthStream)),
      dt_ns_(physics_step_ns(scenario)) {
  state_.p = scenario.start_position;
  state_.q = Eigen::Quaterniond(Eigen::AngleAxisd(scenario.start_yaw, Eigen::Vector3d::UnitZ()));
  // Start hovering: rotors at the speed that carries the true mass.
  const double w_hover =
      std::sqrt(quad_.total_mass() * kGravity / (4.0 * scenario.vehicle.thrust_coefficient));
  state_.rotor_speeds.setConstant(
      std::clamp(w_hover, scenario.vehicle.rotor_speed_min, scenario.vehicle.rotor_speed_max));
  cmd_.rotor_speed_cmd = state_.rotor_speeds;
  cmd_.reference = autopilot_.reference(0);
  Clearance c;
  truth_ = make_truth(&c);
  emit(SimEvent::Kind::kStarted,
       "scenario '" + scenario.name + "', seed " + std::to_string(scenario.seed));
  check_events(c);
  sample_sensors(truth_, truth_);
}

void Simulator::queue(TimeNs at, Command c) {
  // Keep the queue ordered by time (stable for equal times).
  auto it = commands_.end();
  while (it != commands_.begin() && std::prev(it)->first > at) --it;
  commands_.insert(it, {at, std::move(c)});
}

void Simulator::set_setpoint(const Setpoint& sp, TimeNs receive_time, const std::string& event) {
  queue(receive_time, Command{Command::Kind::kTrack, sp, event});
}

void Simulator::command_hold(TimeNs at, const std::string& why) {
  queue(at, Command{Command::Kind::kHold, {}, why});
}

void Simulator::command_land(TimeNs at, const std::string& why) {
  queue(at, Command{Command::Kind::kLand, {}, why});
}

GroundTruthSample Simulator::make_truth(Clearance* c) const {
  GroundTruthSample g;
  g.stamp = t_;
  g.position = state_.p;
  g.velocity = state_.v;
  g.orientation = state_.q;
  g.angular_velocity = state_.omega;
  g.rotor_speeds = state_.rotor_speeds;
  const Eigen::Vector3d f_field = field_.force(state_.p, t_);
  g.acceleration = frozen_ ? Eigen::Vector3d::Zero() : quad_.acceleration(state_, f_field);
  // A model with the nominal mass m explains the thrust T/M actually felt as T/m plus a
  // force: the payload's equivalent is T (1/M - 1/m) along body z.
  const double m = scenario_.vehicle.mass_kg, M = quad_.total_mass();
  const double thrust = quad_.thrust(state_.rotor_speeds);
  g.external_force = f_field + state_.q.toRotationMatrix().col(2) * (thrust * (1.0 / M - 1.0 / m));
  g.commanded_acceleration = cmd_.accel_cmd;
  *c = world_.clearance_ellipsoid(state_.p, state_.q.toRotationMatrix(),
                                  scenario_.vehicle.ellipsoid_radius_m,
                                  scenario_.vehicle.ellipsoid_half_height_m);
  g.clearance = c->distance;
  return g;
}

void Simulator::emit(SimEvent::Kind kind, const std::string& description, int goal_index) {
  SimEvent e;
  e.kind = kind;
  e.stamp = t_;
  e.description = description;
  e.position = state_.p;
  e.goal_index = goal_index;
  if (kind == SimEvent::Kind::kFinished) e.summary_json = summary().to_json();
  pending_.events.push_back(std::move(e));
}

void Simulator::finish(const std::string& reason) {
  finished_ = true;
  end_reason_ = reason;
  end_time_ = t_;
  emit(SimEvent::Kind::kFinished, reason);
}

void Simulator::end_run(const std::string& reason) {
  if (finished_) return;
  finish(reason);
  release(t_);
}

void Simulator::check_events(const Clearance& c) {
  if (!frozen_) {
    if (!finished_) min_clearance_ = std::min(min_clearance_, c.distance);
    std::string hit;
    if (!world_.in_bounds(state_.p)) {
      hit = "the vehicle left the world bounds";
    } else if (c.distance <= 0) {
      if (c.obstacle == kGroundIndex && cmd_.mode == AutopilotMode::kLanding &&
          state_.v.norm() < 1.0) {
        autopilot_.set_landed();
        frozen_ = true;
        state_.v.setZero();
        state_.omega.setZero();
        cmd_ = autopilot_.update(state_, t_, 0.0);  // idle motors from now on
        emit(SimEvent::Kind::kInfo, "landed after losing setpoints");
        if (!finished_) finish("landed");
      } else if (c.obstacle == kGroundIndex) {
        hit = "the body ellipsoid touched the ground";
      } else {
        const auto& o = world_.obstacles()[static_cast<size_t>(c.obstacle)];
        hit = "the body ellipsoid touched obstacle #" + std::to_string(c.obstacle) +
              (o.kind == World::Kind::kBox ? " (box)" : " (cylinder)");
      }
    }
    if (!hit.empty()) {
      frozen_ = true;
      collided_ = !finished_ || collided_;
      emit(SimEvent::Kind::kCollision, hit);
      state_.v.setZero();
      state_.omega.setZero();
      if (!finished_) finish("collision");
    }
  }
  if (!finished_ && goal_idx_ < scenario_.goals.size() &&
      (state_.p - scenario_.goals[goal_idx_]).norm() <= scenario_.goal_tolerance_m) {
    emit(SimEvent::Kind::kGoalReached, "goal " + std::to_string(goal_idx_) + " reached",
         static_cast<int>(goal_idx_));
    ++goal_idx_;
    if (goal_idx_ == scenario_.goals.size()) {
      time_to_goal_s_ = to_sec(t_);
      finish("goal_reached");
    }
  }
  if (!finished_ && t_ >= from_sec(scenario_.time_limit_s)) {
    timed_out_ = true;
    emit(SimEvent::Kind::kTimeout, "time limit of " + num(scenario_.time_limit_s) + " s reached");
    finish("timeout");
  }
}

void Simulator::sample_sensors(const GroundTruthSample& a, const GroundTruthSample& b) {
  auto run = [&](int64_t* k, double rate, auto&& fn) {
    for (;;) {
      const TimeNs s = stamp_of(*k, rate);
      if (s > b.stamp) break;
      const double alpha =
          b.stamp > a.stamp
              ? std::clamp(static_cast<double>(s - a.stamp) / static_cast<double>(b.stamp - a.stamp), 0.0, 1.0)
              : 1.0;
      GroundTruthSample x = interpolate(a, b, alpha);
      x.stamp = s;
      fn(x);
      ++*k;
    }
  };
  const SensorParams& sp = scenario_.sensors;
  run(&k_imu_, sp.imu.rate_hz, [&](const GroundTruthSample& x) { pending_.imu.push_back(imu_.sample(x)); });
  run(&k_rotor_, sp.rotor_speeds.rate_hz,
      [&](const GroundTruthSample& x) { pending_.rotor_speeds.push_back(rotor_sensor_.sample(x)); });
  run(&k_pose_, sp.pose.rate_hz,
      [&](const GroundTruthSample& x) { pending_.poses.push_back(pose_sensor_.sample(x)); });
  if (sp.depth.enabled)
    run(&k_depth_, sp.depth.rate_hz,
        [&](const GroundTruthSample& x) { pending_.depth.push_back(depth_sensor_.capture(world_, x)); });
  run(&k_truth_, sp.ground_truth.rate_hz,
      [&](const GroundTruthSample& x) { pending_.ground_truth.push_back(x); });
}

void Simulator::step() {
  while (!commands_.empty() && commands_.front().first <= t_) {
    const auto& [at, c] = commands_.front();
    SimEvent::Kind event = SimEvent::Kind::kTracking;
    switch (c.kind) {
      case Command::Kind::kTrack:
        autopilot_.accept(c.setpoint, at);
        break;
      case Command::Kind::kHold:
        autopilot_.hold(at);
        event = SimEvent::Kind::kFailsafeHold;
        break;
      case Command::Kind::kLand:
        autopilot_.land(at);
        event = SimEvent::Kind::kFailsafeLand;
        break;
    }
    if (!c.event.empty()) emit(event, c.event);
    commands_.pop_front();
  }
  field_.advance(t_);
  const double dt = to_sec(dt_ns_);
  if (!frozen_) {
    cmd_ = autopilot_.update(state_, t_, dt);
    if (!finished_) {
      control_cost_ += cmd_.accel_cmd.squaredNorm() * dt;
      if (cmd_.mode == AutopilotMode::kTracking)
        max_tracking_error_ =
            std::max(max_tracking_error_, (cmd_.reference.position - state_.p).norm());
    }
    const Eigen::Vector3d p0 = state_.p;
    const TimeNs t0 = t_;
    quad_.step(&state_, cmd_.rotor_speed_cmd, dt, [&](const Eigen::Vector3d& p, double tau) {
      return field_.force(p, t0 + static_cast<TimeNs>(std::llround(tau * 1e9)));
    });
    if (!finished_) path_length_ += (state_.p - p0).norm();
  }
  const GroundTruthSample prev = truth_;
  t_ += dt_ns_;
  Clearance c;
  truth_ = make_truth(&c);
  check_events(c);
  sample_sensors(prev, truth_);
}

void Simulator::release(TimeNs t) {
  auto by_stamp = [](const auto& x) { return x.stamp; };
  move_released(&pending_.imu, &ready_.imu, t, by_stamp);
  move_released(&pending_.rotor_speeds, &ready_.rotor_speeds, t, by_stamp);
  move_released(&pending_.poses, &ready_.poses, t, [](const PoseSample& p) { return p.available; });
  move_released(&pending_.depth, &ready_.depth, t, by_stamp);
  move_released(&pending_.ground_truth, &ready_.ground_truth, t, by_stamp);
  move_released(&pending_.events, &ready_.events, t, by_stamp);
}

void Simulator::advance_to(TimeNs t) {
  while (t_ < t) step();
  release(t);
}

SimOutputs Simulator::take_outputs() {
  SimOutputs out = std::move(ready_);
  ready_ = SimOutputs{};
  return out;
}

Summary Simulator::summary() const {
  Summary s;
  s.collision = collided_;
  s.finished = finished_;
  s.end_reason = end_reason_;
  s.goals_reached = static_cast<int>(goal_idx_);
  s.goals_total = static_cast<int>(scenario_.goals.size());
  s.success = !collided_ && (scenario_.goals.empty() ? timed_out_ : goal_idx_ == scenario_.goals.size());
  s.time_to_goal_s = time_to_goal_s_;
  s.path_length_m = path_length_;
  s.min_clearance_m = min_clearance_;
  s.control_cost = control_cost_;
  s.max_tracking_error_m = max_tracking_error_;
  s.sim_time_s = to_sec(finished_ ? end_time_ : t_);
  return s;
}

}  // namespace gust::sim
