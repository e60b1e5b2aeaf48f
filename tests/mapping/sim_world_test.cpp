// Mapping the simulator's world during a flight, against the scenario's ground truth
// (issue acceptance): >= 95 % of the observed obstacle-surface voxels occupied, <= 1 % of
// the observed free voxels occupied. Clouds come from gust_sim's depth camera with its
// noise; the truth is World's exact geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/occupancy_view.hpp"
#include "gust/mapping/octree_binary.hpp"
#include "gust/sim/simulator.hpp"

namespace gust::mapping {
namespace {

constexpr double kRes = 0.1;

// A voxel face within 1 cm of the true surface point makes the "observed voxel"
// ambiguous under 1 cm range noise; such hits (all of the ground, which lies on z = 0)
// are left out of the surface set.
bool near_voxel_face(const Eigen::Vector3d& p) {
  for (int i = 0; i < 3; ++i) {
    const double f = p[i] / kRes - std::floor(p[i] / kRes);
    if (f < 0.1 || f > 0.9) return true;
  }
  return false;
}

TEST(MappingSimWorld, ForestFlightMapMatchesTheWorldsGeometry) {
  sim::Scenario scenario = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/forest_wind.yaml");
  scenario.time_limit_s = 10.0;
  sim::Simulator simulator(scenario);
  const sim::World& world = simulator.world();
  MapBuilder builder(MapBuilderConfig{});

  // Creep forward to x = 2.5 (the forest starts at x = 3) sweeping the yaw +-50 deg.
  std::set<Key3> surface, free_seen;
  std::vector<sim::DepthCloud> clouds;
  const TimeNs dt = 10 * kNsPerMs;
  for (TimeNs t = 0; t < from_sec(8.0); t += dt) {
    const double ts = to_sec(t);
    sim::Setpoint sp;
    sp.stamp = t;
    sp.position = {std::min(2.5, 0.4 * ts), 0.0, 1.2};
    sp.velocity = {ts < 6.25 ? 0.4 : 0.0, 0.0, 0.0};
    sp.yaw = 0.87 * std::sin(0.8 * ts);
    sp.yaw_rate = 0.87 * 0.8 * std::cos(0.8 * ts);
    simulator.set_setpoint(sp, t);
    simulator.advance_to(t + dt);
    for (auto& c : simulator.take_outputs().depth) clouds.push_back(std::move(c));
  }
  ASSERT_FALSE(simulator.summary().collision);
  ASSERT_GT(clouds.size(), 100u);
  for (const auto& c : clouds) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = c.sensor_orientation.toRotationMatrix();
    pose.translation() = c.sensor_position;
    ASSERT_TRUE(builder.insert(c.points, pose, c.stamp).accepted);
  }
  std::string error;
  const auto parsed = OccupancyView::parse(builder.serialize_window(builder.vehicle_position()), {}, &error);
  ASSERT_TRUE(parsed) << error;
  const OccupancyView& view = *parsed;

  // Ground truth per ray: the true first surface along the measured direction.
  const double half_diag = 0.5 * std::sqrt(3.0) * kRes;
  for (size_t ci = 0; ci < clouds.size(); ci += 3) {
    const auto& c = clouds[ci];
    const Eigen::Matrix3d R = c.sensor_orientation.toRotationMatrix();
    for (size_t i = 0; i < c.points.size(); i += 4) {
      const Eigen::Vector3d d = (R * c.points[i].cast<double>()).normalized();
      const auto hit = world.raycast(c.sensor_position, d, 6.0);
      if (!hit) continue;
      const Eigen::Vector3d s = c.sensor_position + *hit * d;
      if (view.in_window(s) && !near_voxel_face(s) && s.z() > 0.05) surface.insert(coord_to_key(s, 1.0 / kRes));
      for (double r = 0.15; r < *hit - 0.3; r += 0.05) {
        const Eigen::Vector3d q = c.sensor_position + r * d;
        const Key3 k = coord_to_key(q, 1.0 / kRes);
        if (view.in_window(q) && world.distance(key_to_coord(k, kRes)) > half_diag) free_seen.insert(k);
      }
    }
  }
  size_t surf_occ = 0, free_occ = 0;
  for (const Key3& k : surface) surf_occ += view.state(key_to_coord(k, kRes)) == VoxelState::kOccupied;
  for (const Key3& k : free_seen) free_occ += view.state(key_to_coord(k, kRes)) == VoxelState::kOccupied;
  ASSERT_GT(surface.size(), 500u) << "the trunks are in view";
  ASSERT_GT(free_seen.size(), 20000u);
  const double surf_rate = static_cast<double>(surf_occ) / static_cast<double>(surface.size());
  const double free_rate = static_cast<double>(free_occ) / static_cast<double>(free_seen.size());
  EXPECT_GE(surf_rate, 0.95) << surf_occ << " of " << surface.size();
  EXPECT_LE(free_rate, 0.01) << free_occ << " of " << free_seen.size();
  RecordProperty("surface_occupied_rate", std::to_string(surf_rate));
  RecordProperty("free_occupied_rate", std::to_string(free_rate));
  std::printf("surface voxels occupied %.4f (%zu), free voxels occupied %.5f (%zu)\n", surf_rate, surface.size(),
              free_rate, free_seen.size());
}

}  // namespace
}  // namespace gust::mapping
