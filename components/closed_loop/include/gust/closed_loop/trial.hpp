// One closed-loop trial: the whole stack (sim, force estimator, mapping, front-end,
// corridor, NMPC) as components on one LockstepBus, deterministic for a seed, as fast as
// the CPU allows. gust_bench runs grids of trials; the closed-loop tests run single ones.
//
// Reproducible: every wall-time cap that could change a decision (estimator solve cap,
// search time budget, NMPC cycle budget) is lifted; iteration / expansion caps bound the
// work instead. Same spec -> the same flight, on a quiet or a loaded machine.
//
// The mission is the scenario's goals, published on `goal` one after another (the first
// at `first_goal_s`, each next one when the sim reports the previous reached). The trial
// ends when the sim ends (all goals, collision, landing, time limit).
//
// A scenario without goals but with a `reference:` (tracking_ellipse, the paper's Table
// I) is a tracking mission: no front-end; at 0.2 s the whole reference is
// published on `reference_path` as a known global path (as the paper gives every MPC),
// and corridor + NMPC fly it. Success: no collision until the time limit and the
// reference's end point reached; traj_time_s = reference start -> that arrival.
//
// Every component runs on a ComponentBus of its own (component_bus.hpp) over the trial's
// LockstepBus, so a fault plan can lose, delay, freeze or restart it.
//
// The front-end's geofence is the scenario's world box shrunk by 0.5 m (above the ground):
// the flying area a user would configure.
//
// Methods are config presets of the same code (the paper's Table II):
//   proposed           everything on.
//   unaware            the estimator still runs (odometry), but front-end and NMPC ignore
//                      external_force (b_ext = 0) and the NMPC does not grow the body
//                      ellipsoid by the disturbance's reachable set.
//   unaware+observer   unaware, plus the autopilot's disturbance-observer feedforward.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <limits>
#include <string>
#include <vector>

#include "gust/closed_loop/fault_plan.hpp"
#include "gust/nmpc/nmpc_component.hpp"

namespace gust {
class Bus;
}

namespace gust::closed_loop {

enum class Method { kProposed, kUnaware, kUnawareObserver };
const char* to_string(Method m);
// "proposed" | "unaware" | "unaware+observer"; nullopt otherwise.
std::optional<Method> parse_method(const std::string& name);

struct TrialSpec {
  std::string scenario_file;                   // config/scenarios/*.yaml
  Method method = Method::kProposed;
  std::optional<Eigen::Vector3d> zone_force;   // m/s^2: overrides the force of zone `zone_name`
  std::string zone_name = "wind";
  uint64_t seed = 1;                           // scenario seed override (forest, noise)
  std::string config_dir = "config";           // component YAML files (<name>.yaml)
  double first_goal_s = 1.0;                   // s, estimator and map settle first
  double trace_period_s = 0.1;                 // s, TrialResult::trace sampling (0: no trace)
  // Called once every component is on the bus, before the first step: attach observers
  // (e.g. a viewer) that live as long as the caller keeps them. Runs on the trial thread.
  std::function<void(Bus&)> on_bus;
  // Called after every NMPC solve with the QP solved, its solution and the summary
  // (NmpcComponent::set_qp_observer; re-set on a restart). Runs on the trial thread.
  nmpc::NmpcComponent::QpObserver on_nmpc_qp;
  // A hostile or broken peer on the bus during the flight (fault_plan.hpp).
  std::optional<FaultSpec> fault;
  // > 0: sim time advances at most this many times wall time (for watching a trial live);
  // 0: as fast as the CPU allows.
  double realtime_factor = 0.0;
};

// One trace sample (ground truth and the estimate at the same sim time).
struct TraceSample {
  double t_s = 0.0;                      // sim time
  Eigen::Vector3d position{0, 0, 0};     // m, world, true
  Eigen::Vector3d velocity{0, 0, 0};     // m/s, world, true
  Eigen::Vector3d a_cmd{0, 0, 0};        // m/s^2, world, the autopilot's commanded acceleration
  Eigen::Vector3d force_true{0, 0, 0};   // m/s^2, world, mass-normalised
  Eigen::Vector3d force_est{0, 0, 0};    // m/s^2, world, the latest external_force (0 before)
  double clearance_m = 0.0;              // body ellipsoid to the nearest obstacle
  double yaw_rad = 0.0;                  // true heading (the depth camera looks along it)
  // m, world: the tracking mission's reference at t_s (NaN without one)
  Eigen::Vector3d reference = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

struct TrialResult {
  bool success = false;            // sim: every goal reached without collision
  bool collision = false;
  std::string end_reason;          // sim summary's
  double traj_time_s = 0.0;        // s, first goal published -> last goal reached (NaN if not)
  double max_path_error_m = 0.0;   // tracking mission: max |p - reference(t)| while it moves
  double control_cost = 0.0;       // integral |a_cmd|^2 dt, m^2/s^3 (sim)
  // Tracking mission, over the reference's motion window [start_s, start_s + duration]
  // only (the paper's measure; NaN without a reference): integral |a_cmd|^2 dt, the same
  // integral for flying the reference exactly in the force the vehicle met (|a_ref - f|^2:
  // what holding the path costs), the RMS distance to the reference, the window (s).
  double window_control_cost = std::numeric_limits<double>::quiet_NaN();
  double window_ideal_cost = std::numeric_limits<double>::quiet_NaN();
  double rms_path_error_m = std::numeric_limits<double>::quiet_NaN();
  double window_s = std::numeric_limits<double>::quiet_NaN();
  double min_clearance_m = 0.0;    // body ellipsoid to obstacles, whole run (sim)
  int replans = 0;                 // planner_status transitions into REPLAN
  // Never unconstrained (nmpc_status): cycles flown inside an earlier corridor's polytopes,
  // brakes to a hold for want of a valid corridor, cycles with no constraint at all while
  // following a path (0 is the rule), refused corridors and forces, failed solves.
  int corridor_fallbacks = 0;
  int brake_events = 0;
  int unconstrained_cycles = 0;
  int rejected_corridors = 0;
  int refused_forces = 0;
  // nmpc_status cycles whose solve kept less than the full reachable-set margin on some
  // stage (min_tube_share < 1: the polytope too narrow for the safe ellipsoid), and those
  // whose worst corridor violation exceeded the solver's usable_violation (not usable).
  int reduced_tube_cycles = 0;
  int corridor_violation_cycles = 0;
  int nmpc_failures = 0;
  int64_t lost_deliveries = 0;     // a loss fault's dropped deliveries (components alive at the end)
  std::vector<double> nmpc_ms;     // nmpc_status.cycle_ms of every solve
  double sim_time_s = 0.0;
  double wall_s = 0.0;
  std::string summary_json;        // the sim's summary
  std::vector<TraceSample> trace;  // every trace_period_s of sim time
};

// Throws ConfigError / std::invalid_argument on a bad scenario, config or zone name.
TrialResult run_trial(const TrialSpec& spec);

}  // namespace gust::closed_loop
