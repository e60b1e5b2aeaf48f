// Configuration of MapBuilder: a plain struct with documented defaults, loaded from the
// mapping YAML (config/mapping.yaml, node `map`) by MapBuilderConfig::load.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "gust/core/validate.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::mapping {

using ConfigIssue = gust::ConfigIssue;  // gust/core/validate.hpp

struct MapBuilderConfig {
  double resolution = 0.1;      // m, voxel edge; key `resolution`, in [0.01, 2]
  double min_range = 0.1;       // m, closer points dropped (propellers, lens); `min_range`
  // m, farther points are not marked occupied; `max_range`, <= 200 x resolution (the
  // per-scan ray grid is (2 max_range / resolution)^3 bits).
  double max_range = 6.0;
  // m, a point beyond max_range only proves free space up to this length along its ray;
  // in (0, max_range]. Key `max_clearing_range`.
  double max_clearing_range = 6.0;
  // m, a finite point farther than this means a corrupt cloud (e.g. mm sent as m): the
  // whole cloud is dropped. Key `absurd_range`.
  double absurd_range = 1000.0;
  // Clouds with more points are dropped (protects the pipeline); `max_points`.
  int max_points = 4'000'000;
  // m, PCL VoxelGrid leaf; < 0 means "= resolution" (the default), 0 disables the filter.
  // Key `voxel_filter_leaf` (absent = resolution).
  double voxel_filter_leaf = -1.0;
  double prob_hit = 0.7;              // P(occupied | hit), (0.5, 1); `prob_hit`
  double prob_miss = 0.4;             // P(occupied | ray passes), (0, 0.5); `prob_miss`
  double clamp_min = 0.12;            // lower clamping probability, (0, 0.5); `clamp_min`
  double clamp_max = 0.97;            // upper clamping probability, (0.5, 1); `clamp_max`
  double occupied_threshold = 0.5;    // P above which a voxel is occupied; `occupied_threshold`
  // m, local window half extents around the vehicle (x, y, z); `window_half_extent`.
  Eigen::Vector3d window_half_extent{6.0, 6.0, 3.0};
  // true: content farther than window + prune_margin from the vehicle is deleted and
  // updates outside the window are skipped (bounded memory and time). false: kept, the
  // map grows with the flight (only serialize_window crops). `prune_outside_window`.
  bool prune_outside_window = true;
  // m, hysteresis: pruning rebuilds the tree only once the vehicle moved this far since the
  // last prune (a rebuild costs ~the window's node count). `prune_margin`, >= 0.
  double prune_margin = 1.0;

  double filter_leaf() const { return voxel_filter_leaf < 0 ? resolution : voxel_filter_leaf; }

  // First field that breaks its rule (single-field and cross-field), or nullopt.
  std::optional<ConfigIssue> validate() const;

  // Reads the keys above from `node` (all optional); throws gust::ConfigError naming the
  // file, key, value and rule on a bad value or a failed validate().
  static MapBuilderConfig load(const ConfigNode& node);
};

}  // namespace gust::mapping
