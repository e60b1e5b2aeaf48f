// A simulation scenario: world, forces, vehicle, autopilot, sensors, mission. Loaded from
// YAML (config/scenarios/*.yaml) with the strict ConfigNode rules: unknown keys, wrong
// types and invalid values throw gust::ConfigError naming the file and the key.
//
// Top-level keys (all sections optional unless noted; units in the key names or SI):
//   name (required), seed, time_limit_s, goal_tolerance_m,
//   world {min, max, ground}, obstacles [{type: box|cylinder|wall, ...}], forest {...},
//   forces {zones [...], wind {force, gust}, payload {mass_kg, force}},
//   start {position, yaw_deg}, goals [{position}], vehicle {...}, vehicle_model {...},
//   autopilot {...},
//   sensors {imu, rotor_speeds, pose, depth, ground_truth}, physics {rate_hz},
//   reference {type: ellipse, center, semi_axes, speed, ramp_s, laps, start_s}.
// The field names of the structs below are the keys; config/scenarios/*.yaml show them all.
//
// Seeds: one scenario seed drives everything random (forest layout, every sensor's
// noise, gust turbulence) through derive_seed(). `seed_override` replaces the scenario
// seed and any forest seed, so a bench can run trials with different forests and noise.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gust/core/config.hpp"
#include "gust/core/time.hpp"
#include "gust/sim/autopilot.hpp"
#include "gust/sim/force_field.hpp"
#include "gust/sim/quadrotor.hpp"
#include "gust/sim/sensors.hpp"
#include "gust/sim/world.hpp"

namespace gust::sim {

// Random vertical cylinders ("trees") standing on z = base_z, placed uniformly in the xy
// region with surface-to-surface gap >= min_gap_m and at least keep_out_m between a tree's
// surface and the start / every goal (xy). Placement by rejection sampling.
struct ForestParams {
  int count = 0;
  double radius_min_m = 0.15;
  double radius_max_m = 0.3;
  double height_m = 5.0;
  double base_z_m = 0.0;
  Eigen::Vector2d region_min{0.0, -5.0};
  Eigen::Vector2d region_max{20.0, 5.0};
  double min_gap_m = 1.0;
  double keep_out_m = 1.5;
  std::optional<uint64_t> seed;  // default: the scenario seed
};

// Elliptical reference path (Table I of the paper): counter-clockwise from
// center + (a, 0, 0), angular rate ramped linearly from 0 over ramp_s at the start and
// back to 0 over ramp_s at the end; `speed` is the mean speed along the ellipse.
struct EllipseReference {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, world
  double semi_axis_x = 4.0;                          // a, m
  double semi_axis_y = 2.5;                          // b, m
  double speed = 1.5;                                // m/s, mean
  double ramp_s = 2.0;                               // s
  int laps = 1;
  double start_s = 1.0;  // sim time at which the reference starts moving
  // Time the whole reference takes from start_s, s.
  double duration_s() const;
};
// The reference at sim time t: p, v, a, yaw along the velocity, yaw rate; stamp = t.
Setpoint ellipse_setpoint(const EllipseReference& e, TimeNs t);

struct PhysicsParams {
  double rate_hz = 1000.0;  // fixed RK4 step, >= 500 Hz
};

struct Scenario {
  std::string name;
  std::string origin;  // file it came from, for messages
  uint64_t seed = 0;
  double time_limit_s = 60.0;
  double goal_tolerance_m = 0.3;

  WorldSpec world;      // forest trees already expanded into world.cylinders
  ForestParams forest;  // as configured (count 0: no forest)
  int forest_trees = 0; // how many of world.cylinders (the last ones) are trees
  ForceFieldSpec forces;

  Eigen::Vector3d start_position{0.0, 0.0, 1.2};  // m, world
  double start_yaw = 0.0;                         // rad (file: start.yaw_deg)
  std::vector<Eigen::Vector3d> goals;             // m, world, visited in order

  VehicleParams vehicle;  // the vehicle that flies (physics)
  // What the autonomy stack and the autopilot believe of it (section `vehicle_model`: the
  // same keys as `vehicle`, each defaulting to the vehicle's value). A vehicle that differs
  // from its model (thrust coefficient, rotor drag, mass) is flown by an autopilot mixing
  // with the model and an estimator configured with it; motor time constants and sensor
  // latency / noise differ through `vehicle` and `sensors` alone.
  VehicleParams model;
  AutopilotParams autopilot;
  SensorParams sensors;
  PhysicsParams physics;
  std::optional<EllipseReference> reference;
};

// Reads every key of `root`; does not call root.finish() (the caller may embed a scenario).
Scenario load_scenario(const ConfigNode& root, std::optional<uint64_t> seed_override = {});
// Load, then root.finish(): unknown keys are rejected.
Scenario load_scenario_file(const std::string& path, std::optional<uint64_t> seed_override = {});
Scenario load_scenario_string(const std::string& yaml, const std::string& origin,
                              std::optional<uint64_t> seed_override = {});

// Places the forest; returns fewer than params.count trees only when the region is too
// crowded for the gaps (the loader turns that into a ConfigError).
std::vector<Cylinder> generate_forest(const ForestParams& params, uint64_t seed,
                                      const std::vector<Eigen::Vector3d>& keep_out_points);

// The zone called `name`, or nullptr (for benches that override a zone's force).
ForceZone* find_zone(Scenario* scenario, const std::string& name);

}  // namespace gust::sim
