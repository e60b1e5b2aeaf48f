#include <cmath>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/viz/scene.hpp"
#include "gust/core/validate.hpp"

namespace gust::viz {

namespace {
using validate::num;
using validate::issue;
bool rate_ok(double hz) { return std::isfinite(hz) && hz >= 0.1 && hz <= 200.0; }
}  // namespace

std::optional<ConfigIssue> SceneOptions::validate() const {
  const std::pair<const char*, double> rates[] = {
      {"map_hz", map_hz},           {"pose_hz", pose_hz},   {"trail_hz", trail_hz},   {"prediction_hz", prediction_hz},
      {"corridor_hz", corridor_hz}, {"path_hz", path_hz},   {"force_hz", force_hz},   {"status_hz", status_hz}};
  for (const auto& [key, hz] : rates)
    if (!rate_ok(hz)) return issue(key, hz, "in [0.1, 200] Hz");
  if (trail_max_points < 2 || trail_max_points > 100000)
    return issue("trail_max_points", trail_max_points, "in [2, 100000]");
  if (!(std::isfinite(trail_min_spacing_m) && trail_min_spacing_m >= 0 && trail_min_spacing_m <= 10))
    return issue("trail_min_spacing_m", trail_min_spacing_m, "in [0, 10] m");
  if (max_voxels < 0 || max_voxels > 1000000) return issue("max_voxels", max_voxels, "in [0, 1000000]");
  if (events_kept < 0 || events_kept > 1000) return issue("events_kept", events_kept, "in [0, 1000]");
  if (path_max_points < 2 || path_max_points > 100000)
    return issue("path_max_points", path_max_points, "in [2, 100000]");
  if (!(std::isfinite(polytope_clip_m) && polytope_clip_m >= 1 && polytope_clip_m <= 1000))
    return issue("polytope_clip_m", polytope_clip_m, "in [1, 1000] m");
  return std::nullopt;
}

SceneOptions SceneOptions::load(const ConfigNode& node) {
  SceneOptions c;
  c.map_hz = node.get<double>("map_hz", c.map_hz, positive());
  c.pose_hz = node.get<double>("pose_hz", c.pose_hz, positive());
  c.trail_hz = node.get<double>("trail_hz", c.trail_hz, positive());
  c.prediction_hz = node.get<double>("prediction_hz", c.prediction_hz, positive());
  c.corridor_hz = node.get<double>("corridor_hz", c.corridor_hz, positive());
  c.path_hz = node.get<double>("path_hz", c.path_hz, positive());
  c.force_hz = node.get<double>("force_hz", c.force_hz, positive());
  c.status_hz = node.get<double>("status_hz", c.status_hz, positive());
  c.trail_max_points = node.get<int>("trail_max_points", c.trail_max_points, positive_int());
  c.trail_min_spacing_m = node.get<double>("trail_min_spacing_m", c.trail_min_spacing_m, non_negative());
  c.max_voxels = node.get<int>("max_voxels", c.max_voxels);
  c.events_kept = node.get<int>("events_kept", c.events_kept);
  c.path_max_points = node.get<int>("path_max_points", c.path_max_points, positive_int());
  c.polytope_clip_m = node.get<double>("polytope_clip_m", c.polytope_clip_m, positive());
  if (const auto bad = c.validate()) node.fail(bad->key, bad->message);
  return c;
}

}  // namespace gust::viz
