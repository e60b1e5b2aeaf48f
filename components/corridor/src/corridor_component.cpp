#include "gust/corridor/corridor_component.hpp"

#include <cmath>
#include <exception>
#include <span>
#include <string>

namespace gust::corridor {

CorridorComponentConfig CorridorComponentConfig::load(const ConfigNode& root) {
  CorridorComponentConfig c;
  c.corridor = CorridorOptions::load(root);
  c.require_map = root.get<bool>("require_map", c.require_map);
  c.map_policy = mapping::OccupancyPolicy::load(root.child("map_policy"), c.map_policy);
  return c;
}

const char* to_string(BuildTrigger t) {
  switch (t) {
    case BuildTrigger::kNone: return "none";
    case BuildTrigger::kNewPath: return "new path";
    case BuildTrigger::kMapBlocked: return "map blocks the corridor";
    case BuildTrigger::kRetryAfterFailure: return "new map after a failed build";
  }
  return "?";
}

CorridorComponent::CorridorComponent(Bus& bus, const CorridorComponentConfig& config)
    : bus_(bus), config_(config), builder_(config.corridor) {
  corridor_pub_ = bus_.advertise<msg::Corridor>("corridor");
  bus_.subscribe<msg::ReferencePath>("reference_path", [this](const msg::ReferencePath& p) { on_path(p); });
  bus_.subscribe<msg::OccupancyMap>("occupancy_map", [this](const msg::OccupancyMap& m) { on_map(m); });
}

void CorridorComponent::on_path(const msg::ReferencePath& path) {
  ++counters_.paths_received;
  const auto& in = path.samples();
  const char* problem = in.empty() ? "no samples" : nullptr;
  size_t bad = 0;
  for (size_t i = 0; !problem && i < in.size(); ++i)
    if (!msgs::to_eigen(in[i].position()).allFinite()) {
      problem = "non-finite sample position";
      bad = i;
    }
  if (problem) {
    ++counters_.paths_dropped;
    if (warn_limiter_.allow(bus_.now()))
      spdlog::warn("corridor: dropped reference_path {}: {} (sample {}; {} paths dropped so far)", path.path_id(),
                   problem, bad, counters_.paths_dropped);
    return;
  }
  samples_.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) samples_[i] = msgs::to_eigen(in[i].position());
  has_path_ = true;
  path_id_ = path.path_id();
  revision_ = 0;
  if (config_.require_map && !view_) {
    waiting_for_map_ = true;
    spdlog::info("corridor: path {} waits for the first occupancy_map", path_id_);
    return;
  }
  build_and_publish(BuildTrigger::kNewPath, /*publish_failure=*/true);
}

void CorridorComponent::on_map(const msg::OccupancyMap& map) {
  ++counters_.maps_received;
  const Eigen::Vector3d lo = msgs::to_eigen(map.min_bound());
  const Eigen::Vector3d hi = msgs::to_eigen(map.max_bound());
  if (view_ && map.revision() == map_revision_ && lo == map_min_ && hi == map_max_) {
    ++counters_.maps_unchanged;
    return;
  }
  std::string error;
  std::optional<mapping::OccupancyView> view;
  if (!std::isfinite(map.resolution()) || !lo.allFinite() || !hi.allFinite()) {
    error = "non-finite resolution or bounds";
  } else {
    try {
      view = mapping::OccupancyView::parse(std::span<const uint8_t>(map.octomap_binary()), map.resolution(), lo, hi,
                                           config_.map_policy, &error);
    } catch (const std::exception& e) {  // e.g. bad_alloc on an absurd window
      error = e.what();
    }
  }
  if (!view) {
    ++counters_.maps_dropped;
    if (warn_limiter_.allow(bus_.now()))
      spdlog::warn("corridor: dropped occupancy_map revision {}: {} (kept the previous map; {} dropped so far)",
                   map.revision(), error, counters_.maps_dropped);
    return;
  }
  view_ = std::move(view);
  map_revision_ = map.revision();
  map_min_ = lo;
  map_max_ = hi;
  if (!has_path_) return;
  if (waiting_for_map_) {
    waiting_for_map_ = false;
    build_and_publish(BuildTrigger::kNewPath, /*publish_failure=*/true);
    return;
  }
  if (corridor_.polytopes.empty()) {
    // The last build failed: the new map may allow one. Another failure is not published
    // again (the latched empty corridor already says it).
    build_and_publish(BuildTrigger::kRetryAfterFailure, /*publish_failure=*/false);
    return;
  }
  int blocked = 0;  // on an allocation failure: rebuild (build_and_publish catches it)
  try {
    collect_obstacles();
    blocked = first_blocked_polytope(corridor_, obstacles_, config_.corridor.polytope.inflation_radius);
  } catch (const std::exception&) {
  }
  if (blocked < 0) {
    ++counters_.maps_kept_corridor;
    return;
  }
  spdlog::info("corridor: map revision {} puts an occupied voxel into polytope {} of path {}: rebuilding",
               map_revision_, blocked, path_id_);
  build_and_publish(BuildTrigger::kMapBlocked, /*publish_failure=*/true);
}

