// VizComponent on a LockstepBus: every input topic reaches the scene, the map is decoded
// at the map rate only, and the sink gets the thinned updates.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <map>

#include "gust/core/lockstep_bus.hpp"
#include "gust/mapping/map_builder.hpp"
#include "gust/viz/viz_component.hpp"

using namespace gust;
using namespace gust::viz;

namespace {
constexpr TimeNs kMs = 1'000'000;

msg::OccupancyMap make_map(uint64_t revision, TimeNs stamp) {
  mapping::MapBuilder builder{mapping::MapBuilderConfig{}};
  const Eigen::Vector3d sensor(0, 0, 1);
  std::vector<Eigen::Vector3f> pts;  // a 1 m x 1 m wall 2 m ahead
  for (double y = -0.5; y <= 0.5; y += 0.05)
    for (double z = -0.5; z <= 0.5; z += 0.05) pts.emplace_back(2.0f, static_cast<float>(y), static_cast<float>(z));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = sensor;
  EXPECT_TRUE(builder.insert(pts, pose, stamp).accepted);
  const auto s = builder.serialize_window(sensor);
  msg::OccupancyMap m;
  m.header(msgs::make_header(stamp, 0, "world"));
  m.revision(revision);
  m.resolution(s.resolution);
  m.min_bound(msgs::to_msg(s.min_bound));
  m.max_bound(msgs::to_msg(s.max_bound));
  m.center(msgs::to_msg(s.center));
  m.octomap_binary(s.octomap_binary);
  return m;
}
}  // namespace

