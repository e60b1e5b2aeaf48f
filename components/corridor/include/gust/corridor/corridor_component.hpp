// CorridorComponent: the gust_corridor process around CorridorBuilder.
//
// Inputs
//   reference_path (msg::ReferencePath, latched): every new path is covered at once with
//     the current map. A path with no samples or a non-finite sample position is dropped
//     and counted (the previous corridor stays latched).
//   occupancy_map (msg::OccupancyMap, latched): decoded with OccupancyView::parse (policy
//     `map_policy`: hidden_depth 0.5 m behind each seen surface is an obstacle). A map
//     that does not parse (or has a non-finite resolution / bounds) is dropped and counted;
//     the previous map is kept. A map with the same revision and window as the current one
//     is not decoded again (mapping's heartbeat). A new map triggers a rebuild of the
//     current path only when one of its occupied voxel centres in obstacle_region(path)
//     comes closer to some polytope than polytope.inflation_radius
//     (first_blocked_polytope); otherwise the corridor is kept as is. When the current
//     path has no corridor (its build failed), every new map retries the build.
// Output
//   corridor (msg::Corridor, latched): path_id of the covered path; revision 0 for the
//     first build of a path, +1 per rebuild of the same path; polytopes as unit outward
//     normals + offsets (a . p <= b) with their seed segments; sample_polytope with one
//     entry per path sample. Stamp = bus time of the build.
//   A FAILED build (path through an inflated obstacle, polytope limit, numerical failure)
//     publishes the path's corridor with NO polytopes and an empty sample_polytope: the
//     IDL has no validity field, and a usable corridor always has >= 1 polytope and one
//     entry per sample, so "empty" is unambiguous. Keeping the previous corridor latched
//     instead would be unsafe after a map change (that corridor is known to be blocked),
//     and for a new path it would leave consumers without an answer for that path_id.
//     Failures are counted and logged (rate-limited) with the builder's message.
// Obstacles are occupied voxel CENTRES (unknown space is not an obstacle, the
// OccupancyView policy of the frontend): a voxel cube reaches up to half its diagonal
// (0.087 m at 0.1 m) closer than its centre, so choose polytope.inflation_radius with
// that in mind. Without any map yet a path waits for the first map (`require_map`, the
// default; then it is built at once), or, with require_map false, gets a corridor from the
// local boxes alone (what an empty map would give), rebuilt when a map with obstacles in
// it arrives.
// Parameters: CorridorComponentConfig = CorridorOptions (config/corridor.yaml).
// Time budget: well inside the 100 ms map period. A build costs ~0.1-0.3 ms per polytope
// (bench/corridor; 0.25 ms for the 5 m, 2-polytope test path), decoding the 12 x 12 x 6 m
// window at 0.1 m ~0.7 ms (test map), the map-change check one pass over the occupied
// voxels near the path. Handlers never throw.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/corridor/corridor_builder.hpp"
#include "gust/mapping/occupancy_view.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::corridor {

struct CorridorComponentConfig {
  CorridorOptions corridor;  // the whole file (top-level keys of config/corridor.yaml)
  // true (the safe default): no corridor before the first occupancy_map. A restarted
  // gust_corridor may get the latched path before the latched map; a corridor from the
  // local boxes alone would then cross obstacles the NMPC must respect. false: build from
  // the boxes alone until a map arrives (bring-up without mapping). Key `require_map`.
  bool require_map = true;
  // How the map is read (occupancy_view.hpp), section `map_policy`. Unknown voxels up to
  // 0.5 m behind a seen surface are obstacles, as for the frontend: a polytope never
  // reaches into the unseen back of an obstacle the path was planned around. The
  // frontend's hidden_depth must be >= this one (its paths then always get a corridor).
  mapping::OccupancyPolicy map_policy{mapping::UnknownPolicy::kFree, mapping::UnknownPolicy::kOccupied, 0.5};

  // Reads the whole file; throws ConfigError naming the key.
  static CorridorComponentConfig load(const ConfigNode& root);
};

// Why the last corridor was (re)built.
enum class BuildTrigger { kNone, kNewPath, kMapBlocked, kRetryAfterFailure };
const char* to_string(BuildTrigger t);

struct CorridorComponentCounters {
  uint64_t paths_received = 0;
  uint64_t paths_dropped = 0;     // empty or non-finite
  uint64_t maps_received = 0;
  uint64_t maps_dropped = 0;      // did not parse
  uint64_t maps_unchanged = 0;    // same revision and window: not decoded
  uint64_t maps_kept_corridor = 0;  // decoded, no occupied voxel near the corridor
  uint64_t builds = 0;            // every build attempt
  uint64_t builds_failed = 0;     // published as an empty corridor (once per failure streak)
  uint64_t corridors_published = 0;
};

class CorridorComponent {
 public:
  // Throws std::invalid_argument on invalid options (bad config fails at construction).
  CorridorComponent(Bus& bus, const CorridorComponentConfig& config);

  const CorridorComponentCounters& counters() const { return counters_; }
  // The current corridor (empty when the last build failed or nothing was built yet).
  const Corridor& corridor() const { return corridor_; }
  const CorridorSummary& last_summary() const { return summary_; }
  BuildTrigger last_trigger() const { return last_trigger_; }
  bool has_map() const { return view_.has_value(); }

 private:
  void on_path(const msg::ReferencePath& path);
  void on_map(const msg::OccupancyMap& map);
  // Builds the corridor of samples_ with the current map and publishes it (a failure only
  // when publish_failure).
  void build_and_publish(BuildTrigger trigger, bool publish_failure);
  // Occupied voxel centres of the current map that can shape the corridor of samples_.
  void collect_obstacles();

  Bus& bus_;
  CorridorComponentConfig config_;
  CorridorBuilder builder_;
  Publisher<msg::Corridor> corridor_pub_;

  std::optional<mapping::OccupancyView> view_;
  uint64_t map_revision_ = 0;
  Eigen::Vector3d map_min_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d map_max_ = Eigen::Vector3d::Zero();

  bool has_path_ = false;
  bool waiting_for_map_ = false;  // a path arrived before the first map (require_map)
  uint32_t path_id_ = 0;
  uint32_t revision_ = 0;  // of the corridor of path_id_
  std::vector<Eigen::Vector3d> samples_;
  std::vector<Eigen::Vector3d> obstacles_;  // reused buffer

  Corridor corridor_;
  CorridorSummary summary_;
  BuildTrigger last_trigger_ = BuildTrigger::kNone;
  CorridorComponentCounters counters_;
  uint32_t seq_ = 0;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::corridor
