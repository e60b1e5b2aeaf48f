#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <limits>

#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/synthetic_depth.hpp"

namespace gust::mapping {
namespace {

using synthetic::Box;
using synthetic::DepthCamera;

Eigen::Isometry3d pose_at(const Eigen::Vector3d& p, double yaw = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = p;
  return t;
}

DepthCamera small_camera() {
  DepthCamera c;
  c.width = 160;
  c.height = 120;
  c.hfov = 60.0 * M_PI / 180.0;
  return c;
}

// Fraction of voxel centres in [lo, hi] (on the 0.1 m grid) whose state is `want`.
double fraction(const MapBuilder& m, Eigen::Vector3d lo, Eigen::Vector3d hi, VoxelState want,
                size_t* count = nullptr) {
  size_t n = 0, ok = 0;
  for (double x = lo.x(); x <= hi.x() + 1e-9; x += 0.1)
    for (double y = lo.y(); y <= hi.y() + 1e-9; y += 0.1)
      for (double z = lo.z(); z <= hi.z() + 1e-9; z += 0.1) {
        ++n;
        ok += m.state({x, y, z}) == want;
      }
  if (count) *count = n;
  return n ? static_cast<double>(ok) / static_cast<double>(n) : 0.0;
}

// A wall whose front face is mid-voxel at x = 3.05 (no boundary ambiguity).
const Box kWall{{3.05, -4.0, -4.0}, {3.25, 4.0, 4.0}};

TEST(MapBuilder, WallScanMarksWallOccupiedSpaceBeforeFreeAndBehindUnknown) {
  MapBuilder m(MapBuilderConfig{});
  const auto pts = synthetic::render({kWall}, small_camera(), pose_at({0, 0, 0}));
  const InsertSummary s = m.insert(pts, pose_at({0, 0, 0}), 42);
  ASSERT_TRUE(s.accepted) << s.brief();
  EXPECT_EQ(s.points_in, 160u * 120u);
  EXPECT_EQ(s.nan_dropped, 0u);
  // The voxel filter keeps about one ray per wall voxel: the visible patch at 3.05 m is
  // ~3.5 x 2.5 m = ~900 voxels of 0.01 m^2, far fewer than the 19200 pixels.
  EXPECT_GT(s.points_after_filter, 500u);
  EXPECT_LT(s.points_after_filter, 1500u);
  EXPECT_EQ(s.occupied_voxels, s.points_after_filter);
  // Wall face voxels (centre x = 3.05) well inside the field of view.
  size_t n = 0;
  EXPECT_GE(fraction(m, {3.05, -1.25, -0.85}, {3.05, 1.25, 0.85}, VoxelState::kOccupied, &n), 0.99);
  EXPECT_GT(n, 400u);
  // Between sensor and wall: free; the ray starts in the sensor voxel.
  EXPECT_GE(fraction(m, {0.45, -0.15, -0.15}, {2.95, 0.15, 0.15}, VoxelState::kFree), 0.99);
  EXPECT_GE(fraction(m, {2.05, -0.95, -0.65}, {2.95, 0.95, 0.65}, VoxelState::kFree), 0.99);
  // Behind the wall and outside the field of view (behind the sensor): unknown.
  EXPECT_DOUBLE_EQ(fraction(m, {3.15, -1.0, -0.8}, {4.5, 1.0, 0.8}, VoxelState::kUnknown), 1.0);
  EXPECT_DOUBLE_EQ(fraction(m, {-2.0, -1.0, -0.5}, {-0.35, 1.0, 0.5}, VoxelState::kUnknown), 1.0);
  EXPECT_EQ(m.revision(), 1u);
  EXPECT_EQ(m.latest_stamp(), 42);
  EXPECT_GT(s.changed_voxels, 1000u);
}

TEST(MapBuilder, RepeatedStaticScanSaturatesAndStopsChangingRevision) {
  MapBuilder m(MapBuilderConfig{});
  const auto pts = synthetic::render({kWall}, small_camera(), pose_at({0, 0, 0}));
  ASSERT_TRUE(m.insert(pts, pose_at({0, 0, 0}), 1).accepted);
  const uint64_t rev = m.revision();
  const InsertSummary s2 = m.insert(pts, pose_at({0, 0, 0}), 2);
  ASSERT_TRUE(s2.accepted);
  EXPECT_EQ(s2.changed_voxels, 0u);  // same scan: the occupied/free picture is unchanged
  EXPECT_EQ(m.revision(), rev);
}

TEST(MapBuilder, RemovedObstacleIsClearedByLaterScans) {
  MapBuilderConfig cfg;
  MapBuilder m(cfg);
  const Box far_wall{{5.05, -4, -3}, {5.25, 4, 3}};
  const Box obstacle{{2.05, -0.3, -0.3}, {2.45, 0.3, 0.3}};
  const auto cam = small_camera();
  const auto with = synthetic::render({far_wall, obstacle}, cam, pose_at({0, 0, 0}));
  const auto without = synthetic::render({far_wall}, cam, pose_at({0, 0, 0}));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(m.insert(with, pose_at({0, 0, 0}), i).accepted);
  const Eigen::Vector3d face_lo{2.05, -0.25, -0.25}, face_hi{2.05, 0.25, 0.25};
  ASSERT_DOUBLE_EQ(fraction(m, face_lo, face_hi, VoxelState::kOccupied), 1.0);
  // Shadowed part of the far wall stays unknown while the obstacle is there.
  ASSERT_EQ(m.state({5.05, 0.0, 0.0}), VoxelState::kUnknown);
  const uint64_t rev = m.revision();
  // 5 hits clamp at P = 0.97 (log-odds 3.48); each miss adds log(0.4/0.6) = -0.405, so 8
  // misses leave it occupied (0.24) and the 9th frees it (-0.17).
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(m.insert(without, pose_at({0, 0, 0}), 10 + i).accepted);
  EXPECT_DOUBLE_EQ(fraction(m, face_lo, face_hi, VoxelState::kOccupied), 1.0);
  ASSERT_TRUE(m.insert(without, pose_at({0, 0, 0}), 20).accepted);
  EXPECT_DOUBLE_EQ(fraction(m, face_lo, face_hi, VoxelState::kFree), 1.0);
  EXPECT_EQ(m.state({5.05, 0.0, 0.0}), VoxelState::kOccupied);  // now seen through the gap
  EXPECT_GT(m.revision(), rev);
}

TEST(MapBuilder, MalformedCloudsAreDroppedWithReasonAndCounted) {
  MapBuilderConfig cfg;
  cfg.max_points = 50000;
  MapBuilder m(cfg);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Eigen::Isometry3d ok_pose = pose_at({0, 0, 1});
  ASSERT_TRUE(m.insert(synthetic::render({kWall}, small_camera(), ok_pose), ok_pose, 1).accepted);
  const size_t tree_size = m.tree().size();
  const uint64_t rev = m.revision();

  auto expect_drop = [&](std::span<const Eigen::Vector3f> pts, const Eigen::Isometry3d& pose,
                         DropReason want) {
    const InsertSummary s = m.insert(pts, pose, 5);
    EXPECT_FALSE(s.accepted) << s.brief();
    EXPECT_EQ(s.drop_reason, want) << to_string(s.drop_reason) << " vs " << to_string(want);
    return s;
  };
  expect_drop({}, ok_pose, DropReason::kEmpty);
  std::vector<Eigen::Vector3f> all_nan(100, Eigen::Vector3f(nan, 0, 1));
  all_nan[7] = {inf, 1, 1};
  all_nan[8] = {1, -inf, 1};
  EXPECT_EQ(expect_drop(all_nan, ok_pose, DropReason::kNoValidPoints).nan_dropped, 100u);
  std::vector<Eigen::Vector3f> too_close(10, Eigen::Vector3f(0.05f, 0, 0));
  expect_drop(too_close, ok_pose, DropReason::kNoValidPoints);
  std::vector<Eigen::Vector3f> absurd(10, Eigen::Vector3f(2, 0, 0));
  absurd[3] = {2000.0f, 0, 0};  // mm sent as m
  expect_drop(absurd, ok_pose, DropReason::kAbsurdRange);
  std::vector<Eigen::Vector3f> huge(50001, Eigen::Vector3f(2, 0, 0));
  expect_drop(huge, ok_pose, DropReason::kTooManyPoints);
  std::vector<Eigen::Vector3f> fine(10, Eigen::Vector3f(2, 0, 0));
  Eigen::Isometry3d nan_pose = ok_pose;
  nan_pose.translation().x() = std::nan("");
  expect_drop(fine, nan_pose, DropReason::kInvalidPose);
  Eigen::Isometry3d nan_rot = ok_pose;
  nan_rot.linear()(1, 2) = std::nan("");
  expect_drop(fine, nan_rot, DropReason::kInvalidPose);
  Eigen::Isometry3d scaled = ok_pose;
  scaled.linear() *= 1.5;
  expect_drop(fine, scaled, DropReason::kInvalidPose);
  expect_drop(fine, pose_at({1e5, 0, 0}), DropReason::kPoseOutOfBounds);
  m.count_drop(DropReason::kMalformed);

  // Nothing reached the map.
  EXPECT_EQ(m.tree().size(), tree_size);
  EXPECT_EQ(m.revision(), rev);
  const MapCounters& c = m.counters();
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.dropped_for(DropReason::kEmpty), 1u);
  EXPECT_EQ(c.dropped_for(DropReason::kNoValidPoints), 2u);
  EXPECT_EQ(c.dropped_for(DropReason::kAbsurdRange), 1u);
  EXPECT_EQ(c.dropped_for(DropReason::kTooManyPoints), 1u);
  EXPECT_EQ(c.dropped_for(DropReason::kInvalidPose), 3u);
  EXPECT_EQ(c.dropped_for(DropReason::kPoseOutOfBounds), 1u);
  EXPECT_EQ(c.dropped_for(DropReason::kMalformed), 1u);
  EXPECT_EQ(c.dropped_total(), 10u);
  EXPECT_EQ(c.nan_points, 100u);
}

TEST(MapBuilder, NanPointsAreRemovedAndTheRestInserted) {
  MapBuilder m(MapBuilderConfig{});
  auto pts = synthetic::render({kWall}, small_camera(), pose_at({0, 0, 0}));
  size_t bad = 0;
  for (size_t i = 0; i < pts.size(); i += 7, ++bad)
    pts[i] = Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0);
  pts.push_back({0.02f, 0, 0});  // closer than min_range
  pts.push_back({9.0f, 0, 0});   // beyond max_range: clears up to 6 m, no hit
  const InsertSummary s = m.insert(pts, pose_at({0, 0, 0}), 3);
  ASSERT_TRUE(s.accepted) << s.brief();
  EXPECT_EQ(s.nan_dropped, bad);
  EXPECT_EQ(s.out_of_range, 1u);
  EXPECT_EQ(s.beyond_max_range, 1u);
  EXPECT_GE(fraction(m, {3.05, -1.0, -0.7}, {3.05, 1.0, 0.7}, VoxelState::kOccupied), 0.99);
  EXPECT_EQ(m.counters().nan_points, bad);
}