void CorridorComponent::collect_obstacles() {
  obstacles_.clear();
  Eigen::Vector3d lo, hi;
  if (view_ && obstacle_region(samples_, config_.corridor.polytope, &lo, &hi))
    obstacles_ = view_->occupied_centers_in_box(lo, hi);
}

void CorridorComponent::build_and_publish(BuildTrigger trigger, bool publish_failure) {
  ++counters_.builds;
  last_trigger_ = trigger;
  bool ok = false;
  try {
    collect_obstacles();
    ok = builder_.build(samples_, obstacles_, &corridor_, &summary_);
  } catch (const std::exception& e) {  // only allocation failures can get here
    corridor_ = Corridor{};
    summary_ = CorridorSummary{};
    summary_.message = std::string("exception: ") + e.what();
  }
  if (!ok) {
    corridor_ = Corridor{};
    ++counters_.builds_failed;
    if (warn_limiter_.allow(bus_.now()))
      spdlog::warn("corridor: no corridor for path {} ({}): {} ({} failed builds so far)", path_id_,
                   to_string(trigger), summary_.message, counters_.builds_failed);
    if (!publish_failure) return;
  }
  if (trigger != BuildTrigger::kNewPath) ++revision_;
  msg::Corridor m;
  m.header(msgs::make_header(bus_.now(), seq_++, "world"));
  m.path_id(path_id_);
  m.revision(revision_);
  auto& polys = m.polytopes();
  polys.resize(corridor_.polytopes.size());
  for (size_t k = 0; k < corridor_.polytopes.size(); ++k) {
    const Polytope& p = corridor_.polytopes[k];
    auto& hs = polys[k].halfspaces();
    hs.resize(static_cast<size_t>(p.size()));
    for (int i = 0; i < p.size(); ++i) {
      // + 0.0 turns -0 into 0 (echoed YAML reads "x: 0", not "x: -0").
      const Eigen::Vector3d a = p.normals.row(i).transpose().array() + 0.0;
      hs[static_cast<size_t>(i)].normal(msgs::to_msg(a));
      hs[static_cast<size_t>(i)].offset(p.offsets(i));
    }
    polys[k].seed_start(msgs::to_msg(p.seed_start));
    polys[k].seed_end(msgs::to_msg(p.seed_end));
  }
  m.sample_polytope(corridor_.sample_polytope);
  corridor_pub_.publish(m);
  ++counters_.corridors_published;
  if (ok)
    spdlog::debug("corridor: path {} revision {} ({}): {} polytopes over {:.1f} m from {} obstacle points in {:.2f} ms",
                  path_id_, revision_, to_string(trigger), corridor_.polytopes.size(), summary_.path_length_m,
                  obstacles_.size(), summary_.total_us * 1e-3);
}

}  // namespace gust::corridor
