// The published local map: what MapBuilder::serialize_window produces and OccupancyView
// consumes. Field for field the content of the `occupancy_map` topic (msg::OccupancyMap).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "gust/core/time.hpp"

namespace gust::mapping {

struct MapSnapshot {
  // OctoMap OcTree binary stream (octomap::AbstractOccupancyOcTree::readBinary reads it):
  // occupied / free leaves only (maximum likelihood), pruned, cropped to the window.
  std::vector<uint8_t> octomap_binary;
  double resolution = 0.0;  // m, voxel edge
  // World frame (m), voxel-aligned outer faces of the window; content outside is absent.
  Eigen::Vector3d min_bound = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_bound = Eigen::Vector3d::Zero();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, world, the requested centre
  uint64_t revision = 0;  // +1 whenever an insertion changed the map's occupied/free state
  TimeNs stamp = 0;       // capture time of the newest inserted cloud (0 before any)
  size_t node_count = 0;  // nodes in the stream (its header's "size")
};

}  // namespace gust::mapping