TEST(MapBuilder, ContentBeyondWindowIsPrunedWhenConfiguredAndKeptOtherwise) {
  const auto cam = small_camera();
  const Box wall_b{{25.05, -3, -2}, {25.25, 3, 2}};
  for (const bool prune : {true, false}) {
    MapBuilderConfig cfg;
    cfg.prune_outside_window = prune;
    MapBuilder m(cfg);
    ASSERT_TRUE(m.insert(synthetic::render({kWall}, cam, pose_at({0, 0, 0})), pose_at({0, 0, 0}), 1).accepted);
    ASSERT_EQ(m.state({3.05, 0, 0}), VoxelState::kOccupied);
    const size_t size_a = m.tree().size();
    // Fly 22 m along x: the first wall is 19 m behind, far beyond the +-6 m window.
    const auto pose_b = pose_at({22, 0, 0});
    const InsertSummary s = m.insert(synthetic::render({wall_b}, cam, pose_b), pose_b, 2);
    ASSERT_TRUE(s.accepted);
    EXPECT_EQ(s.pruned, prune);
    EXPECT_EQ(m.state({25.05, 0, 0}), VoxelState::kOccupied);
    if (prune) {
      EXPECT_EQ(m.state({3.05, 0, 0}), VoxelState::kUnknown);
      EXPECT_EQ(m.state({1.55, 0, 0}), VoxelState::kUnknown);
      // Every leaf left lies inside the window around the vehicle.
      double max_dx = 0;
      for (auto it = m.tree().begin_leafs(), end = m.tree().end_leafs(); it != end; ++it)
        max_dx = std::max(max_dx, std::abs(it.getX() - 22.0) - 0.5 * it.getSize());
      EXPECT_LE(max_dx, 6.0 + 1e-6);
      EXPECT_LT(m.tree().size(), size_a * 2);
    } else {
      EXPECT_EQ(m.state({3.05, 0, 0}), VoxelState::kOccupied);
      EXPECT_EQ(m.state({1.55, 0, 0}), VoxelState::kFree);
      EXPECT_GT(m.tree().size(), size_a);
    }
  }
}