TEST(VizComponent, EveryTopicReachesTheSinkThinned) {
  LockstepBus bus;
  std::map<std::string, int> n;
  std::map<std::string, std::string> last;
  VizComponent viz(bus, SceneOptions{}, [&](const SceneUpdate& u) {
    ++n[u.channel];
    last[u.channel] = u.json;
  });
  auto map_pub = bus.advertise<msg::OccupancyMap>("occupancy_map");
  auto gt_pub = bus.advertise<msg::GroundTruth>("ground_truth");
  auto path_pub = bus.advertise<msg::ReferencePath>("reference_path");
  auto cor_pub = bus.advertise<msg::Corridor>("corridor");
  auto pred_pub = bus.advertise<msg::NmpcPrediction>("nmpc_prediction");
  auto force_pub = bus.advertise<msg::ExternalForce>("external_force");
  auto status_pub = bus.advertise<msg::PlannerStatus>("planner_status");
  auto event_pub = bus.advertise<msg::SimEvent>("sim_events");
  auto odom_pub = bus.advertise<msg::Odometry>("odometry");

  const msg::OccupancyMap map = make_map(1, 0);
  bus.timer(100 * kMs, [&] {  // 10 Hz map, path, corridor, status
    msg::OccupancyMap m = map;
    m.revision(static_cast<uint64_t>(bus.now() / (100 * kMs)));
    map_pub.publish(m);
    msg::ReferencePath p;
    p.header(msgs::make_header(bus.now(), 0, "world"));
    p.path_id(3);
    std::vector<msg::PathSample> samples(5);
    for (size_t i = 0; i < samples.size(); ++i) samples[i].position(msgs::to_msg(Eigen::Vector3d(0.5 * i, 0, 1)));
    p.samples(samples);
    path_pub.publish(p);
    msg::Corridor c;
    c.path_id(3);
    msg::Polytope poly;
    std::vector<msg::Halfspace> hs;
    for (int a = 0; a < 3; ++a)
      for (const double s : {1.0, -1.0}) {
        msg::Halfspace h;
        h.normal(msgs::to_msg(s * Eigen::Vector3d::Unit(a)));
        h.offset(a == 0 ? (s > 0 ? 2.0 : 0.0) : 1.0 + (a == 2 && s > 0 ? 1.0 : 0.0));
        hs.push_back(h);
      }
    poly.halfspaces(hs);
    c.polytopes({poly});
    cor_pub.publish(c);
    msg::PlannerStatus st;
    st.state(msg::PLANNER_EXECUTE);
    st.reason("path found");
    status_pub.publish(st);
  });
  bus.timer(50 * kMs, [&] {  // 20 Hz prediction and force
    msg::NmpcPrediction p;
    p.header(msgs::make_header(bus.now(), 0, "world"));
    std::vector<msg::NmpcStage> stages(21);
    for (size_t i = 0; i < stages.size(); ++i) {
      stages[i].position(msgs::to_msg(Eigen::Vector3d(0.1 * i, 0, 1)));
      stages[i].safe_ellipsoid({0.05, 0, 0, 0.05, 0, 0.02});
    }
    p.stages(stages);
    pred_pub.publish(p);
    msg::ExternalForce f;
    f.header(msgs::make_header(bus.now(), 0, "world"));
    f.force(msgs::to_msg(Eigen::Vector3d(0, 0.8, 0)));
    f.valid(true);
    force_pub.publish(f);
  });
  bus.timer(10 * kMs, [&] {  // 100 Hz truth and odometry
    msg::GroundTruth g;
    g.header(msgs::make_header(bus.now(), 0, "world"));
    g.position(msgs::to_msg(Eigen::Vector3d(to_sec(bus.now()), 0, 1)));
    g.orientation(msgs::to_msg(Eigen::Quaterniond::Identity()));
    g.commanded_acceleration(msgs::to_msg(Eigen::Vector3d(0, -1, 0)));
    g.external_force(msgs::to_msg(Eigen::Vector3d(0, 1, 0)));
    gt_pub.publish(g);
    msg::Odometry o;
    o.header(g.header());
    o.position(g.position());
    o.orientation(g.orientation());
    odom_pub.publish(o);
  });
  bus.schedule_at(500 * kMs, [&] {
    msg::SimEvent e;
    e.header(msgs::make_header(bus.now(), 0, "world"));
    e.kind(msg::SIM_GOAL_REACHED);
    e.description("goal 0 reached");
    event_pub.publish(e);
  });
  bus.run_until(2000 * kMs);

  const auto& c = viz.counters();
  EXPECT_EQ(c.maps_received, 20u);
  EXPECT_NEAR(static_cast<double>(c.maps_decoded), 4.0, 1.0);  // 2 Hz of 10 Hz
  EXPECT_EQ(c.maps_dropped, 0u);
  EXPECT_NEAR(n["map"], 4, 1);
  EXPECT_NEAR(n["pose"], 60, 2);
  EXPECT_NEAR(n["prediction"], 30, 2);
  EXPECT_EQ(n["events"], 1);

  const auto counts = viz.scene().counts();
  EXPECT_GT(counts.voxels, 50u);  // the wall
  EXPECT_EQ(counts.path_points, 5u);
  EXPECT_EQ(counts.polytopes, 1u);
  EXPECT_EQ(counts.ellipsoids, 21u);
  EXPECT_GT(counts.trail_points, 30u);

  const YAML::Node status = YAML::Load(last["status"]);
  EXPECT_EQ(status["state"].as<std::string>(), "EXECUTE");
  const YAML::Node events = YAML::Load(last["events"]);
  EXPECT_EQ(events["events"][0]["kind"].as<std::string>(), "GOAL_REACHED");
  const YAML::Node corridor = YAML::Load(last["corridor"]);
  EXPECT_EQ(corridor["polytopes"][0]["faces"].size(), 6u);
  const YAML::Node pred = YAML::Load(last["prediction"]);
  EXPECT_EQ(pred["ellipsoids"].size(), 21u);
  const YAML::Node map_json = YAML::Load(last["map"]);
  EXPECT_EQ(map_json["voxels"].size(), 3 * counts.voxels);
  // Every voxel centre lies on the wall (x in [2, 2.1)).
  const double res = map_json["resolution"].as<double>(), x0 = map_json["min"][0].as<double>();
  for (size_t i = 0; i < map_json["voxels"].size(); i += 3) {
    const double x = x0 + (map_json["voxels"][i].as<int>() + 0.5) * res;
    EXPECT_NEAR(x, 2.05, 0.051);
  }
  const YAML::Node force = YAML::Load(last["force"]);
  EXPECT_DOUBLE_EQ(force["est"][1].as<double>(), 0.8);
  EXPECT_DOUBLE_EQ(force["true"][1].as<double>(), 1.0);
}

