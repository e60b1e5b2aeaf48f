// MapBuilder: OctoMap occupancy from depth point clouds, plus the local-window snapshot
// that the mapping component publishes as `occupancy_map`.
//
// Input: one depth cloud = points in the SENSOR frame (m) + the sensor pose (sensor ->
// world, world z up) AT CAPTURE TIME + the capture stamp. The pose travels with the cloud
// (msg::PointCloud carries sensor_position / sensor_orientation, attached by the sim or
// camera driver at capture) rather than being interpolated from `odometry`: it is exact for
// that cloud, it adds no latency waiting for an odometry sample after the capture, and it
// does not couple mapping to the estimator's rate, delay or restarts.
//
// Pipeline of insert():
//  1. validate: empty, too many points, non-finite / non-rigid pose or pose beyond the
//     octree -> cloud dropped with a DropReason; NaN/inf points removed and counted; any
//     finite point beyond absurd_range -> cloud dropped (a corrupt cloud, not a far wall).
//  2. range filter in the sensor frame: < min_range dropped; > max_range kept only to clear
//     free space up to max_clearing_range along its ray (no occupied endpoint).
//  3. transform to world, then PCL VoxelGrid with leaf = resolution. Filtering in the world
//     frame puts the VoxelGrid cells on the OctoMap voxel grid (both floor(p / leaf)), so the
//     filter never moves a point into another map voxel: at most one ray per map voxel.
//  4. discretised ray casting: the endpoint voxels and the voxels crossed by the rays
//     (octomap::computeRayKeys) are collected once into hash sets, occupied beating free,
//     then each voxel is updated exactly once per scan with the hit / miss log-odds,
//     clamped; saturated voxels are skipped without a tree update.
//  5. local window around the vehicle (the sensor position): with prune_outside_window,
//     updates outside the window are skipped and the tree is cropped to the window once
//     the vehicle has moved prune_margin since the last crop.
// No clocks are read except steady_clock to time the stages; no threads; insert never throws.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>

#include "gust/core/time.hpp"
#include "gust/mapping/map_builder_config.hpp"
#include "gust/mapping/map_snapshot.hpp"
#include "gust/mapping/occupancy_view.hpp"

namespace octomap {
class OcTree;
}

namespace gust::mapping {

enum class DropReason : uint8_t {
  kNone = 0,         // accepted
  kEmpty,            // zero points
  kTooManyPoints,    // more than max_points
  kInvalidPose,      // non-finite translation/rotation or rotation not orthonormal
  kPoseOutOfBounds,  // sensor position beyond the octree's key range
  kAbsurdRange,      // a finite point farther than absurd_range
  kNoValidPoints,    // nothing left after NaN removal and the range filter
  kMalformed,        // reported by the caller (count_drop), e.g. point array size mismatch
  kInternalError,    // an exception (e.g. bad_alloc) caught inside insert
  kCount
};
const char* to_string(DropReason r);

// What one insert() did (Ceres-style summary). Point counts refer to the input cloud.
struct InsertSummary {
  bool accepted = false;
  DropReason drop_reason = DropReason::kNone;
  TimeNs stamp = 0;
  size_t points_in = 0;            // points given
  size_t nan_dropped = 0;          // non-finite points removed
  size_t out_of_range = 0;         // closer than min_range, or endpoint beyond the octree
  size_t beyond_max_range = 0;     // farther than max_range: clearing only
  size_t points_after_filter = 0;  // rays cast after the voxel filter (hits + clearing-only)
  size_t occupied_voxels = 0;      // unique endpoint voxels updated as hit
  size_t free_voxels = 0;          // unique traversed voxels updated as miss
  size_t changed_voxels = 0;       // voxels whose occupied/free/unknown state changed
  bool pruned = false;             // the tree was cropped to the window this time
  double filter_ms = 0.0;          // validation + range filter + transform + voxel grid
  double raycast_ms = 0.0;         // ray casting into the voxel key sets
  double update_ms = 0.0;          // tree updates (one per unique voxel)
  double prune_ms = 0.0;           // window crop (0 when not cropped)
  double total_ms = 0.0;
  std::string brief() const;       // one line for logs
};

// Totals since construction (or clear()).
struct MapCounters {
  uint64_t accepted = 0;
  std::array<uint64_t, static_cast<size_t>(DropReason::kCount)> dropped{};  // by reason
  uint64_t nan_points = 0;
  uint64_t out_of_range_points = 0;
  uint64_t dropped_total() const;
  uint64_t dropped_for(DropReason r) const { return dropped[static_cast<size_t>(r)]; }
};

class MapBuilder {
 public:
  // Throws std::invalid_argument naming the field if config.validate() fails.
  explicit MapBuilder(const MapBuilderConfig& config);
  ~MapBuilder();
  MapBuilder(const MapBuilder&) = delete;
  MapBuilder& operator=(const MapBuilder&) = delete;
  MapBuilder(MapBuilder&&) noexcept;
  MapBuilder& operator=(MapBuilder&&) noexcept;

  // Inserts one cloud (see the pipeline above). Never throws: failures are drops.
  InsertSummary insert(std::span<const Eigen::Vector3f> points_sensor,
                       const Eigen::Isometry3d& sensor_pose, TimeNs stamp) noexcept;
  // Counts a cloud the caller rejected before insert (e.g. kMalformed for a message whose
  // point array is not 3 x width x height).
  void count_drop(DropReason reason);

  // The window (config.window_half_extent) around `center` (m, world), voxel-aligned, as
  // an OctoMap binary stream: maximum-likelihood occupied/free leaves, pruned, cropped
  // exactly to the window. Costs one walk over the window's nodes.
  MapSnapshot serialize_window(const Eigen::Vector3d& center) const;

  // Occupancy of the voxel at p straight from the tree (tests, debugging).
  VoxelState state(const Eigen::Vector3d& p) const;
  const octomap::OcTree& tree() const;
  uint64_t revision() const;
  TimeNs latest_stamp() const;
  // Sensor position of the last accepted cloud: the centre of the pruning window.
  Eigen::Vector3d vehicle_position() const;
  const MapCounters& counters() const;
  const MapBuilderConfig& config() const;
  // Forgets the map (revision still increases, so consumers see the change).
  void clear();

  // The whole state, for a restarted mapper to continue the same map: a text header
  //   gust_mapping_state 1 / resolution R / stamp_ns T / revision N / vehicle x y z /
  //   crop_center 0|1 x y z / octree_bytes B fnv1a64 H
  // (one line each) then B bytes of OctoMap node data with the full log-odds
  // (OcTree::writeData), H its FNV-1a 64 checksum. Counters are not saved. Returns "" or
  // what failed (a stream error); never throws.
  std::string save_state(std::ostream& out) const noexcept;
  // Replaces the whole map (tree, revision, latest stamp, window centre) by a state
  // save_state wrote. Refuses, returning why and leaving the map untouched, a state of
  // another format version or resolution, a truncated or corrupt one (size or checksum
  // mismatch) and anything else; "" on success. Counters are kept. Never throws.
  std::string restore_state(std::istream& in) noexcept;
  // Adds n to the revision: a restored map continues above the revisions its previous
  // process may have published after the save.
  void skip_revisions(uint64_t n);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gust::mapping
