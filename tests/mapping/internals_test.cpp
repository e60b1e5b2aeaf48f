// White-box checks of the builder's private fast paths against OctoMap's own routines.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <random>
#include <set>

#include "gust_octree.hpp"

namespace gust::mapping::detail {
namespace {

Key3 k3(const octomap::OcTreeKey& k) { return {k.k[0], k.k[1], k.k[2]}; }

TEST(Internals, BatchedUpdatesBuildTheSameTreeAsOctomapUpdateNode) {
  GustOcTree ours(0.1);
  octomap::OcTree theirs(0.1);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> coord(-40, 40);
  std::bernoulli_distribution hit(0.3);
  std::vector<uint64_t> updates;
  size_t changed_total = 0;
  for (int round = 0; round < 25; ++round) {
    // Unique keys per round, clustered so pruning and saturation both happen.
    std::set<std::array<int, 3>> keys;
    while (keys.size() < 3000) keys.insert({coord(rng) / (round % 3 + 1), coord(rng), coord(rng) / 4});
    updates.clear();
    size_t expected_changes = 0;
    for (const auto& c : keys) {
      const octomap::OcTreeKey k = theirs.coordToKey(0.1 * c[0] + 0.05, 0.1 * c[1] + 0.05, 0.1 * c[2] + 0.05);
      const bool h = hit(rng) || c[0] > 30;
      const octomap::OcTreeNode* before = theirs.search(k);
      const int sb = before ? (theirs.isNodeOccupied(before) ? 2 : 1) : 0;
      const octomap::OcTreeNode* after = theirs.updateNode(k, h);
      expected_changes += (theirs.isNodeOccupied(after) ? 2 : 1) != sb;
      updates.push_back(morton(k3(k)) | (h ? kHitBit : 0));
    }
    const size_t changed = ours.apply_updates(&updates);
    EXPECT_EQ(changed, expected_changes) << "round " << round;
    changed_total += changed;
    ASSERT_TRUE(static_cast<const octomap::OcTree&>(ours) == theirs) << "round " << round;
  }
  EXPECT_GT(changed_total, 3000u);
  EXPECT_EQ(ours.size(), theirs.size());
}

TEST(Internals, RayGridTraceVisitsTheSameVoxelsAsComputeRayKeys) {
  octomap::OcTree t(0.1);
  RayGrid grid(64);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d origin(0.337, -1.21, 0.98);
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d dir(u(rng), u(rng), u(rng));
    if (i % 10 == 0) dir.z() = 0;  // axis-parallel components
    if (dir.norm() < 1e-3) continue;
    const Eigen::Vector3d end = origin + dir.normalized() * (6.0 * std::abs(u(rng)));
    const Key3 end_key = coord_to_key(end, 10.0);
    grid.reset(coord_to_key(origin, 10.0));
    ASSERT_TRUE(grid.trace(origin, end, end_key, 0.1));
    std::set<Key3> ours;
    for (uint32_t c : grid.free_cells()) ours.insert(grid.key_of(c));
    octomap::KeyRay ray;
    ASSERT_TRUE(t.computeRayKeys(octomap::point3d(origin.x(), origin.y(), origin.z()),
                                 octomap::point3d(end.x(), end.y(), end.z()), ray));
    std::set<Key3> theirs;
    for (const auto& k : ray) theirs.insert(k3(k));
    // Same length, end voxel excluded, connected path from the sensor voxel.
    EXPECT_EQ(ours.size(), theirs.size()) << i;
    EXPECT_EQ(ours.count(end_key), 0u);
    const Key3 start = coord_to_key(origin, 10.0);
    const int32_t manhattan = std::abs(end_key[0] - start[0]) + std::abs(end_key[1] - start[1]) +
                              std::abs(end_key[2] - start[2]);
    EXPECT_EQ(static_cast<int32_t>(ours.size()), manhattan);
    if (manhattan > 0) {
      EXPECT_EQ(ours.count(start), 1u);
    }
    // Both trace the same line: they may differ only where the line passes within
    // rounding of a voxel edge, so nearly all voxels agree.
    size_t common = 0;
    for (const Key3& k : ours) common += theirs.count(k);
    EXPECT_GE(common + 2, ours.size()) << i;
  }
}

}  // namespace
}  // namespace gust::mapping::detail
