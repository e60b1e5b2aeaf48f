#include "gust/mapping/map_builder_config.hpp"

#include <cmath>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::mapping {

namespace {
using validate::num;
using validate::issue;
bool open_unit(double v, double lo, double hi) { return std::isfinite(v) && v > lo && v < hi; }
}  // namespace

std::optional<ConfigIssue> MapBuilderConfig::validate() const {
  if (!(std::isfinite(resolution) && resolution >= 0.01 && resolution <= 2.0))
    return issue("resolution", resolution, "in [0.01, 2] m");
  if (!(std::isfinite(min_range) && min_range >= 0)) return issue("min_range", min_range, ">= 0");
  if (!(std::isfinite(max_range) && max_range > min_range))
    return issue("max_range", max_range, "> min_range (" + num(min_range) + ")");
  if (max_range > 200.0 * resolution)
    return issue("max_range", max_range,
                 "<= 200 x resolution (" + num(200.0 * resolution) + " m): bounds the ray grid");
  if (!(std::isfinite(max_clearing_range) && max_clearing_range > 0 &&
        max_clearing_range <= max_range))
    return issue("max_clearing_range", max_clearing_range,
                 "in (0, max_range] (max_range = " + num(max_range) + ")");
  if (!(std::isfinite(absurd_range) && absurd_range >= max_range))
    return issue("absurd_range", absurd_range, ">= max_range (" + num(max_range) + ")");
  if (max_points <= 0) return issue("max_points", max_points, "> 0");
  if (!std::isfinite(voxel_filter_leaf) || (voxel_filter_leaf >= 0 && voxel_filter_leaf < 0.005 &&
                                            voxel_filter_leaf != 0.0))
    return issue("voxel_filter_leaf", voxel_filter_leaf, "0 (off) or >= 0.005 m");
  if (voxel_filter_leaf > 4.0 * resolution)
    return issue("voxel_filter_leaf", voxel_filter_leaf,
                 "<= 4 x resolution (" + num(4.0 * resolution) + ")");
  if (!open_unit(prob_hit, 0.5, 1.0)) return issue("prob_hit", prob_hit, "in (0.5, 1)");
  if (!open_unit(prob_miss, 0.0, 0.5)) return issue("prob_miss", prob_miss, "in (0, 0.5)");
  if (!open_unit(clamp_min, 0.0, 0.5)) return issue("clamp_min", clamp_min, "in (0, 0.5)");
  if (!open_unit(clamp_max, 0.5, 1.0)) return issue("clamp_max", clamp_max, "in (0.5, 1)");
  if (!open_unit(occupied_threshold, clamp_min, clamp_max))
    return issue("occupied_threshold", occupied_threshold,
                 "in (clamp_min, clamp_max) = (" + num(clamp_min) + ", " + num(clamp_max) + ")");
  for (int a = 0; a < 3; ++a)
    if (!(std::isfinite(window_half_extent[a]) && window_half_extent[a] >= resolution &&
          window_half_extent[a] <= 100.0))
      return issue("window_half_extent", window_half_extent[a],
                   "in [resolution, 100] m on every axis");
  if (!(std::isfinite(prune_margin) && prune_margin >= 0))
    return issue("prune_margin", prune_margin, ">= 0");
  return std::nullopt;
}

MapBuilderConfig MapBuilderConfig::load(const ConfigNode& node) {
  MapBuilderConfig c;
  c.resolution = node.get<double>("resolution", c.resolution, positive());
  c.min_range = node.get<double>("min_range", c.min_range, non_negative());
  c.max_range = node.get<double>("max_range", c.max_range, positive());
  c.max_clearing_range = node.get<double>("max_clearing_range", c.max_range, positive());
  c.absurd_range = node.get<double>("absurd_range", c.absurd_range, positive());
  c.max_points = node.get<int>("max_points", c.max_points, positive_int());
  c.voxel_filter_leaf = node.get<double>("voxel_filter_leaf", c.resolution, non_negative());
  c.prob_hit = node.get<double>("prob_hit", c.prob_hit);
  c.prob_miss = node.get<double>("prob_miss", c.prob_miss);
  c.clamp_min = node.get<double>("clamp_min", c.clamp_min);
  c.clamp_max = node.get<double>("clamp_max", c.clamp_max);
  c.occupied_threshold = node.get<double>("occupied_threshold", c.occupied_threshold);
  c.window_half_extent =
      node.get<Eigen::Vector3d>("window_half_extent", c.window_half_extent, non_negative_vec());
  c.prune_outside_window = node.get<bool>("prune_outside_window", c.prune_outside_window);
  c.prune_margin = node.get<double>("prune_margin", c.prune_margin, non_negative());
  if (const auto bad = c.validate()) node.fail(bad->key, bad->message);
  return c;
}

}  // namespace gust::mapping
