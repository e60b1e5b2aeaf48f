#include "gust/closed_loop/trial.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <thread>

#include "gust/core/config.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/corridor/corridor_component.hpp"
#include "gust/force_estimator/force_estimator_component.hpp"
#include "gust/frontend/frontend_component.hpp"
#include "gust/mapping/mapping_component.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/nmpc/nmpc_component.hpp"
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

}  // namespace

namespace {

TrialResult run_trial_here(const TrialSpec& spec) {
  const auto wall0 = std::chrono::steady_clock::now();
  sim::Scenario scenario = sim::load_scenario_file(spec.scenario_file, spec.seed);
  if (spec.zone_force) {
    sim::ForceZone* zone = sim::find_zone(&scenario, spec.zone_name);
    if (!zone)
      throw ConfigError(spec.scenario_file + ": no force zone named '" + spec.zone_name + "' to set the force of");
    zone->force = *spec.zone_force;
  }
  if (scenario.goals.empty()) throw ConfigError(spec.scenario_file + ": the closed loop needs at least one goal");
  const bool aware = spec.method == Method::kProposed;
  scenario.autopilot.observer = spec.method == Method::kUnawareObserver;

  auto fe = load_component_config<force_estimator::ForceEstimatorComponentConfig>(spec.config_dir, "force_estimator");
  // The estimator models the vehicle that flies (the sim's nominal parameters).
  fe.estimator.mass_kg = scenario.vehicle.mass_kg;
  fe.estimator.thrust_coefficient = scenario.vehicle.thrust_coefficient;
  fe.estimator.drag_coefficient = scenario.vehicle.drag_coefficient;
  // Lockstep trials are reproducible: bound the solve by iterations only, not wall time.
  fe.estimator.max_solve_time_s = 10.0;
  auto mapping_cfg = load_component_config<mapping::MappingComponentConfig>(spec.config_dir, "mapping");
  auto frontend_cfg = load_component_config<frontend::FrontendComponentConfig>(spec.config_dir, "frontend");
  auto corridor_cfg = load_component_config<corridor::CorridorComponentConfig>(spec.config_dir, "corridor");
  auto nmpc_cfg = load_component_config<nmpc::NmpcComponentConfig>(spec.config_dir, "nmpc");
  // Reproducible trials: no decision may depend on wall time, so searches are bounded by
  // their expansion cap (max_expansions) and slow NMPC cycles are not reported DEGRADED.
  frontend_cfg.frontend.search.time_budget_ms = 60'000.0;
  nmpc_cfg.cycle_budget_ms = 1000.0;
  frontend_cfg.use_force_estimate = aware;
  nmpc_cfg.use_force_estimate = aware;
  if (!aware) {
    // No reachable-set growth: the corridor holds the bare body ellipsoid.
    nmpc_cfg.nmpc.frs.disturbance_bound = 0.0;
    nmpc_cfg.nmpc.frs.initial_radius = 0.0;
  }

  LockstepBus bus;
  sim::SimComponent sim(bus, scenario, sim::SimComponentConfig{}, [&](const sim::Summary&) { bus.stop(); });
  force_estimator::ForceEstimatorComponent estimator(bus, fe);
  mapping::MappingComponent mapping(bus, mapping_cfg);
  frontend::FrontendComponent frontend(bus, frontend_cfg);
  corridor::CorridorComponent corridor(bus, corridor_cfg);
  nmpc::NmpcComponent nmpc(bus, nmpc_cfg);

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
  bus.schedule_at(from_sec(spec.first_goal_s), [&] { publish_goal(0); });
  bus.subscribe<msg::SimEvent>("sim_events", [&](const msg::SimEvent& e) {
    if (e.kind() == msg::SIM_GOAL_REACHED && e.goal_index() + 1 < scenario.goals.size())
      publish_goal(e.goal_index() + 1);
  });
  bus.subscribe<msg::PlannerStatus>("planner_status", [&](const msg::PlannerStatus& s) {
    if (s.state() == msg::PLANNER_REPLAN && s.previous() != msg::PLANNER_REPLAN) ++r.replans;
  });
  bus.subscribe<msg::NmpcStatus>("nmpc_status", [&](const msg::NmpcStatus& s) { r.nmpc_ms.push_back(s.cycle_ms()); });

  // A margin past the time limit: the sim ends the run itself at its limit.
  const TimeNs end = from_sec(scenario.time_limit_s + 1.0);
  while (!sim.finished() && bus.now() < end) bus.run_until(std::min(end, bus.now() + kNsPerSec));

  const sim::Summary s = sim.simulator().summary();
  r.success = s.success;
  r.collision = s.collision;
  r.end_reason = s.end_reason;
  r.traj_time_s = std::isfinite(s.time_to_goal_s) ? s.time_to_goal_s - spec.first_goal_s
                                                  : std::numeric_limits<double>::quiet_NaN();
  r.control_cost = s.control_cost;
  r.min_clearance_m = s.min_clearance_m;
  r.sim_time_s = s.sim_time_s;
  r.summary_json = s.to_json();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace

TrialResult run_trial(const TrialSpec& spec) {
  // Each trial on a thread of its own: trials run one after another on one thread were
  // seen to diverge from the same trial run first (per-thread state in a dependency, not
  // yet pinned down); a fresh thread makes a trial's result independent of what ran before.
  std::optional<TrialResult> result;
  std::exception_ptr error;
  std::thread t([&] {
    try {
      result = run_trial_here(spec);
    } catch (...) {
      error = std::current_exception();
    }
  });
  t.join();
  if (error) std::rethrow_exception(error);
  return *result;
}

}  // namespace gust::closed_loop