TEST(MapBuilder, PruningWaitsForTheMargin) {
  MapBuilderConfig cfg;
  cfg.prune_margin = 1.0;
  MapBuilder m(cfg);
  const auto cam = small_camera();
  EXPECT_TRUE(m.insert(synthetic::render({kWall}, cam, pose_at({0, 0, 0})), pose_at({0, 0, 0}), 1).pruned);
  EXPECT_FALSE(m.insert(synthetic::render({kWall}, cam, pose_at({0.5, 0, 0})), pose_at({0.5, 0, 0}), 2).pruned);
  EXPECT_TRUE(m.insert(synthetic::render({kWall}, cam, pose_at({1.0, 0, 0})), pose_at({1.0, 0, 0}), 3).pruned);
}

TEST(MapBuilder, SerializeWindowBoundsCoverTheRequestedBoxOnTheVoxelGrid) {
  MapBuilderConfig cfg;
  cfg.window_half_extent = {6.0, 5.0, 3.0};
  MapBuilder m(cfg);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-50, 50);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng) * 0.1);
    const MapSnapshot s = m.serialize_window(c);
    for (int a = 0; a < 3; ++a) {
      const double h = cfg.window_half_extent[a];
      EXPECT_LE(s.min_bound[a], c[a] - h + 1e-9);
      EXPECT_GT(s.min_bound[a], c[a] - h - 0.1 - 1e-9);
      EXPECT_GE(s.max_bound[a], c[a] + h - 1e-9);
      EXPECT_LT(s.max_bound[a], c[a] + h + 0.1 + 1e-9);
      // Faces on the grid: multiples of the resolution.
      EXPECT_NEAR(s.min_bound[a] * 10.0, std::round(s.min_bound[a] * 10.0), 1e-6);
      EXPECT_NEAR(s.max_bound[a] * 10.0, std::round(s.max_bound[a] * 10.0), 1e-6);
    }
    EXPECT_DOUBLE_EQ(s.resolution, 0.1);
    EXPECT_EQ(s.center, c);
  }
  // Aligned centre: exactly +-h.
  const MapSnapshot s = m.serialize_window({0, 0, 0});
  EXPECT_NEAR((s.min_bound - Eigen::Vector3d(-6, -5, -3)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((s.max_bound - Eigen::Vector3d(6, 5, 3)).norm(), 0.0, 1e-9);
}

TEST(MapBuilder, RevisionIncreasesOnlyWhenTheMapChanges) {
  MapBuilder m(MapBuilderConfig{});
  EXPECT_EQ(m.serialize_window({0, 0, 0}).revision, 0u);
  const auto pts = synthetic::render({kWall}, small_camera(), pose_at({0, 0, 0}));
  m.insert(pts, pose_at({0, 0, 0}), 10);
  const MapSnapshot a = m.serialize_window({0, 0, 0});
  EXPECT_EQ(a.revision, 1u);
  EXPECT_EQ(a.stamp, 10);
  m.insert(std::vector<Eigen::Vector3f>{}, pose_at({0, 0, 0}), 11);  // dropped
  EXPECT_EQ(m.serialize_window({0, 0, 0}).revision, 1u);
  m.insert(synthetic::render({kWall}, small_camera(), pose_at({0, 0.3, 0}, 0.3)), pose_at({0, 0.3, 0}, 0.3), 12);
  EXPECT_EQ(m.serialize_window({0, 0, 0}).revision, 2u);
  m.clear();
  EXPECT_EQ(m.revision(), 3u);
  EXPECT_EQ(m.state({3.05, 0, 0}), VoxelState::kUnknown);
}

}  // namespace
}  // namespace gust::mapping
