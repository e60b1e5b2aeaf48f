// MappingComponent: the gust_mapping process around MapBuilder.
//
// Inputs
//   depth_points (msg::PointCloud, sensor class): each cloud is inserted at once, with the
//     sensor pose it carries (see map_builder.hpp for why the pose comes with the cloud).
//     Malformed clouds (point array not 3 x N, or not width x height points) are dropped,
//     counted and warned about at most once a second.
// Outputs
//   occupancy_map (msg::OccupancyMap, latched): the local window around the newest sensor
//     position. Published right after an insertion that changed the map, at most
//     `max_publish_rate_hz`; a change held back by that limit goes out on the next tick
//     of a timer at the same rate. `heartbeat_s` republishes an unchanged map so a
//     consumer that lost it recovers even without transient-local.
// State across restarts (`state_file`, off when ""): a restarted mapper must not start
//   from an empty map, because unknown space counts as free to the frontend and corridor
//   (a new path was planned through a wall the new map had not seen yet). So a bus timer
//   writes MapBuilder::save_state every `state_period_s` (when a scan was integrated
//   since the last write) to FILE.tmp and renames it onto FILE (atomic: a kill mid-write leaves the previous state); a failed write is counted
//   (state_write_failures) and warned about at most once every 10 s, never thrown. At
//   construction the file is restored when it exists, parses (same resolution, intact)
//   and the stamp of its last scan is within `state_max_age_s` of bus.now() (neither
//   older nor in the future: the bus clock and the file's stamp, no other clock);
//   otherwise the map starts empty and an info line names the file and why. A restored
//   map's revision continues above the saved one by one per millisecond of bus time since
//   the saved stamp (a bound on the revisions the previous process can have published
//   after its last save: one per cloud), so consumers never see the revision go back,
//   and it is published at once so the frontend and corridor have it.
// Parameters: MappingComponentConfig (config/mapping.yaml).
// Time budget: insert + serialize of a 320x240 cloud well under the 66 ms cloud period
// (bench/mapping measures it).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/mapping/map_builder.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::mapping {

struct MappingComponentConfig {
  MapBuilderConfig map;              // section `map`
  double max_publish_rate_hz = 10.0; // `max_publish_rate_hz`, in [0.5, 50]
  double heartbeat_s = 1.0;          // `heartbeat_s`, in [0.1, 60]
  std::string state_file;            // `state_file`, "" = no state across restarts
  double state_period_s = 1.0;       // `state_period_s`, in [0.1, 60]
  double state_max_age_s = 5.0;      // `state_max_age_s`, in [0.1, 3600], >= state_period_s

  // Reads the whole file (top-level keys above); throws ConfigError.
  static MappingComponentConfig load(const ConfigNode& root);
};

class MappingComponent {
 public:
  MappingComponent(Bus& bus, const MappingComponentConfig& config);

  const MapBuilder& builder() const { return builder_; }
  uint64_t malformed_clouds() const { return malformed_; }
  uint64_t published_maps() const { return published_; }
  // Whether construction restored the state file, and why not ("" when restored or off).
  bool restored_state() const { return restored_; }
  const std::string& state_not_restored_reason() const { return not_restored_; }
  uint64_t state_writes() const { return state_writes_; }
  uint64_t state_write_failures() const { return state_write_failures_; }

 private:
  void on_cloud(const msg::PointCloud& cloud);
  void on_tick();
  void publish(TimeNs now);
  void restore_state();
  void write_state();

  Bus& bus_;
  MappingComponentConfig config_;
  MapBuilder builder_;
  Publisher<msg::OccupancyMap> map_pub_;
  std::vector<Eigen::Vector3f> points_;  // reused conversion buffer
  uint64_t published_revision_ = 0;
  bool published_any_ = false;
  TimeNs last_publish_ = 0;
  uint64_t malformed_ = 0;
  uint64_t published_ = 0;
  uint32_t seq_ = 0;
  RateLimiter warn_limiter_{kNsPerSec};
  bool restored_ = false;
  std::string not_restored_;
  uint64_t state_writes_ = 0;
  uint64_t state_write_failures_ = 0;
  TimeNs written_stamp_ = 0;  // latest_stamp of the last state written (or restored)
  RateLimiter state_warn_limiter_{10 * kNsPerSec};
};

}  // namespace gust::mapping
