// Scene thinning and the JSON of every channel. JSON is parsed back with yaml-cpp (JSON is
// YAML flow syntax), so the tests check values, not strings.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>

#include "gust/core/config.hpp"
#include "gust/viz/scene.hpp"

using namespace gust;
using namespace gust::viz;

namespace {
constexpr TimeNs kMs = 1'000'000;

std::map<std::string, int> count_by_channel(const std::vector<SceneUpdate>& ups, std::map<std::string, int> m = {}) {
  for (const auto& u : ups) ++m[u.channel];
  return m;
}
YAML::Node parse(const std::string& json) { return YAML::Load(json); }
const SceneUpdate* find(const std::vector<SceneUpdate>& ups, const std::string& channel) {
  for (const auto& u : ups)
    if (u.channel == channel) return &u;
  return nullptr;
}
std::vector<Halfspace> cube(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Halfspace> h;
  for (int a = 0; a < 3; ++a) {
    h.push_back({Eigen::Vector3d::Unit(a), hi[a]});
    h.push_back({-Eigen::Vector3d::Unit(a), -lo[a]});
  }
  return h;
}
}  // namespace

TEST(Scene, ThinsEveryChannelToItsRate) {
  SceneOptions o;  // map 2 Hz, pose 30 Hz, trail 5 Hz, prediction 15 Hz
  Scene scene(o);
  std::map<std::string, int> n;
  uint64_t last_map_revision = 0;
  for (int i = 0; i <= 200; ++i) {  // 2 s at 100 Hz
    const TimeNs t = i * 10 * kMs;
    const Eigen::Vector3d p(0.01 * i, 0, 1);  // 1 m/s
    scene.set_ground_truth(t, p, {1, 0, 0}, Eigen::Quaterniond::Identity(), {0, 1, 0}, {0, -1, 0}, 0.5);
    if (i % 5 == 0)  // 20 Hz prediction
      scene.set_prediction(t, 1, 0.1, {PredictionStage{p, {0.04, 0, 0, 0.04, 0, 0.04}}});
    if (i % 10 == 0)  // 10 Hz map
      scene.set_map(t, static_cast<uint64_t>(i / 10), 0.1, {Eigen::Vector3d(1.05, 0.05, 0.05)}, {0, 0, 0}, {2, 2, 2});
    const auto ups = scene.take_due(t);
    n = count_by_channel(ups, n);
    if (const auto* m = find(ups, "map")) last_map_revision = parse(m->json)["revision"].as<uint64_t>();
  }
  // First update at once, then at the configured mean rate: 2 s -> rate * 2 + 1 (+-1 for
  // periods that do not fall on the 10 ms grid).
  EXPECT_NEAR(n["pose"], 61, 1);
  EXPECT_EQ(n["trail"], 11);
  EXPECT_EQ(n["map"], 5);
  EXPECT_NEAR(n["prediction"], 31, 1);
  EXPECT_EQ(n["force"], 21);
  EXPECT_EQ(last_map_revision, 20u);  // always the newest map
  EXPECT_EQ(n.count("path"), 0u);    // never set: never sent
  // Later, what was still pending goes out once; then nothing new means nothing due.
  EXPECT_FALSE(scene.take_due(10 * kMs * 1000).empty());
  EXPECT_TRUE(scene.take_due(10 * kMs * 2000).empty());
}

