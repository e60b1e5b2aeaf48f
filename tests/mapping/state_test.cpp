// MapBuilder::save_state / restore_state: the whole map survives a round trip; anything
// but an intact state of the same resolution is refused with the map untouched.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>
#include <string>

#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/synthetic_depth.hpp"

namespace gust::mapping {
namespace {

using synthetic::Box;

Eigen::Isometry3d pose_at(const Eigen::Vector3d& p, double yaw = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = p;
  return t;
}

synthetic::DepthCamera camera() {
  synthetic::DepthCamera c;
  c.width = 120;
  c.height = 90;
  return c;
}

const std::vector<Box> kScene = {Box{{3.05, -4.0, -2.0}, {3.25, 4.0, 2.0}}, Box{{1.05, 1.05, -2.0}, {1.45, 1.45, 2.0}}};

void scan(MapBuilder* m, const Eigen::Isometry3d& pose, TimeNs stamp) {
  const auto pts = synthetic::render(kScene, camera(), pose);
  ASSERT_TRUE(m->insert(pts, pose, stamp).accepted);
}

// A map of the scene from two poses (revision 2, latest stamp 2 s).
void build(MapBuilder* m) {
  scan(m, pose_at({0, 0, 0}), kNsPerSec);
  scan(m, pose_at({0.5, -0.3, 0.1}, 0.4), 2 * kNsPerSec);
}

std::string saved(const MapBuilder& m) {
  std::ostringstream out;
  EXPECT_EQ(m.save_state(out), "");
  return out.str();
}

// Every voxel centre of [-2, 5] x [-3, 3] x [-1, 1] in the same state in both maps.
void expect_same_occupancy(const MapBuilder& a, const MapBuilder& b, size_t* occupied) {
  size_t differ = 0;
  *occupied = 0;
  for (double x = -1.95; x < 5.0; x += 0.1)
    for (double y = -2.95; y < 3.0; y += 0.1)
      for (double z = -0.95; z < 1.0; z += 0.1) {
        const VoxelState s = a.state({x, y, z});
        differ += s != b.state({x, y, z});
        *occupied += s == VoxelState::kOccupied;
      }
  EXPECT_EQ(differ, 0u);
}

TEST(MapBuilderState, RoundTripKeepsOccupancyRevisionStampWindowAndLogOdds) {
  MapBuilder a(MapBuilderConfig{});
  build(&a);
  const std::string state = saved(a);
  EXPECT_EQ(state.rfind("gust_mapping_state 1\nresolution 0.10000000000000001\nstamp_ns 2000000000\nrevision 2\n", 0),
            0u)
      << state.substr(0, 200);

  MapBuilder b(MapBuilderConfig{});
  std::istringstream in(state);
  ASSERT_EQ(b.restore_state(in), "");
  size_t occupied = 0;
  expect_same_occupancy(a, b, &occupied);
  EXPECT_GT(occupied, 500u);  // the wall and the pillar
  EXPECT_EQ(b.state({3.05, 0.0, 0.0}), VoxelState::kOccupied);
  EXPECT_EQ(b.revision(), a.revision());
  EXPECT_EQ(b.latest_stamp(), 2 * kNsPerSec);
  EXPECT_EQ(b.vehicle_position(), a.vehicle_position());
  EXPECT_EQ(b.serialize_window(b.vehicle_position()).octomap_binary,
            a.serialize_window(a.vehicle_position()).octomap_binary);

  // The log-odds came back too: the same next scan changes the same voxels in both.
  const auto pose = pose_at({0.2, 0.4, 0.0}, -0.3);
  const auto pts = synthetic::render(kScene, camera(), pose);
  const InsertSummary sa = a.insert(pts, pose, 3 * kNsPerSec);
  const InsertSummary sb = b.insert(pts, pose, 3 * kNsPerSec);
  EXPECT_EQ(sa.changed_voxels, sb.changed_voxels);
  EXPECT_EQ(a.revision(), b.revision());
  expect_same_occupancy(a, b, &occupied);
  EXPECT_EQ(b.tree().size(), a.tree().size());

  b.skip_revisions(10);
  EXPECT_EQ(b.revision(), a.revision() + 10);
}

TEST(MapBuilderState, EmptyMapRoundTrips) {
  MapBuilder a(MapBuilderConfig{});
  MapBuilder b(MapBuilderConfig{});
  build(&b);
  std::istringstream in(saved(a));
  ASSERT_EQ(b.restore_state(in), "");
  EXPECT_EQ(b.revision(), 0u);
  EXPECT_EQ(b.latest_stamp(), 0);
  EXPECT_EQ(b.state({3.05, 0.0, 0.0}), VoxelState::kUnknown);
}

// b (its own map of one scan) refuses `state`; the message contains `want`; b unchanged.
void expect_refused(const std::string& state, const std::string& want, const MapBuilderConfig& config = {}) {
  MapBuilder b(config);
  scan(&b, pose_at({0, 0, 0}), 7);
  const uint64_t revision = b.revision();
  const auto window = b.serialize_window(b.vehicle_position()).octomap_binary;
  std::istringstream in(state);
  const std::string error = b.restore_state(in);
  EXPECT_NE(error.find(want), std::string::npos) << "error: '" << error << "', wanted '" << want << "'";
  EXPECT_EQ(b.revision(), revision);
  EXPECT_EQ(b.latest_stamp(), 7);
  EXPECT_EQ(b.serialize_window(b.vehicle_position()).octomap_binary, window);
}

TEST(MapBuilderState, RefusesOtherResolutionTruncatedCorruptAndGarbage) {
  MapBuilder a(MapBuilderConfig{});
  build(&a);
  const std::string state = saved(a);
  const size_t body = state.find("fnv1a64");
  ASSERT_NE(body, std::string::npos);

  MapBuilderConfig coarse;
  coarse.resolution = 0.2;
  expect_refused(state, "resolution 0.1 m, this map's is 0.2 m", coarse);

  expect_refused(state.substr(0, state.size() - 100), "truncated: ");
  expect_refused(state.substr(0, body), "bad or missing 'octree_bytes' line");
  expect_refused(state.substr(0, 30), "bad or missing 'resolution' line");
  std::string flipped = state;
  flipped[state.size() - 50] = static_cast<char>(flipped[state.size() - 50] ^ 0x5a);
  expect_refused(flipped, "corrupt: the octree bytes do not match their checksum");
  expect_refused(state + "x", "trailing bytes after the octree");
  std::string bad_revision = state;
  bad_revision.replace(bad_revision.find("revision 2"), 10, "revision x");
  expect_refused(bad_revision, "bad or missing 'revision' line");

  expect_refused("", "not a map state");
  expect_refused("hello world\n\x01\x02\x03", "not a map state");
  expect_refused(std::string(100000, '\xff'), "not a map state");
  expect_refused("gust_mapping_state 2\n", "not a map state");
}

}  // namespace
}  // namespace gust::mapping
