#include <gtest/gtest.h>

#include <filesystem>

#include "gust/sim/scenario.hpp"

namespace gust::sim {
namespace {

const std::string kDir = std::string(GUST_SOURCE_DIR) + "/config/scenarios";

std::string error_of(const std::string& yaml) {
  try {
    load_scenario_string(yaml, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const std::string kBase = "name: t\nworld: {min: [-10, -10, -1], max: [10, 10, 5]}\n";

TEST(Scenario, EveryShippedFileLoads) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(kDir)) {
    if (f.path().extension() != ".yaml") continue;
    SCOPED_TRACE(f.path().string());
    const Scenario s = load_scenario_file(f.path().string());
    EXPECT_EQ(s.name, f.path().stem().string());
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(Scenario, ShippedFilesHaveTheDocumentedContents) {
  const Scenario h = load_scenario_file(kDir + "/hover.yaml");
  EXPECT_EQ(h.start_position, Eigen::Vector3d(0, 0, 1.2));
  EXPECT_DOUBLE_EQ(h.time_limit_s, 20.0);
  EXPECT_TRUE(h.forces.zones.empty());

  Scenario w = load_scenario_file(kDir + "/wind_corridor.yaml");
  ASSERT_EQ(w.goals.size(), 1u);
  const double d = (w.goals[0] - w.start_position).norm();
  EXPECT_GE(d, 15.0);
  EXPECT_LE(d, 20.0);
  ForceZone* z = find_zone(&w, "wind");
  ASSERT_NE(z, nullptr);
  EXPECT_GT(z->force.y(), 0.0);
  // The zone lies across the way: the straight line start -> goal crosses it.
  EXPECT_LT(z->min.x(), 9.0);
  EXPECT_GT(z->max.x(), 9.0);

  const Scenario f = load_scenario_file(kDir + "/forest_wind.yaml");
  EXPECT_EQ(f.forest_trees, 60);
  EXPECT_EQ(f.forces.zones.size(), 1u);

  const Scenario e = load_scenario_file(kDir + "/tracking_ellipse.yaml");
  ASSERT_TRUE(e.reference.has_value());
  EXPECT_DOUBLE_EQ(e.forces.zones[0].force.y(), 1.5);
  // The start is where the reference starts.
  EXPECT_LT((ellipse_setpoint(*e.reference, 0).position - e.start_position).norm(), 1e-9);

  const Scenario p = load_scenario_file(kDir + "/payload.yaml");
  EXPECT_DOUBLE_EQ(p.vehicle.mass_kg, 1.13);
  EXPECT_NEAR(p.forces.payload.mass_kg * kGravity / p.vehicle.mass_kg, 1.65, 0.005);
}

TEST(Scenario, DefaultsAndParsedValues) {
  const Scenario s = load_scenario_string(kBase + R"(
seed: 42
obstacles:
  - {type: box, min: [2, 2, 0], max: [3, 4, 2]}
  - {type: cylinder, center: [-3, 1], radius: 0.4, z_max: 3}
  - {type: wall, from: [0, -5], to: [4, -5], thickness: 0.2, height: 2.5}
forces:
  zones: [{name: a, min: [0, 0, 0], max: [1, 1, 1], force: [1, 2, 3], ramp_s: 2, gust: {turbulence_sigma: [0.1, 0.1, 0]}}]
  wind: {force: [0.1, 0, 0]}
sensors: {imu: {accel_noise_sigma: 0.1}}
)", "ok.yaml");
  EXPECT_EQ(s.seed, 42u);
  ASSERT_EQ(s.world.boxes.size(), 2u);
  EXPECT_EQ(s.world.boxes[0].center, Eigen::Vector3d(2.5, 3, 1));
  EXPECT_EQ(s.world.boxes[0].half_extents, Eigen::Vector3d(0.5, 1, 1));
  // Wall from (0,-5) to (4,-5): a 4 x 0.2 x 2.5 box along x.
  EXPECT_EQ(s.world.boxes[1].center, Eigen::Vector3d(2, -5, 1.25));
  EXPECT_EQ(s.world.boxes[1].half_extents, Eigen::Vector3d(2, 0.1, 1.25));
  EXPECT_DOUBLE_EQ(s.world.boxes[1].yaw, 0.0);
  ASSERT_EQ(s.world.cylinders.size(), 1u);
  EXPECT_DOUBLE_EQ(s.world.cylinders[0].z_min, 0.0);
  EXPECT_DOUBLE_EQ(s.forces.zones[0].ramp_s, 2.0);
  EXPECT_EQ(s.forces.wind_force, Eigen::Vector3d(0.1, 0, 0));
  // Per-sample sigma 0.1 at 400 Hz = density 0.005.
  EXPECT_NEAR(s.sensors.imu.accel_noise_density, 0.005, 1e-12);
  EXPECT_DOUBLE_EQ(s.vehicle.mass_kg, 0.745);
  EXPECT_EQ(s.sensors.depth.camera.width, 160);
  EXPECT_EQ(s.sensors.depth.camera.height, 120);
  EXPECT_DOUBLE_EQ(s.physics.rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(s.goal_tolerance_m, 0.3);
}

TEST(Scenario, InvalidFilesAreRejectedNamingTheKey) {
  struct Case {
    std::string yaml, expect;
  };
  const std::vector<Case> cases = {
      {kBase + "colour: red\n", "unknown key 'colour'"},
      {kBase + "time_limit_s: 30\ntime_limit_s: -1\n", "bad.yaml: duplicate key 'time_limit_s' at line 4 (first at line 3)"},
      {kBase + "vehicle: {mass: 1}\n", "unknown key 'vehicle.mass'"},
      {kBase + "obstacles: [{type: cylinder, center: [0, 5], radius: -1, z_max: 2}]\n",
       "key 'obstacles[0].radius': expected a value > 0"},
      {kBase + "obstacles: [{type: cone}]\n", "key 'obstacles[0].type': expected one of: box, cylinder, wall"},
      {kBase + "obstacles: [{type: box, min: [1, 1, 0], max: [2, 0, 1]}]\n", "key 'obstacles[0].max': must be > min"},
      {"name: t\nworld: {min: [0, 0, 0], max: [10, -1, 5]}\n", "key 'world.max': must be > world.min"},
      {kBase + "time_limit_s: soon\n", "key 'time_limit_s': expected a finite number, got 'soon'"},
      {kBase + "start: {position: [0, 0]}\n", "key 'start.position': expected a list of 3"},
      {kBase + "obstacles: [{type: cylinder, center: [0, 0, 1], radius: 1, z_max: 2}]\n",
       "key 'obstacles[0].center': expected a list of 2"},
      {"world: {min: [-1, -1, -1], max: [1, 1, 1]}\n", "key 'name': required key is missing"},
      {kBase + "forces: {zones: [{name: a, min: [0, 0, 0], max: [1, 1, 1], force: [0, 1, 0]},"
               " {name: a, min: [0, 0, 0], max: [1, 1, 1], force: [0, 1, 0]}]}\n",
       "key 'forces.zones[1].name': duplicate zone name"},
      {kBase + "forces: {zones: [{name: a, min: [0, 0, 0], max: [1, 1, 1], force: [0, 1, 0], ramp_s: -1}]}\n",
       "key 'forces.zones[0].ramp_s'"},
      {kBase + "forest: {count: 5, radius_min_m: 0.5, radius_max_m: 0.2}\n", "key 'forest.radius_max_m': must be >= radius_min_m"},
      {kBase + "forest: {count: 500, region_min: [0, 0], region_max: [3, 3]}\n", "key 'forest.count': could place only"},
      {kBase + "physics: {rate_hz: 200}\n", "key 'physics.rate_hz'"},
      {kBase + "sensors: {imu: {accel_noise_sigma: 0.1, accel_noise_density: 0.004}}\n",
       "key 'sensors.imu.accel_noise_sigma': give either"},
      {kBase + "sensors: {depth: {range_min_m: 3, range_max_m: 2}}\n", "key 'sensors.depth.range_max_m'"},
      {kBase + "autopilot: {kp: [1, 0, 1]}\n", "key 'autopilot.kp': expected components > 0"},
      {kBase + "autopilot: {observer: maybe}\n", "key 'autopilot.observer': expected a boolean"},
      {kBase + "autopilot: {hold_timeout_s: 4}\n",
       "key 'autopilot.hold_timeout_s': moved to gust_sim's config: setpoint_guard.setpoint_timeout_s"},
      {kBase + "autopilot: {max_extrapolation_s: 0}\n", "key 'autopilot.max_extrapolation_s'"},
      {kBase + "vehicle: {mass_kg: 3}\n", "key 'vehicle.rotor_speed_max': the rotors' maximum thrust"},
      {kBase + "start: {position: [0, 0, 0.05]}\n", "key 'start.position': the body ellipsoid there touches the ground"},
      {kBase + "obstacles: [{type: box, min: [4, -1, 0], max: [6, 1, 3]}]\ngoals: [{position: [5, 0, 1]}]\n",
       "key 'goals[0].position': the body ellipsoid there touches obstacle #0"},
      {kBase + "goals: [{position: [50, 0, 1]}]\n", "key 'goals[0].position': is outside the world bounds"},
      {kBase + "reference: {type: ellipse, center: [0, 0, 1], semi_axes: [2, 0], speed: 1}\n",
       "key 'reference.semi_axes': both semi-axes must be > 0"},
      {kBase + "seed: -3\n", "key 'seed'"},
  };
  for (const auto& c : cases) {
    const std::string e = error_of(c.yaml);
    EXPECT_NE(e.find("bad.yaml"), std::string::npos) << c.yaml << " -> " << e;
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.yaml << "\n  -> '" << e << "'\n  wanted '" << c.expect << "'";
  }
}

TEST(Scenario, SeedDrivesTheForest) {
  const Scenario a = load_scenario_file(kDir + "/forest_wind.yaml");
  const Scenario b = load_scenario_file(kDir + "/forest_wind.yaml");
  const Scenario c = load_scenario_file(kDir + "/forest_wind.yaml", 99);
  ASSERT_EQ(a.world.cylinders.size(), 60u);
  ASSERT_EQ(c.world.cylinders.size(), 60u);
  int same_ab = 0, same_ac = 0;
  for (size_t i = 0; i < 60; ++i) {
    same_ab += a.world.cylinders[i].center == b.world.cylinders[i].center;
    same_ac += a.world.cylinders[i].center == c.world.cylinders[i].center;
  }
  EXPECT_EQ(same_ab, 60);
  EXPECT_EQ(same_ac, 0);
  EXPECT_EQ(c.seed, 99u);
}

TEST(Scenario, ForestRespectsGapsKeepOutAndRegion) {
  ForestParams p;
  p.count = 40;
  p.region_min = {0, -5};
  p.region_max = {20, 5};
  p.min_gap_m = 1.2;
  p.keep_out_m = 2.0;
  const std::vector<Eigen::Vector3d> keep = {{0, 0, 1}, {20, 0, 1}};
  const auto trees = generate_forest(p, 5, keep);
  ASSERT_EQ(trees.size(), 40u);
  for (size_t i = 0; i < trees.size(); ++i) {
    const auto& t = trees[i];
    EXPECT_GE(t.radius, p.radius_min_m);
    EXPECT_LE(t.radius, p.radius_max_m);
    EXPECT_TRUE(t.center.x() >= 0 && t.center.x() <= 20 && t.center.y() >= -5 && t.center.y() <= 5);
    EXPECT_DOUBLE_EQ(t.z_max - t.z_min, p.height_m);
    for (const auto& k : keep) EXPECT_GE((k.head<2>() - t.center).norm() - t.radius, 2.0 - 1e-12);
    for (size_t j = 0; j < i; ++j)
      EXPECT_GE((trees[j].center - t.center).norm() - t.radius - trees[j].radius, 1.2 - 1e-12);
  }
}

// A region too small for the count (found by fuzzing: 70 trees with 3 m gaps took 0.4 s,
// and 10000 would have taken hours): the search stops once the region is full, and the
// loader names the shortfall. Many trees in a large region are placed with the gaps kept.
TEST(Scenario, AFullForestRegionStopsTheSearch) {
  ForestParams full;
  full.count = 10000;
  full.region_min = {0, 0};
  full.region_max = {20, 20};
  full.min_gap_m = 3.0;
  const auto few = generate_forest(full, 1, {});
  EXPECT_GT(few.size(), 10u);
  EXPECT_LT(few.size(), 80u);  // (20 + 3.6)^2 / (3.6^2 sqrt(3) / 2) ~ 50 at the densest packing
  for (size_t i = 0; i < few.size(); ++i)  // packed to the limit: every neighbour bin mattered
    for (size_t j = 0; j < i; ++j)
      ASSERT_GE((few[j].center - few[i].center).norm() - few[i].radius - few[j].radius, 3.0 - 1e-12);
  ForestParams many = full;
  many.count = 3000;
  many.region_max = {400, 400};
  many.min_gap_m = 1.0;
  const auto trees = generate_forest(many, 2, {});
  ASSERT_EQ(trees.size(), 3000u);
  // The gaps hold between every pair (a bin search must not miss a neighbour).
  for (size_t i = 0; i < trees.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      ASSERT_GE((trees[j].center - trees[i].center).norm() - trees[i].radius - trees[j].radius, 1.0 - 1e-12);
}

TEST(Scenario, EllipseReferenceIsConsistent) {
  EllipseReference e;
  e.center = {1, 2, 1.5};
  e.semi_axis_x = 4;
  e.semi_axis_y = 2.5;
  e.speed = 1.5;
  e.laps = 1;
  const double total = e.duration_s();
  // Perimeter (Ramanujan) 20.69 m / 1.5 m/s + ramp 2 s.
  EXPECT_NEAR(total, 20.69 / 1.5 + 2.0, 0.05);
  const double h = 1e-4;
  double mean_speed = 0;
  int n = 0;
  for (double t = e.start_s + 0.01; t < e.start_s + total - 0.01; t += 0.37) {
    const Setpoint a = ellipse_setpoint(e, from_sec(t - h)), b = ellipse_setpoint(e, from_sec(t + h)),
                   m = ellipse_setpoint(e, from_sec(t));
    // v and a are the time derivatives of p and v.
    EXPECT_NEAR(((b.position - a.position) / (2 * h) - m.velocity).norm(), 0.0, 1e-5) << t;
    EXPECT_NEAR(((b.velocity - a.velocity) / (2 * h) - m.acceleration).norm(), 0.0, 1e-4) << t;
    EXPECT_NEAR(wrap_angle(b.yaw - a.yaw) / (2 * h), m.yaw_rate, 1e-4) << t;
    EXPECT_NEAR(m.position.z(), 1.5, 1e-12);
    if (t > e.start_s + e.ramp_s && t < e.start_s + total - e.ramp_s) {
      mean_speed += m.velocity.norm();
      ++n;
    }
  }
  EXPECT_NEAR(mean_speed / n, 1.5, 0.1);
  // At rest at both ends, back at the start point after the lap.
  const Setpoint end = ellipse_setpoint(e, from_sec(e.start_s + total + 1));
  EXPECT_LT((end.position - Eigen::Vector3d(5, 2, 1.5)).norm(), 1e-9);
  EXPECT_EQ(end.velocity, Eigen::Vector3d::Zero());
  EXPECT_EQ(ellipse_setpoint(e, 0).velocity, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace gust::sim