TEST(Scene, TrailIsSpacedAndBounded) {
  SceneOptions o;
  o.trail_max_points = 10;
  o.trail_min_spacing_m = 0.045;  // every 5th of the 1 cm steps
  Scene scene(o);
  for (int i = 0; i < 100; ++i)  // 1 cm steps
    scene.set_ground_truth(i * kMs, {0.01 * i, 0, 0}, {}, Eigen::Quaterniond::Identity(), {}, {3, 4, 0}, 1.0);
  const auto& trail = scene.trail();
  ASSERT_EQ(trail.size(), 10u);
  EXPECT_NEAR(trail.back().position.x(), 0.95, 1e-9);  // newest kept, oldest dropped
  EXPECT_NEAR(trail.front().position.x(), 0.50, 1e-9);
  for (size_t i = 1; i < trail.size(); ++i)
    EXPECT_NEAR((trail[i].position - trail[i - 1].position).norm(), 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(trail.back().a_cmd_norm, 5.0);
  const auto ups = scene.encode_all();
  const auto* t = find(ups, "trail");
  ASSERT_NE(t, nullptr);
  const YAML::Node j = parse(t->json);
  ASSERT_EQ(j["points"].size(), 40u);  // x y z |a| per point
  EXPECT_DOUBLE_EQ(j["points"][3].as<double>(), 5.0);
}

TEST(Scene, OdometryTrailGivesWayToGroundTruth) {
  Scene scene(SceneOptions{});
  scene.set_odometry(0, {5, 5, 5}, {}, Eigen::Quaterniond::Identity());
  scene.set_odometry(kMs, {6, 5, 5}, {}, Eigen::Quaterniond::Identity());
  ASSERT_EQ(scene.trail().size(), 2u);
  EXPECT_TRUE(std::isnan(scene.trail().back().a_cmd_norm));
  scene.set_ground_truth(2 * kMs, {0, 0, 1}, {}, Eigen::Quaterniond::Identity(), {}, {1, 0, 0}, 1.0);
  ASSERT_EQ(scene.trail().size(), 1u);
  EXPECT_EQ(scene.trail().front().position, Eigen::Vector3d(0, 0, 1));
  // The pose is the truth; the estimate rides along.
  const YAML::Node pose = parse(find(scene.encode_all(), "pose")->json);
  EXPECT_EQ(pose["source"].as<std::string>(), "ground_truth");
  EXPECT_DOUBLE_EQ(pose["odom_p"][0].as<double>(), 6.0);
  EXPECT_DOUBLE_EQ(pose["p"][2].as<double>(), 1.0);
}

TEST(Scene, MapEncodesVoxelIndicesAndCapsNearestToVehicle) {
  SceneOptions o;
  o.max_voxels = 3;
  Scene scene(o);
  scene.set_ground_truth(0, {0, 0, 0}, {}, Eigen::Quaterniond::Identity(), {}, {}, 1.0);
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 6; ++i) v.emplace_back(-0.95 + 0.1 * (i * 3), 0.05, 0.05);  // x = -0.95, -0.65, ...
  scene.set_map(kMs, 7, 0.1, v, {-1, -1, -1}, {1, 1, 1});
  EXPECT_EQ(scene.counts().voxels, 3u);
  const YAML::Node m = parse(find(scene.encode_all(), "map")->json);
  EXPECT_EQ(m["revision"].as<int>(), 7);
  EXPECT_EQ(m["dropped"].as<int>(), 3);
  EXPECT_DOUBLE_EQ(m["resolution"].as<double>(), 0.1);
  ASSERT_EQ(m["voxels"].size(), 9u);
  // Kept: x = -0.35, -0.05, 0.25 (nearest the origin) -> x indices 6, 9, 12; y, z index 10.
  std::set<int> xs;
  for (size_t i = 0; i < 9; i += 3) {
    xs.insert(m["voxels"][i].as<int>());
    EXPECT_EQ(m["voxels"][i + 1].as<int>(), 10);
    EXPECT_EQ(m["voxels"][i + 2].as<int>(), 10);
  }
  EXPECT_EQ(xs, (std::set<int>{6, 9, 12}));
}

