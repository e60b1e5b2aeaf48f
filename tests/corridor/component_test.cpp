// CorridorComponent on a LockstepBus with maps from a real MapBuilder: a corridor through
// free space (covering, safe against every occupied voxel centre, overlapping), rebuilds
// only when a new map blocks it, a path through an obstacle, bad messages.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gust/core/lockstep_bus.hpp"
#include "gust/corridor/corridor_component.hpp"
#include "gust/mapping/map_builder.hpp"
#include "safety.hpp"

namespace gust::corridor {
namespace {

using mapping::MapBuilder;
using mapping::MapBuilderConfig;
using mapping::OccupancyView;

const Eigen::Vector3d kSensor(0.0, 0.0, 1.0);

// A vertical pillar of radius 0.15 m at (x, y), z in [0, 2]: surface points (world).
void add_pillar(double x, double y, std::vector<Eigen::Vector3d>* world) {
  for (double z = 0.0; z <= 2.0; z += 0.05)
    for (int a = 0; a < 24; ++a) {
      const double t = 2.0 * M_PI * a / 24;
      world->emplace_back(x + 0.15 * std::cos(t), y + 0.15 * std::sin(t), z);
    }
}

// One scan of `world` points from kSensor (identity orientation) into a fresh map.
msg::OccupancyMap make_map(const std::vector<Eigen::Vector3d>& world, TimeNs stamp) {
  MapBuilder builder{MapBuilderConfig{}};
  std::vector<Eigen::Vector3f> sensor;
  for (const auto& p : world) sensor.push_back((p - kSensor).cast<float>());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = kSensor;
  EXPECT_TRUE(builder.insert(sensor, pose, stamp).accepted);
  const mapping::MapSnapshot s = builder.serialize_window(kSensor);
  msg::OccupancyMap m;
  m.header(msgs::make_header(s.stamp, 0, "world"));
  m.revision(s.revision + static_cast<uint64_t>(stamp));  // distinct per map
  m.resolution(s.resolution);
  m.min_bound(msgs::to_msg(s.min_bound));
  m.max_bound(msgs::to_msg(s.max_bound));
  m.center(msgs::to_msg(s.center));
  m.octomap_binary(s.octomap_binary);
  return m;
}

std::vector<Eigen::Vector3d> occupied_centres(const msg::OccupancyMap& m) {
  const auto view = OccupancyView::parse(std::span<const uint8_t>(m.octomap_binary()), m.resolution(),
                                         msgs::to_eigen(m.min_bound()), msgs::to_eigen(m.max_bound()));
  EXPECT_TRUE(view.has_value());
  return view ? view->occupied_centers_in_box(view->min_bound(), view->max_bound()) : std::vector<Eigen::Vector3d>{};
}

// Straight path at z = 1 from x = 0 to x = 5, 0.1 m spacing.
msg::ReferencePath straight_path(uint32_t id, double y = 0.0) {
  msg::ReferencePath p;
  p.path_id(id);
  p.dt(0.05);
  for (int i = 0; i <= 50; ++i) {
    msg::PathSample s;
    s.t_ns(i * 50 * kNsPerMs);
    s.position(msgs::to_msg(Eigen::Vector3d(0.1 * i, y, 1.0)));
    p.samples().push_back(s);
  }
  return p;
}

Polytope from_msg(const msg::Polytope& m) {
  Polytope p;
  const size_t n = m.halfspaces().size();
  p.normals.resize(static_cast<Eigen::Index>(n), 3);
  p.offsets.resize(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    p.normals.row(static_cast<Eigen::Index>(i)) = msgs::to_eigen(m.halfspaces()[i].normal()).transpose();
    p.offsets(static_cast<Eigen::Index>(i)) = m.halfspaces()[i].offset();
  }
  p.seed_start = msgs::to_eigen(m.seed_start());
  p.seed_end = msgs::to_eigen(m.seed_end());
  return p;
}

// Every invariant a consumer relies on, checked on the message itself.
void expect_valid_corridor(const msg::Corridor& c, const msg::ReferencePath& path,
                           const std::vector<Eigen::Vector3d>& obstacles, double radius) {
  ASSERT_FALSE(c.polytopes().empty());
  ASSERT_EQ(c.sample_polytope().size(), path.samples().size());
  EXPECT_EQ(c.path_id(), path.path_id());
  EXPECT_EQ(c.header().frame_id(), "world");
  std::vector<Polytope> polys;
  for (const auto& m : c.polytopes()) polys.push_back(from_msg(m));
  for (size_t k = 0; k < polys.size(); ++k) {
    const Polytope& p = polys[k];
    ASSERT_GE(p.size(), 4);
    for (int i = 0; i < p.size(); ++i) EXPECT_NEAR(p.normals.row(i).norm(), 1.0, 1e-9) << "polytope " << k;
    EXPECT_GT(p.slack(p.seed_start), 0.0) << "polytope " << k;
    EXPECT_GT(p.slack(p.seed_end), 0.0) << "polytope " << k;
    EXPECT_EQ(test::points_within(p, obstacles, radius), 0) << "polytope " << k << " of " << polys.size();
    if (k + 1 < polys.size()) {
      // The next seed starts inside this polytope: the two intersect there.
      EXPECT_GT(p.slack(polys[k + 1].seed_start), 0.0) << "polytopes " << k << ", " << k + 1;
      EXPECT_GT(polys[k + 1].slack(polys[k + 1].seed_start), 0.0);
    }
  }
  uint32_t prev = 0;
  for (size_t i = 0; i < path.samples().size(); ++i) {
    const uint32_t k = c.sample_polytope()[i];
    ASSERT_LT(k, polys.size());
    EXPECT_GE(k, prev) << "samples go to polytopes in path order";
    prev = k;
    EXPECT_GE(polys[k].slack(msgs::to_eigen(path.samples()[i].position())), 0.0) << "sample " << i;
  }
}

struct Fixture {
  LockstepBus bus;
  CorridorComponentConfig config;
  std::unique_ptr<CorridorComponent> component;
  Publisher<msg::ReferencePath> path_pub;
  Publisher<msg::OccupancyMap> map_pub;
  std::vector<msg::Corridor> corridors;

