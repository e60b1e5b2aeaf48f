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
// Parameters: MappingComponentConfig (config/mapping.yaml).
// Time budget: insert + serialize of a 320x240 cloud well under the 66 ms cloud period
// (bench/mapping measures it).
#pragma once

#include <memory>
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

  // Reads the whole file (top-level keys above); throws ConfigError.
  static MappingComponentConfig load(const ConfigNode& root);
};

class MappingComponent {
 public:
  MappingComponent(Bus& bus, const MappingComponentConfig& config);

  const MapBuilder& builder() const { return builder_; }
  uint64_t malformed_clouds() const { return malformed_; }
  uint64_t published_maps() const { return published_; }

 private:
  void on_cloud(const msg::PointCloud& cloud);
  void on_tick();
  void publish(TimeNs now);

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
};

}  // namespace gust::mapping