TEST(Scene, CorridorPredictionAndStatusJson) {
  Scene scene(SceneOptions{});
  scene.set_reference_path(kMs, 4, {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}});
  scene.set_corridor(kMs, 4, 2, {cube({0, -1, 0}, {1, 1, 2}), cube({0.8, -1, 0}, {2.5, 1, 2})});
  scene.set_prediction(kMs, 4, 0.1,
                       {PredictionStage{{0, 0, 1}, {0.04, 0, 0, 0.09, 0, 0.01}},
                        PredictionStage{{0.1, 0, 1}, {1, 0, 0, -1, 0, 1}}});  // second: indefinite, skipped
  scene.set_force_estimate(kMs, {0, 0.9, 0}, {0.1, 0.1, 0.1}, true);
  scene.set_planner_state(kMs, "EXECUTE", "path found", 3);
  scene.add_event(kMs, "GOAL_REACHED", "goal 0 \"reached\"", {2, 0, 1});
  scene.set_wind_zones({WindZone{"wind", {5, -6, -1}, {12, 6, 4}, {0, 1, 0}}});
  scene.set_title("wind_corridor");
  const auto ups = scene.encode_all();
  EXPECT_EQ(ups.size(), 7u);  // path corridor prediction force status zones events

  const YAML::Node c = parse(find(ups, "corridor")->json);
  EXPECT_EQ(c["path_id"].as<int>(), 4);
  EXPECT_EQ(c["revision"].as<int>(), 2);
  ASSERT_EQ(c["polytopes"].size(), 2u);
  EXPECT_EQ(c["polytopes"][0]["vertices"].size(), 24u);  // 8 vertices
  EXPECT_EQ(c["polytopes"][0]["faces"].size(), 6u);
  EXPECT_EQ(c["polytopes"][1]["faces"][0].size(), 4u);

  const YAML::Node p = parse(find(ups, "prediction")->json);
  EXPECT_EQ(p["points"].size(), 6u);
  ASSERT_EQ(p["ellipsoids"].size(), 1u);
  EXPECT_NEAR(p["ellipsoids"][0]["r"][0].as<double>(), 0.1, 1e-9);
  EXPECT_NEAR(p["ellipsoids"][0]["r"][2].as<double>(), 0.3, 1e-9);

  const YAML::Node f = parse(find(ups, "force")->json);
  EXPECT_DOUBLE_EQ(f["est"][1].as<double>(), 0.9);
  EXPECT_TRUE(f["true"].IsNull());
  EXPECT_TRUE(f["valid"].as<bool>());

  const YAML::Node s = parse(find(ups, "status")->json);
  EXPECT_EQ(s["state"].as<std::string>(), "EXECUTE");
  EXPECT_EQ(s["replans"].as<int>(), 3);
  EXPECT_EQ(s["title"].as<std::string>(), "wind_corridor");

  const YAML::Node e = parse(find(ups, "events")->json);
  EXPECT_EQ(e["events"][0]["description"].as<std::string>(), "goal 0 \"reached\"");
  const YAML::Node z = parse(find(ups, "zones")->json);
  EXPECT_DOUBLE_EQ(z["zones"][0]["max"][0].as<double>(), 12.0);

  const auto n = scene.counts();
  EXPECT_EQ(n.path_points, 3u);
  EXPECT_EQ(n.polytopes, 2u);
  EXPECT_EQ(n.ellipsoids, 2u);
  EXPECT_EQ(n.events, 1u);
}

TEST(Scene, EventsAndPathAreBounded) {
  SceneOptions o;
  o.events_kept = 2;
  o.path_max_points = 5;
  Scene scene(o);
  for (int i = 0; i < 5; ++i) scene.add_event(i * kMs, "INFO", std::to_string(i), {});
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 100; ++i) path.emplace_back(i, 0, 0);
  scene.set_reference_path(0, 1, path);
  const auto ups = scene.encode_all();
  const YAML::Node e = parse(find(ups, "events")->json);
  ASSERT_EQ(e["events"].size(), 2u);
  EXPECT_EQ(e["events"][1]["description"].as<std::string>(), "4");
  const YAML::Node p = parse(find(ups, "path")->json);
  ASSERT_EQ(p["points"].size(), 15u);
  EXPECT_DOUBLE_EQ(p["points"][0].as<double>(), 0.0);
  EXPECT_DOUBLE_EQ(p["points"][12].as<double>(), 100.0);  // both ends kept
}

TEST(SceneOptions, LoadsAndRejectsBadValues) {
  auto root = ConfigNode::load_string("map_hz: 1\ntrail_max_points: 50\n", "viz.yaml");
  const auto o = SceneOptions::load(root);
  root.finish();
  EXPECT_DOUBLE_EQ(o.map_hz, 1.0);
  EXPECT_EQ(o.trail_max_points, 50);
  EXPECT_DOUBLE_EQ(o.pose_hz, 30.0);
  try {
    SceneOptions::load(ConfigNode::load_string("pose_hz: 500\n", "viz.yaml"));
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pose_hz"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in [0.1, 200] Hz"), std::string::npos) << e.what();
  }
  auto unknown = ConfigNode::load_string("map_rate: 1\n", "viz.yaml");
  SceneOptions::load(unknown);
  EXPECT_THROW(unknown.finish(), ConfigError);
}