  // require_map false: most tests hand a path before (or without) a map.
  explicit Fixture(bool require_map = false) {
    config.require_map = require_map;
    component = std::make_unique<CorridorComponent>(bus, config);
    path_pub = bus.advertise<msg::ReferencePath>("reference_path");
    map_pub = bus.advertise<msg::OccupancyMap>("occupancy_map");
    bus.subscribe<msg::Corridor>("corridor", [this](const msg::Corridor& c) { corridors.push_back(c); });
  }
  void publish(const msg::ReferencePath& p) {
    path_pub.publish(p);
    bus.run_for(kNsPerMs);
  }
  void publish(const msg::OccupancyMap& m) {
    map_pub.publish(m);
    bus.run_for(kNsPerMs);
  }
};

// Pillars beside the path (1 m off it, either side).
std::vector<Eigen::Vector3d> forest() {
  std::vector<Eigen::Vector3d> w;
  add_pillar(1.5, 1.0, &w);
  add_pillar(3.0, -1.0, &w);
  add_pillar(4.5, 1.1, &w);
  return w;
}

TEST(CorridorComponent, CoversAPathThroughFreeSpaceSafelyAndShippedConfigLoads) {
  auto root = ConfigNode::load_file(std::string(GUST_SOURCE_DIR) + "/config/corridor.yaml");
  const CorridorComponentConfig loaded = CorridorComponentConfig::load(root);
  root.finish();
  EXPECT_DOUBLE_EQ(loaded.corridor.polytope.inflation_radius, 0.12);
  EXPECT_DOUBLE_EQ(loaded.map_policy.hidden_depth, CorridorComponentConfig{}.map_policy.hidden_depth);
  EXPECT_DOUBLE_EQ(loaded.map_policy.hidden_depth, 0.5);

  Fixture f;
  const msg::OccupancyMap map = make_map(forest(), 1);
  const std::vector<Eigen::Vector3d> obstacles = occupied_centres(map);
  ASSERT_GT(obstacles.size(), 100u);
  f.publish(map);
  EXPECT_TRUE(f.component->has_map());
  EXPECT_TRUE(f.corridors.empty()) << "no path yet";
  const msg::ReferencePath path = straight_path(3);
  f.publish(path);
  ASSERT_EQ(f.corridors.size(), 1u);
  const msg::Corridor& c = f.corridors.back();
  EXPECT_EQ(c.revision(), 0u);
  expect_valid_corridor(c, path, obstacles, f.config.corridor.polytope.inflation_radius);
  EXPECT_EQ(f.component->last_trigger(), BuildTrigger::kNewPath);
  EXPECT_GE(c.polytopes().size(), 2u) << "a 5 m path, local boxes 4 m long";
  // The pillars shape the corridor: some halfspace is not a local-box face.
  const auto& pillar_side = from_msg(c.polytopes()[c.sample_polytope()[15]]);
  EXPECT_LT(pillar_side.slack(Eigen::Vector3d(1.5, 0.69, 1.0)), 0.0) << "the pillar at y = 1 is kept out";

  // A new path replaces the corridor at once (same map).
  const msg::ReferencePath moved = straight_path(4, 0.2);
  f.publish(moved);
  ASSERT_EQ(f.corridors.size(), 2u);
  EXPECT_EQ(f.corridors.back().path_id(), 4u);
  EXPECT_EQ(f.corridors.back().revision(), 0u);
  expect_valid_corridor(f.corridors.back(), moved, obstacles, f.config.corridor.polytope.inflation_radius);
}

TEST(CorridorComponent, RebuildsOnlyWhenANewMapBlocksTheCorridor) {
  Fixture f;
  const double r = f.config.corridor.polytope.inflation_radius;
  f.publish(make_map(forest(), 1));
  const msg::ReferencePath path = straight_path(9);
  f.publish(path);
  ASSERT_EQ(f.corridors.size(), 1u);

  // The same map again (mapping's heartbeat): not even decoded.
  f.publish(make_map(forest(), 1));
  EXPECT_EQ(f.component->counters().maps_unchanged, 1u);

  // A change far from the path (a pillar 4 m to the side): the corridor is kept.
  std::vector<Eigen::Vector3d> far = forest();
  add_pillar(3.0, 4.0, &far);
  const msg::OccupancyMap far_map = make_map(far, 2);
  ASSERT_GT(occupied_centres(far_map).size(), occupied_centres(make_map(forest(), 1)).size());
  f.publish(far_map);
  EXPECT_EQ(f.corridors.size(), 1u);
  EXPECT_EQ(f.component->counters().maps_kept_corridor, 1u);

  // A pillar 0.6 m from the path, inside the current corridor: rebuilt, revision 1, safe.
  std::vector<Eigen::Vector3d> near = far;
  add_pillar(2.2, -0.6, &near);
  const msg::OccupancyMap near_map = make_map(near, 3);
  const std::vector<Eigen::Vector3d> near_obstacles = occupied_centres(near_map);
  {
    int blocked_before = 0;
    for (const auto& m : f.corridors.back().polytopes()) blocked_before += test::points_within(from_msg(m), near_obstacles, r);
    ASSERT_GT(blocked_before, 0) << "the test needs the new pillar inside the old corridor";
  }
  f.publish(near_map);
  ASSERT_EQ(f.corridors.size(), 2u);
  EXPECT_EQ(f.component->last_trigger(), BuildTrigger::kMapBlocked);
  EXPECT_EQ(f.corridors.back().path_id(), 9u);
  EXPECT_EQ(f.corridors.back().revision(), 1u);
  expect_valid_corridor(f.corridors.back(), path, near_obstacles, r);
  EXPECT_EQ(f.component->counters().builds, 2u);
}

TEST(CorridorComponent, PathThroughAnObstaclePublishesAnEmptyCorridorThenRecovers) {
  Fixture f;
  std::vector<Eigen::Vector3d> blocked = forest();
  add_pillar(2.5, 0.0, &blocked);  // on the path
  f.publish(make_map(blocked, 1));
  const msg::ReferencePath path = straight_path(5);
  f.publish(path);
  ASSERT_EQ(f.corridors.size(), 1u);
  EXPECT_EQ(f.corridors.back().path_id(), 5u);
  EXPECT_TRUE(f.corridors.back().polytopes().empty());
  EXPECT_TRUE(f.corridors.back().sample_polytope().empty());
  EXPECT_EQ(f.component->counters().builds_failed, 1u);
  EXPECT_EQ(f.component->last_summary().termination, CorridorTermination::kSeedInCollision);
  EXPECT_TRUE(f.component->corridor().polytopes.empty());

  // Still blocked in the next map: retried, not published again.
  std::vector<Eigen::Vector3d> still = blocked;
  add_pillar(3.0, 4.0, &still);
  f.publish(make_map(still, 2));
  EXPECT_EQ(f.corridors.size(), 1u);
  EXPECT_EQ(f.component->counters().builds_failed, 2u);

  // The obstacle is gone from the next map: the retry succeeds.
  const msg::OccupancyMap clear = make_map(forest(), 3);
  f.publish(clear);
  ASSERT_EQ(f.corridors.size(), 2u);
  EXPECT_EQ(f.component->last_trigger(), BuildTrigger::kRetryAfterFailure);
  EXPECT_EQ(f.corridors.back().revision(), 1u);
  expect_valid_corridor(f.corridors.back(), path, occupied_centres(clear), f.config.corridor.polytope.inflation_radius);
}

TEST(CorridorComponent, BadMessagesAreDroppedAndCounted) {
  Fixture f;
  const msg::OccupancyMap good_map = make_map(forest(), 1);
  f.publish(good_map);
  const msg::ReferencePath path = straight_path(1);
  f.publish(path);
  ASSERT_EQ(f.corridors.size(), 1u);

  msg::ReferencePath empty;
  empty.path_id(2);
  f.publish(empty);
  msg::ReferencePath nan_path = straight_path(3);
  nan_path.samples()[7].position().y(std::numeric_limits<double>::quiet_NaN());
  f.publish(nan_path);
  msg::ReferencePath inf_path = straight_path(4);
  inf_path.samples()[0].position().z(std::numeric_limits<double>::infinity());
  f.publish(inf_path);
  EXPECT_EQ(f.component->counters().paths_received, 4u);
  EXPECT_EQ(f.component->counters().paths_dropped, 3u);
  EXPECT_EQ(f.corridors.size(), 1u) << "the previous corridor stays latched";

  msg::OccupancyMap garbage = good_map;
  garbage.revision(100);
  garbage.octomap_binary(std::vector<uint8_t>(64, 0xAB));
  f.publish(garbage);
  msg::OccupancyMap truncated = good_map;
  truncated.revision(101);
  truncated.octomap_binary().resize(truncated.octomap_binary().size() / 2);
  f.publish(truncated);
  msg::OccupancyMap nan_map = good_map;
  nan_map.revision(102);
  nan_map.resolution(std::numeric_limits<double>::quiet_NaN());
  f.publish(nan_map);
  msg::OccupancyMap bad_bounds = good_map;
  bad_bounds.revision(103);
  bad_bounds.min_bound().x(std::numeric_limits<double>::infinity());
  f.publish(bad_bounds);
  EXPECT_EQ(f.component->counters().maps_received, 5u);
  EXPECT_EQ(f.component->counters().maps_dropped, 4u);
  EXPECT_TRUE(f.component->has_map()) << "the previous map is kept";
  EXPECT_EQ(f.corridors.size(), 1u);

  // Still working: the next good path gets a corridor against the kept map.
  const msg::ReferencePath next = straight_path(6, -0.1);
  f.publish(next);
  ASSERT_EQ(f.corridors.size(), 2u);
  expect_valid_corridor(f.corridors.back(), next, occupied_centres(good_map),
                        f.config.corridor.polytope.inflation_radius);
}

TEST(CorridorComponent, APathBeforeTheFirstMapWaitsForIt) {
  Fixture f(/*require_map=*/true);
  EXPECT_TRUE(CorridorComponentConfig{}.require_map);
  const msg::ReferencePath path = straight_path(2);
  f.publish(path);
  EXPECT_TRUE(f.corridors.empty()) << "no corridor from the local boxes alone";
  const msg::OccupancyMap map = make_map(forest(), 1);
  f.publish(map);
  ASSERT_EQ(f.corridors.size(), 1u);
  EXPECT_EQ(f.corridors.back().revision(), 0u);
  expect_valid_corridor(f.corridors.back(), path, occupied_centres(map), f.config.corridor.polytope.inflation_radius);
}

TEST(CorridorComponent, WithoutAMapBuildsFromThePathThenRebuildsWhenObstaclesArrive) {
  Fixture f;
  const msg::ReferencePath path = straight_path(2);
  f.publish(path);
  ASSERT_EQ(f.corridors.size(), 1u);
  expect_valid_corridor(f.corridors.back(), path, {}, 0.3);
  EXPECT_FALSE(f.component->has_map());
  const msg::OccupancyMap map = make_map(forest(), 1);
  f.publish(map);
  ASSERT_EQ(f.corridors.size(), 2u) << "box-only polytopes reach the pillars";
  EXPECT_EQ(f.corridors.back().revision(), 1u);
  expect_valid_corridor(f.corridors.back(), path, occupied_centres(map), f.config.corridor.polytope.inflation_radius);
}

TEST(CorridorComponentConfig, BadValueNamesTheKey) {
  const auto error = [](const std::string& yaml) {
    try {
      CorridorComponentConfig::load(ConfigNode::load_string(yaml, "corridor.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string radius = error("polytope: {inflation_radius: -1}\n");
  EXPECT_NE(radius.find("inflation_radius"), std::string::npos) << radius;
  const std::string depth = error("map_policy: {hidden_depth: 3}\n");
  EXPECT_NE(depth.find("map_policy.hidden_depth"), std::string::npos) << depth;
  auto unknown = ConfigNode::load_string("seed_lenght: 1.0\n", "corridor.yaml");
  CorridorComponentConfig::load(unknown);
  EXPECT_THROW(unknown.finish(), ConfigError);
}

}  // namespace
}  // namespace gust::corridor