TEST(VizComponent, BadMapIsDroppedAndCounted) {
  LockstepBus bus;
  int maps = 0;
  VizComponent viz(bus, SceneOptions{}, [&](const SceneUpdate& u) { maps += u.channel == "map"; });
  auto pub = bus.advertise<msg::OccupancyMap>("occupancy_map");
  msg::OccupancyMap m = make_map(1, 0);
  auto bytes = m.octomap_binary();
  bytes.resize(bytes.size() / 2);
  m.octomap_binary(bytes);
  pub.publish(m);
  bus.run_until(100 * kMs);
  EXPECT_EQ(viz.counters().maps_dropped, 1u);
  EXPECT_EQ(viz.counters().maps_decoded, 0u);
  EXPECT_EQ(maps, 0);
  EXPECT_EQ(viz.scene().counts().voxels, 0u);
}

TEST(PlannerStateNames, MatchTheIdl) {
  EXPECT_STREQ(to_string(msg::PLANNER_WAIT_GOAL), "WAIT_GOAL");
  EXPECT_STREQ(to_string(msg::PLANNER_REPLAN), "REPLAN");
  EXPECT_STREQ(to_string(msg::SIM_COLLISION), "COLLISION");
}

// The report's world from the wind_corridor scenario and a trace of any sample type.
#include "gust/viz/scenario_report.hpp"

namespace {
struct OtherSample {  // the shape of closed_loop::TraceSample
  double t_s = 0.0;
  Eigen::Vector3d position{0, 0, 0}, velocity{0, 0, 0}, a_cmd{0, 0, 0}, force_true{0, 0, 0}, force_est{0, 0, 0};
  double clearance_m = 0.0;
};
}  // namespace

TEST(ScenarioReport, WorldAndSamplesConvert) {
  const auto s = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/wind_corridor.yaml");
  const ReportWorld w = report_world(s);
  EXPECT_EQ(w.scenario, "wind_corridor");
  ASSERT_EQ(w.boxes.size(), s.world.boxes.size());
  ASSERT_GE(w.boxes.size(), 4u);  // two walls, two gate boxes
  ASSERT_EQ(w.cylinders.size(), s.world.cylinders.size());
  EXPECT_EQ(w.cylinders[0].center, s.world.cylinders[0].center);
  EXPECT_EQ(w.boxes[2].half_extents, s.world.boxes[2].half_extents);
  ASSERT_EQ(w.zones.size(), 1u);
  EXPECT_EQ(w.zones[0].name, "wind");
  EXPECT_EQ(w.zones[0].max, Eigen::Vector3d(12, 6, 4));
  ASSERT_EQ(w.goals.size(), 1u);
  EXPECT_EQ(w.goals[0], Eigen::Vector3d(18, 0, 1.2));
  std::vector<OtherSample> trace(2);
  trace[1].t_s = 0.1;
  trace[1].a_cmd = {0, -1, 0};
  trace[1].clearance_m = 0.4;
  const auto samples = to_report_samples(trace);
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[1].a_cmd, Eigen::Vector3d(0, -1, 0));
  EXPECT_DOUBLE_EQ(samples[1].clearance_m, 0.4);
  const std::string html = render_report({}, {ReportTrace{"proposed", std::nullopt, 1, true, "", samples}}, w);
  EXPECT_NE(html.find("class=\"figure traj\""), std::string::npos);
}
