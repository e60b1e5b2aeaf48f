// Consumer-side view of the local occupancy map (frontend, corridor). Decodes the OctoMap
// binary window of an `occupancy_map` sample into a dense voxel grid once, then answers
// queries in O(1) (point) or O(cells touched) (inflated, box, distance). No PCL, no
// OctoMap library: the stream is decoded with bounds and depth checks (octree_binary.hpp).
//
// All positions are metres in the world frame (z up). Voxel v is the cube of edge
// `resolution` with key k = floor(p / resolution) + 32768 per axis (OctoMap's convention).
//
// Unknown-space policy (OccupancyPolicy), defaults and why:
//  - unknown voxels INSIDE the window are FREE. A depth camera leaves most of the window
//    unobserved (behind obstacles, outside the field of view); a local planner that calls
//    that occupied finds no path after the first scan (a depth camera reports no free
//    space along rays without a return, so even open space ahead is mostly unknown).
//    Being optimistic is safe here because the stack replans when newly mapped obstacles
//    hit the path, except right behind a surface: see hidden_depth.
//  - everything OUTSIDE the window is OCCUPIED. The map makes no claim there (far content
//    may have been pruned), so a search must stay inside the window and end at its
//    boundary; treating it as free would let a path leave the mapped region unchecked.
//  - unknown voxels just BEHIND an occupied one, as seen from the vehicle, are OCCUPIED
//    (`hidden_depth`, default 0: off). A depth camera sees an obstacle's near face only;
//    its back is unknown, so "unknown is free" let a path pass a tree close behind its
//    visible surface, through the trunk, until the far face came into view at close
//    range. From every occupied voxel a ray runs away from the viewpoint (the window's
//    centre: the vehicle, MapBuilder::serialize_window) for hidden_depth metres, and the
//    unknown voxels it crosses become occupied; it stops at the first free voxel (the
//    back was seen there) or the window's edge. Only the shadow side grows: the space in
//    front of and beside a surface is unchanged, so gaps seen from the front stay open
//    (an isotropic growth into unknown space closed them: the air beside a tree is mostly
//    unknown too, since rays without a return clear nothing). The released frontend and
//    corridor use 0.5 m (the trees of the scenarios are up to 0.7 m thick).
// All three are configurable per consumer (e.g. a conservative corridor: unknown occupied).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gust/mapping/map_snapshot.hpp"
#include "gust/mapping/octree_binary.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::mapping {

enum class VoxelState : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

enum class UnknownPolicy : uint8_t { kFree, kOccupied };

struct OccupancyPolicy {
  UnknownPolicy unknown_in_window = UnknownPolicy::kFree;    // key `unknown_in_window`
  UnknownPolicy outside_window = UnknownPolicy::kOccupied;  // key `outside_window`
  // m, depth behind every occupied voxel (away from the viewpoint) whose unknown voxels
  // become occupied (state() says so too). Key `hidden_depth`, in [0, 2]; 0: off.
  double hidden_depth = 0.0;

  // Keys `unknown_in_window`, `outside_window`: "free" or "occupied";
  // `hidden_depth`: m in [0, 2]. Throws ConfigError.
  static OccupancyPolicy load(const ConfigNode& node);
  // Absent keys keep `defaults`.
  static OccupancyPolicy load(const ConfigNode& node, const OccupancyPolicy& defaults);
};

class OccupancyView {
 public:
  // Decodes `bytes` (an OctoMap binary stream) for the window [min_bound, max_bound] at
  // `resolution`. Returns nullopt and sets *error (if given) on a bad header, wrong tree
  // type, resolution mismatch, truncated / oversized data, node-count mismatch, an inner
  // node below the leaf depth, or a window that is empty, misaligned or too large.
  static std::optional<OccupancyView> parse(std::span<const uint8_t> bytes, double resolution,
                                            const Eigen::Vector3d& min_bound,
                                            const Eigen::Vector3d& max_bound,
                                            const OccupancyPolicy& policy = {},
                                            std::string* error = nullptr);
  static std::optional<OccupancyView> parse(const MapSnapshot& snapshot,
                                            const OccupancyPolicy& policy = {},
                                            std::string* error = nullptr);

  // Raw map state; Unknown outside the window.
  VoxelState state(const Eigen::Vector3d& p) const;
  bool in_window(const Eigen::Vector3d& p) const;
  // Occupied, or unknown / outside the window as the policy says.
  bool is_occupied(const Eigen::Vector3d& p) const;
  // True when some voxel that is_occupied() calls occupied has its cube within `radius`
  // (m) of p, i.e. a sphere of that radius at p touches it. Scans only the voxels of the
  // sphere's bounding box, pruning rows by distance: ~(2r/res)^3 byte reads at most.
  bool is_occupied_inflated(const Eigen::Vector3d& p, double radius) const;
  // Distance (m) from p to the nearest cube that is_occupied() calls occupied (0 when p is
  // inside one); `max_dist` when none is within max_dist. Brute force over the box
  // p +- max_dist, so keep max_dist small (~1 m: ~8000 cells at 0.1 m).
  double distance_to_nearest(const Eigen::Vector3d& p, double max_dist) const;
  // Centres of the voxels in state Occupied (unknown never included) whose centre lies in
  // [min, max], clipped to the window; ordered x fastest, then y, then z.
  std::vector<Eigen::Vector3d> occupied_centers_in_box(const Eigen::Vector3d& min,
                                                       const Eigen::Vector3d& max) const;

  double resolution() const { return resolution_; }
  Eigen::Vector3d min_bound() const { return box_.min_corner(resolution_); }
  Eigen::Vector3d max_bound() const { return box_.max_corner(resolution_); }
  const OccupancyPolicy& policy() const { return policy_; }
  size_t occupied_count() const { return occupied_count_; }
  size_t free_count() const { return free_count_; }
  // Unknown voxels made occupied by OccupancyPolicy::hidden_depth (included in
  // occupied_count()).
  size_t inferred_count() const { return inferred_count_; }

 private:
  OccupancyView() = default;
  // Index of an in-window key, or -1.
  int64_t index_of(const Key3& k) const;
  bool blocked_key(const Key3& k) const;
  // OccupancyPolicy::hidden_depth from `viewpoint` (m, world); returns the voxels it made
  // occupied.
  size_t infer_hidden_occupied(const Eigen::Vector3d& viewpoint);

  double resolution_ = 0.1;
  double inv_resolution_ = 10.0;
  KeyBox box_;
  std::array<int64_t, 3> dims_{0, 0, 0};
  OccupancyPolicy policy_;
  std::vector<uint8_t> cells_;  // VoxelState per voxel, x fastest
  size_t occupied_count_ = 0;
  size_t free_count_ = 0;
  size_t inferred_count_ = 0;
};

const char* to_string(VoxelState s);

}  // namespace gust::mapping
