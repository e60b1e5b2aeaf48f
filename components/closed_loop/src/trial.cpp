#include "gust/closed_loop/trial.hpp"

#include <chrono>
#include <deque>
#include <cmath>
#include <algorithm>
#include <limits>
#include <thread>

#include "gust/closed_loop/component_bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/corridor/corridor_component.hpp"
#include "gust/force_estimator/force_estimator_component.hpp"
#include "gust/frontend/frontend_component.hpp"
#include "gust/mapping/mapping_component.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/nmpc/nmpc_component.hpp"
#include "gust/sim/scenario.hpp"
#include "gust/sim/sim_component.hpp"

namespace gust::closed_loop {

const char* to_string(Method m) {
  switch (m) {
    case Method::kProposed: return "proposed";
    case Method::kUnaware: return "unaware";
    case Method::kUnawareObserver: return "unaware+observer";
  }
  return "?";
}

std::optional<Method> parse_method(const std::string& name) {
  for (Method m : {Method::kProposed, Method::kUnaware, Method::kUnawareObserver})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

namespace {

// A component config from <config_dir>/<name>.yaml, strictly.
template <class Config>
Config load_component_config(const std::string& dir, const std::string& name) {
  ConfigNode root = ConfigNode::load_file(dir + "/" + name + ".yaml");
  Config c = Config::load(root);
  root.finish();
  return c;
}

// One component of the trial, on its own ComponentBus; `build` constructs it on that bus,
// `destroy` destroys it (a restart fault: destroy, then build on a fresh ComponentBus).
struct ComponentSlot {
  std::string name;
  std::unique_ptr<ComponentBus> bus;
  std::function<void(Bus&)> build;
  std::function<void()> destroy;
  int generation = 0;

  void start(LockstepBus& lockstep, uint64_t seed) {
    // Each generation's loss RNG has a seed of its own, fixed by trial seed and name.
    uint64_t h = 1469598103934665603ull;  // FNV-1a of the name: the same on every platform
    for (char c : name) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    bus = std::make_unique<ComponentBus>(lockstep, name, seed * 1000003u + h + static_cast<uint64_t>(generation++));
    build(*bus);
  }
  void stop() {
    bus->kill();
    destroy();
    bus.reset();
  }
};

// The fault of a trial as a peer on the bus: its own publishers and one timer, registered
// after every component (deterministic). Tracks the current path to aim at it.
class FaultInjector {
 public:
  FaultInjector(LockstepBus& bus, const std::optional<FaultSpec>& fault, std::vector<ComponentSlot>* slots,
                uint64_t seed)
      : bus_(bus) {
    if (!fault) return;
    f_ = *fault;
    if (schedule_network_or_process_fault(slots, seed)) return;
    bus_.subscribe<msg::ReferencePath>("reference_path", [this](const msg::ReferencePath& p) {
      path_id_ = p.path_id();
      path_samples_ = p.samples().size();
    });
    double rate = f_.rate_hz;
    switch (f_.kind) {
      case FaultKind::kRogueSetpoint:
        setpoint_ = bus_.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");
        rate = rate > 0 ? rate : 100.0;
        break;
      case FaultKind::kForceOutlier:
        force_ = bus_.advertise<msg::ExternalForce>("external_force");
        rate = rate > 0 ? rate : 20.0;
        break;
      case FaultKind::kStrayCorridor:
      case FaultKind::kBadCorridor:
        corridor_ = bus_.advertise<msg::Corridor>("corridor");
        rate = rate > 0 ? rate : 2.0;
        break;
      case FaultKind::kLoss:
      case FaultKind::kDelay:
      case FaultKind::kFreeze:
      case FaultKind::kRestart:
        return;  // scheduled above
      case FaultKind::kBadOdometry:
      case FaultKind::kStaleOdometry:
        odometry_ = bus_.advertise<msg::Odometry>("odometry");
        bus_.subscribe<msg::Odometry>("odometry", [this](const msg::Odometry& o) {
          if (o.header().seq() & kInjected) return;  // our own samples
          history_.push_back(o);
          while (!history_.empty() && o.header().stamp_ns() - history_.front().header().stamp_ns() > kNsPerSec)
            history_.pop_front();
        });
        rate = rate > 0 ? rate : 100.0;
        break;
    }
    bus_.timer(from_hz(rate), [this] { tick(); });
  }

 private:
  static msg::Polytope box(double half) {
    msg::Polytope p;
    for (int i = 0; i < 3; ++i)
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[i] = sign;
        msg::Halfspace h;
        h.normal(msgs::to_msg(n));
        h.offset(half);
        p.halfspaces().push_back(h);
      }
    return p;
  }
  // Loss, delay, freeze and restart: one-shots at start_s and start_s + duration_s.
  bool schedule_network_or_process_fault(std::vector<ComponentSlot>* slots, uint64_t seed) {
    const TimeNs start = from_sec(f_.start_s);
    const TimeNs end = from_sec(std::min(f_.start_s + f_.duration_s, 1e6));
    ComponentSlot* slot = nullptr;
    if (f_.kind == FaultKind::kFreeze || f_.kind == FaultKind::kRestart) {
      for (ComponentSlot& s : *slots)
        if (s.name == f_.component) slot = &s;
      if (!slot)
        throw ConfigError("fault '" + f_.name + "': component '" + f_.component +
                          "' is not in this trial (a tracking mission has no frontend)");
    }
    switch (f_.kind) {
      case FaultKind::kLoss: {
        auto set = [slots, topic = f_.topic](double p) {
          for (ComponentSlot& s : *slots)
            if (s.bus) s.bus->set_loss(topic, p);
        };
        bus_.schedule_at(start, [set, p = f_.probability] { set(p); });
        bus_.schedule_at(end, [set] { set(0.0); });
        return true;
      }
      case FaultKind::kDelay:
        bus_.schedule_at(start, [this] { bus_.set_latency(f_.topic, from_sec(f_.delay_s)); });
        bus_.schedule_at(end, [this] { bus_.set_latency(f_.topic, 0); });
        return true;
      case FaultKind::kFreeze:
        bus_.schedule_at(start, [slot] { slot->bus->freeze(); });
        bus_.schedule_at(end, [slot] { slot->bus->thaw(); });
        return true;
      case FaultKind::kRestart:
        bus_.schedule_at(start, [slot] { slot->stop(); });
        bus_.schedule_at(end, [this, slot, seed] { slot->start(bus_, seed); });
        return true;
      default: return false;
    }
  }

  void tick() {
    const double t = to_sec(bus_.now());
    if (t < f_.start_s || t > f_.start_s + f_.duration_s) return;
    const msg::Header h = msgs::make_header(bus_.now(), seq_++, "world");
    switch (f_.kind) {
      case FaultKind::kRogueSetpoint: {
        msg::TrajectorySetpoint sp;  // all zeros: "fly to the origin, no thrust"
        sp.header(h);
        setpoint_.publish(sp);
        break;
      }
      case FaultKind::kForceOutlier: {
        msg::ExternalForce m;
        m.header(h);
        m.force(msgs::to_msg(Eigen::Vector3d(0, 0, 1e6)));
        m.nominal_force(m.force());
        m.sigma(msgs::to_msg(Eigen::Vector3d::Constant(0.1)));
        m.status(msg::ESTIMATE_OK);
        m.valid(true);
        m.nominal_valid(true);
        force_.publish(m);
        break;
      }
      case FaultKind::kStrayCorridor:
        for (uint32_t id : {path_id_ > 0 ? path_id_ - 1 : 0u, path_id_ + 1}) {
          msg::Corridor c;
          c.header(h);
          c.path_id(id);
          c.polytopes().push_back(box(40.0));
          c.sample_polytope().assign(path_samples_, 0);
          corridor_.publish(c);
        }
        break;
      case FaultKind::kBadCorridor: {
        msg::Corridor c;
        c.header(h);
        c.path_id(path_id_);
        c.polytopes().push_back(box(40.0));
        if (seq_ % 2)
          c.polytopes()[0].halfspaces().clear();
        else
          for (auto& hs : c.polytopes()[0].halfspaces())
            hs.normal(msgs::to_msg(Eigen::Vector3d(1e6 * msgs::to_eigen(hs.normal()))));
        c.sample_polytope().assign(path_samples_, 0);
        corridor_.publish(c);
        break;
      }
      case FaultKind::kLoss:
      case FaultKind::kDelay:
      case FaultKind::kFreeze:
      case FaultKind::kRestart:
        break;  // no timer
      case FaultKind::kBadOdometry:
      case FaultKind::kStaleOdometry: {
        if (history_.empty()) return;
        msg::Odometry o = f_.kind == FaultKind::kStaleOdometry ? history_.front() : history_.back();
        if (f_.kind == FaultKind::kBadOdometry) {
          if (seq_ % 2)
            o.position().x(std::nan(""));
          else
            o.orientation().w(o.orientation().w() + 0.5);
        }
        o.header().seq(kInjected | seq_);
        odometry_.publish(o);
        break;
      }
    }
  }

  LockstepBus& bus_;
  FaultSpec f_;
  Publisher<msg::TrajectorySetpoint> setpoint_;
  Publisher<msg::ExternalForce> force_;
  Publisher<msg::Corridor> corridor_;
  Publisher<msg::Odometry> odometry_;
  std::deque<msg::Odometry> history_;
  static constexpr uint32_t kInjected = 0x80000000u;  // seq bit of the injector's own odometry
  uint32_t path_id_ = 0, seq_ = 0;
  size_t path_samples_ = 0;
};

constexpr double kTrackingReferenceAt = 0.2;  // s, sim time the tracking mission's reference is published

TrialResult run_trial_here(const TrialSpec& spec) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::Scenario scenario = sim::load_scenario_file(spec.scenario_file, spec.seed);
  if (spec.zone_force) {
    sim::ForceZone* zone = sim::find_zone(&scenario, spec.zone_name);
    if (!zone)
      throw ConfigError(spec.scenario_file + ": no force zone named '" + spec.zone_name + "' to set the force of");
    zone->force = *spec.zone_force;
  }
  // Goals: the planning mission (Table II). No goals but a `reference:`: the tracking
  // mission (Table I), the reference handed to corridor + NMPC as a known global path.
  const bool tracking = scenario.goals.empty() && scenario.reference.has_value();
  if (scenario.goals.empty() && !tracking)
    throw ConfigError(spec.scenario_file + ": the closed loop needs at least one goal or a reference");
  const bool aware = spec.method == Method::kProposed;
  scenario.autopilot.observer = spec.method == Method::kUnawareObserver;

  auto fe = load_component_config<force_estimator::ForceEstimatorComponentConfig>(spec.config_dir, "force_estimator");
  // The estimator is configured with the vehicle's model (the scenario's `vehicle_model`,
  // by default the vehicle itself), as it would be on a real vehicle.
  fe.estimator.mass_kg = scenario.model.mass_kg;
  fe.estimator.thrust_coefficient = scenario.model.thrust_coefficient;
  fe.estimator.drag_coefficient = scenario.model.drag_coefficient;
  // Lockstep trials are reproducible: bound the solve by iterations only, not wall time.
  fe.estimator.max_solve_time_s = 10.0;
  auto mapping_cfg = load_component_config<mapping::MappingComponentConfig>(spec.config_dir, "mapping");
  // No state file: trials neither read nor leave one, and a restart fault's mapping starts
  // empty (the harder case).
  mapping_cfg.state_file.clear();
  auto frontend_cfg = load_component_config<frontend::FrontendComponentConfig>(spec.config_dir, "frontend");
  auto corridor_cfg = load_component_config<corridor::CorridorComponentConfig>(spec.config_dir, "corridor");
  auto nmpc_cfg = load_component_config<nmpc::NmpcComponentConfig>(spec.config_dir, "nmpc");
  // Reproducible trials: no decision may depend on wall time, so searches are bounded by
  // their expansion cap (max_expansions) and slow NMPC cycles are not reported DEGRADED.
  frontend_cfg.frontend.search.time_budget_ms = 60'000.0;
  nmpc_cfg.cycle_budget_ms = 1000.0;
  frontend_cfg.use_force_estimate = aware;
  // One clearance rule: the front-end checks against the corridor it will get.
  frontend_cfg.corridor_inflation_radius = corridor_cfg.corridor.polytope.inflation_radius;
  // The geofence of the flying area, as a user sets it: the scenario's world box (leaving
  // it counts as a collision) shrunk by 0.5 m, above the ground.
  frontend_cfg.geofence.min = scenario.world.bounds_min + Eigen::Vector3d::Constant(0.5);
  frontend_cfg.geofence.max = scenario.world.bounds_max - Eigen::Vector3d::Constant(0.5);
  if (scenario.world.ground) frontend_cfg.geofence.min.z() = std::max(frontend_cfg.geofence.min.z(), 0.5);
  nmpc_cfg.use_force_estimate = aware;
  if (!aware) {
    // No reachable-set growth: the corridor holds the bare body ellipsoid.
    nmpc_cfg.nmpc.frs.disturbance_bound = 0.0;
    nmpc_cfg.nmpc.frs.initial_radius = 0.0;
  }

  LockstepBus bus;
  // Every component on a ComponentBus of its own, through which network and process
  // faults act; the builders rebuild one after a restart fault (in this order at start).
  std::optional<sim::SimComponent> sim_slot;
  std::optional<force_estimator::ForceEstimatorComponent> estimator;
  std::optional<mapping::MappingComponent> mapping;
  std::optional<frontend::FrontendComponent> frontend;
  std::optional<corridor::CorridorComponent> corridor;
  std::optional<nmpc::NmpcComponent> nmpc;
  std::vector<ComponentSlot> slots;
  slots.push_back({"sim", nullptr, [&](Bus& b) {
                     sim_slot.emplace(b, scenario, sim::SimComponentConfig{}, [&](const sim::Summary&) { bus.stop(); });
                   }, [&] { sim_slot.reset(); }});
  slots.push_back({"force_estimator", nullptr, [&](Bus& b) { estimator.emplace(b, fe); }, [&] { estimator.reset(); }});
  slots.push_back({"mapping", nullptr, [&](Bus& b) { mapping.emplace(b, mapping_cfg); }, [&] { mapping.reset(); }});
  if (!tracking)
    slots.push_back({"frontend", nullptr, [&](Bus& b) { frontend.emplace(b, frontend_cfg); }, [&] { frontend.reset(); }});
  slots.push_back({"corridor", nullptr, [&](Bus& b) { corridor.emplace(b, corridor_cfg); }, [&] { corridor.reset(); }});
  slots.push_back({"nmpc", nullptr,
                   [&](Bus& b) {
                     nmpc.emplace(b, nmpc_cfg);
                     if (spec.on_nmpc_qp) nmpc->set_qp_observer(spec.on_nmpc_qp);
                   },
                   [&] { nmpc.reset(); }});
  // Components go before their ComponentBus (a Bus outlives what is built on it), the last
  // built first, also when the trial throws.
  struct Teardown {
    std::vector<ComponentSlot>& slots;
    ~Teardown() {
      for (auto it = slots.rbegin(); it != slots.rend(); ++it)
        if (it->bus) it->stop();
    }
  } teardown{slots};
  for (ComponentSlot& slot : slots) slot.start(bus, spec.seed);
  const sim::SimComponent& sim = *sim_slot;

  TrialResult r;
  auto goal_pub = bus.advertise<msg::Goal>("goal");
  uint32_t goal_seq = 0;
  const auto publish_goal = [&](size_t i) {
    msg::Goal g;
    g.header(msgs::make_header(bus.now(), goal_seq++, "world"));
    g.id(static_cast<uint32_t>(i + 1));
    g.x(scenario.goals[i].x());
    g.y(scenario.goals[i].y());
    g.z(scenario.goals[i].z());
    // 0: the planner's own tolerance (0.15 m on the predicted end), inside the sim's
    // goal_tolerance_m (0.3 m on the true position) that decides success.
    g.tolerance(0.0);
    goal_pub.publish(g);
  };
  auto path_pub = bus.advertise<msg::ReferencePath>("reference_path");
  // Tracking mission: the whole reference, from now until 2 s after it stops moving.
  const auto publish_reference = [&] {
    const sim::EllipseReference& e = *scenario.reference;
    msg::ReferencePath path;
    path.header(msgs::make_header(bus.now(), 0, "world"));
    path.path_id(1);
    path.goal_id(0);
    path.reaches_goal(true);
    const double dt = frontend_cfg.frontend.reference_dt;
    path.dt(dt);
    path.nominal_force(msgs::to_msg(Eigen::Vector3d::Zero()));
    const TimeNs end = from_sec(e.start_s + e.duration_s() + 2.0);
    for (TimeNs t = bus.now(); t <= end; t += from_sec(dt)) {
      const sim::Setpoint sp = sim::ellipse_setpoint(e, t);
      msg::PathSample q;
      q.t_ns(t);
      q.position(msgs::to_msg(sp.position));
      q.velocity(msgs::to_msg(sp.velocity));
      q.acceleration(msgs::to_msg(sp.acceleration));
      q.yaw(sp.yaw);
      path.samples().push_back(q);
    }
    path_pub.publish(path);
  };
  // The reference holds still at the start until its start_s: given from the first map
  // on, the vehicle holds on it (corridor and nominal force included) instead of
  // drifting in the wind until the first goal time.
  if (tracking)
    bus.schedule_at(from_sec(kTrackingReferenceAt), publish_reference);
  else
    bus.schedule_at(from_sec(spec.first_goal_s), [&] { publish_goal(0); });
  bus.subscribe<msg::SimEvent>("sim_events", [&](const msg::SimEvent& e) {
    if (e.kind() == msg::SIM_GOAL_REACHED && e.goal_index() + 1 < scenario.goals.size())
      publish_goal(e.goal_index() + 1);
  });
  bus.subscribe<msg::PlannerStatus>("planner_status", [&](const msg::PlannerStatus& s) {
    if (s.state() == msg::PLANNER_REPLAN && s.previous() != msg::PLANNER_REPLAN) ++r.replans;
  });
  struct Counter {
    uint64_t base = 0, last = 0;
  };
  Counter counters[4];
  bus.subscribe<msg::NmpcStatus>("nmpc_status", [&](const msg::NmpcStatus& s) {
    r.nmpc_ms.push_back(s.cycle_ms());
    // Per-process counters: a restarted NMPC starts from 0 again.
    const bool restarted = s.corridor_fallbacks() < counters[0].last || s.brake_events() < counters[1].last ||
                           s.rejected_corridors() < counters[2].last || s.refused_forces() < counters[3].last;
    const uint64_t now_values[4] = {s.corridor_fallbacks(), s.brake_events(), s.rejected_corridors(),
                                    s.refused_forces()};
    int* totals[4] = {&r.corridor_fallbacks, &r.brake_events, &r.rejected_corridors, &r.refused_forces};
    for (int i = 0; i < 4; ++i) {
      if (restarted) counters[i].base += counters[i].last;
      counters[i].last = now_values[i];
      *totals[i] = static_cast<int>(counters[i].base + counters[i].last);
    }
    if (s.health() == msg::NMPC_FAILED && s.path_id() != 0) ++r.nmpc_failures;
    if (s.path_id() != 0 && s.health() != msg::NMPC_FAILED) {
      if (s.min_tube_share() < 1.0) ++r.reduced_tube_cycles;
      if (s.reason().rfind("corridor violation", 0) == 0) ++r.corridor_violation_cycles;
    }
    // A FAILED cycle did not solve (no odometry yet, e.g. before the estimator settles).
    if (s.path_id() != 0 && s.constraint_source() == msg::CONSTRAINT_NONE && !s.braking() &&
        s.health() != msg::NMPC_FAILED)
      ++r.unconstrained_cycles;
  });
  Eigen::Vector3d force_est = Eigen::Vector3d::Zero();
  bus.subscribe<msg::ExternalForce>("external_force", [&](const msg::ExternalForce& f) {
    if (f.valid()) force_est = msgs::to_eigen(f.force());
  });
  TimeNs next_trace = 0;
  const TimeNs trace_period = from_sec(spec.trace_period_s);
  // Tracking mission: distance to the reference at the same time, and the arrival at its
  // end point (within the sim's goal tolerance, in the second half of the run).
  double arrival_s = std::numeric_limits<double>::quiet_NaN();
  double window_cost = 0, window_ideal = 0, window_sq_error = 0, window_time = 0;
  TimeNs last_truth = -1;
  Eigen::Vector3d reference_now = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  bus.subscribe<msg::GroundTruth>("ground_truth", [&](const msg::GroundTruth& g) {
    const TimeNs t = g.header().stamp_ns();
    const double dt = last_truth < 0 ? 0.0 : to_sec(t - last_truth);
    last_truth = t;
    if (tracking) {
      const sim::EllipseReference& e = *scenario.reference;
      const Eigen::Vector3d p = msgs::to_eigen(g.position());
      const double ts = to_sec(t);
      const sim::Setpoint ref = sim::ellipse_setpoint(e, t);
      reference_now = ref.position;
      if (ts >= e.start_s && ts <= e.start_s + e.duration_s()) {
        const double err = (ref.position - p).norm();
        r.max_path_error_m = std::max(r.max_path_error_m, err);
        // Rectangle rule over the ground-truth samples (the sim's own cost integrates at
        // its physics rate).
        window_cost += msgs::to_eigen(g.commanded_acceleration()).squaredNorm() * dt;
        window_ideal += (ref.acceleration - msgs::to_eigen(g.external_force())).squaredNorm() * dt;
        window_sq_error += err * err * dt;
        window_time += dt;
      }
      const Eigen::Vector3d end = sim::ellipse_setpoint(e, from_sec(e.start_s + e.duration_s())).position;
      if (std::isnan(arrival_s) && ts >= e.start_s + 0.5 * e.duration_s() &&
          (p - end).norm() <= scenario.goal_tolerance_m)
        arrival_s = ts - e.start_s;
    }
    if (trace_period <= 0 || t < next_trace) return;
    next_trace = t + trace_period;
    TraceSample ts;
    ts.t_s = to_sec(t);
    ts.position = msgs::to_eigen(g.position());
    ts.velocity = msgs::to_eigen(g.velocity());
    ts.a_cmd = msgs::to_eigen(g.commanded_acceleration());
    ts.force_true = msgs::to_eigen(g.external_force());
    ts.force_est = force_est;
    ts.clearance_m = g.clearance();
    ts.reference = reference_now;
    {
      const auto& o = g.orientation();
      ts.yaw_rad = std::atan2(2.0 * (o.w() * o.z() + o.x() * o.y()), 1.0 - 2.0 * (o.y() * o.y() + o.z() * o.z()));
    }
    r.trace.push_back(ts);
  });
  FaultInjector injector(bus, spec.fault, &slots, spec.seed);
  if (spec.on_bus) spec.on_bus(bus);

  // A margin past the time limit: the sim ends the run itself at its limit.
  const TimeNs end = from_sec(scenario.time_limit_s + 1.0);
  // Paced runs step 50 ms at a time so a watcher sees smooth progress.
  const TimeNs chunk = spec.realtime_factor > 0 ? from_sec(0.05) : kNsPerSec;
  const auto pace0 = std::chrono::steady_clock::now();
  while (!sim.finished() && bus.now() < end) {
    bus.run_until(std::min(end, bus.now() + chunk));
    if (spec.realtime_factor > 0)
      std::this_thread::sleep_until(pace0 + std::chrono::duration<double>(to_sec(bus.now()) / spec.realtime_factor));
  }

  const sim::Summary s = sim.simulator().summary();
  r.collision = s.collision;
  r.end_reason = s.end_reason;
  if (tracking) {
    // No collision over the run, and the end of the reference reached.
    r.success = s.success && std::isfinite(arrival_s);
    r.traj_time_s = arrival_s;
  } else {
    r.success = s.success;
    r.traj_time_s = std::isfinite(s.time_to_goal_s) ? s.time_to_goal_s - spec.first_goal_s
                                                    : std::numeric_limits<double>::quiet_NaN();
  }
  r.control_cost = s.control_cost;
  if (tracking && window_time > 0) {
    r.window_control_cost = window_cost;
    r.window_ideal_cost = window_ideal;
    r.rms_path_error_m = std::sqrt(window_sq_error / window_time);
    r.window_s = window_time;
  }
  r.min_clearance_m = s.min_clearance_m;
  r.sim_time_s = s.sim_time_s;
  r.summary_json = s.to_json();
  for (const ComponentSlot& slot : slots)
    if (slot.bus) r.lost_deliveries += static_cast<int64_t>(slot.bus->dropped());
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace

TrialResult run_trial(const TrialSpec& spec) {
  // On the caller's thread: a trial gives the same flight whatever ran before it there
  // (ClosedLoop.ATrialFliesTheSameWhateverRanBeforeItOnTheSameThread). An earlier
  // divergence that a fresh thread per trial hid was the QP workspace read before it was
  // written (tests/nmpc/qp_heap_test.cpp).
  return run_trial_here(spec);
}

}  // namespace gust::closed_loop
