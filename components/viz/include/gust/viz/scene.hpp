// The viewer's scene model (no DDS, no bus): the latest of everything gust_viz draws, and
// the thinning that turns a stream of inputs into a bounded stream of JSON updates.
//
// Inputs come in at their own rates (map 10 Hz, prediction 20 Hz, ground truth 100 Hz);
// each input marks its channel dirty. take_due(now) encodes every dirty channel whose
// minimum period has passed since it was last sent, so the page receives at most
// options.<channel>_hz updates per second per channel, always of the newest state.
// Expensive conversions (voxel list, polytope meshes, ellipsoid axes) run only when a
// channel is encoded, never per input. The trail is bounded (trail_max_points, oldest
// dropped) and thinned in space (trail_min_spacing_m).
//
// Channels (the JSON "type" of each update; docs/viewer.md lists the fields):
//   map, pose, trail, path, corridor, prediction, force, status, zones, events.
// Time is data: every input carries its stamp, take_due gets `now` from the caller.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "gust/core/time.hpp"
#include "gust/core/validate.hpp"
#include "gust/viz/geometry.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::viz {

using ConfigIssue = gust::ConfigIssue;  // gust/core/validate.hpp

// config/viz.yaml (all keys optional; these are the defaults).
struct SceneOptions {
  double map_hz = 2.0;          // voxel list: the heaviest update (thousands of boxes)
  double pose_hz = 30.0;        // vehicle pose, a_cmd, true force, clearance
  double trail_hz = 5.0;        // the whole trail
  double prediction_hz = 15.0;  // NMPC horizon with the safe ellipsoids
  double corridor_hz = 5.0;
  double path_hz = 5.0;
  double force_hz = 10.0;       // estimated vs true force
  double status_hz = 10.0;      // FSM state, sim events
  int trail_max_points = 2000;
  double trail_min_spacing_m = 0.05;
  int max_voxels = 40000;        // more occupied voxels than this: the nearest to the vehicle
  int events_kept = 20;          // newest sim events shown
  int path_max_points = 2000;    // reference path subsampled to at most this
  double polytope_clip_m = 50.0; // polytopes clipped to +- this box around their seed

  std::optional<ConfigIssue> validate() const;
  // Keys as the field names; throws ConfigError naming the key.
  static SceneOptions load(const ConfigNode& node);
};

struct WindZone {
  std::string name;
  Eigen::Vector3d min{0, 0, 0};
  Eigen::Vector3d max{0, 0, 0};
  Eigen::Vector3d force{0, 0, 0};  // m/s^2, mass-normalised, world (as configured)
};

struct TrailPoint {
  double t_s = 0.0;
  Eigen::Vector3d position{0, 0, 0};
  double a_cmd_norm = std::numeric_limits<double>::quiet_NaN();  // m/s^2; NaN: unknown
};

// One NMPC stage: position and the safe ellipsoid shape Q (xx xy xz yy yz zz, m^2).
struct PredictionStage {
  Eigen::Vector3d position{0, 0, 0};
  std::array<double, 6> q{0, 0, 0, 0, 0, 0};
};

struct SceneEvent {
  double t_s = 0.0;
  std::string kind;
  std::string description;
  Eigen::Vector3d position{0, 0, 0};
};

struct SceneUpdate {
  std::string channel;  // = the JSON "type"
  std::string json;     // one JSON object
};

// Counts of what the scene holds (what the page should end up drawing).
struct SceneCounts {
  size_t voxels = 0;
  size_t trail_points = 0;
  size_t path_points = 0;
  size_t polytopes = 0;
  size_t ellipsoids = 0;
  size_t zones = 0;
  size_t events = 0;
  uint64_t inputs = 0;   // set_* / add_* calls
  uint64_t updates = 0;  // updates encoded by take_due
};

class Scene {
 public:
  // Aborts on invalid options (check validate() / load first).
  explicit Scene(const SceneOptions& options);

  // Occupied voxel centres of the latest map window.
  void set_map(TimeNs stamp, uint64_t revision, double resolution, std::vector<Eigen::Vector3d> occupied_centers,
               const Eigen::Vector3d& window_min, const Eigen::Vector3d& window_max);
  // The estimator's pose (the vehicle as the stack sees it).
  void set_odometry(TimeNs stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                    const Eigen::Quaterniond& orientation);
  // The sim's truth: the trail follows it once it is present (else odometry does).
  void set_ground_truth(TimeNs stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                        const Eigen::Quaterniond& orientation, const Eigen::Vector3d& force_true,
                        const Eigen::Vector3d& a_cmd, double clearance_m);
  void set_reference_path(TimeNs stamp, uint32_t path_id, std::vector<Eigen::Vector3d> positions);
  void set_corridor(TimeNs stamp, uint32_t path_id, uint32_t revision, std::vector<std::vector<Halfspace>> polytopes);
  void set_prediction(TimeNs stamp, uint32_t path_id, double dt, std::vector<PredictionStage> stages);
  void set_force_estimate(TimeNs stamp, const Eigen::Vector3d& force, const Eigen::Vector3d& sigma, bool valid);
  void set_planner_state(TimeNs stamp, const std::string& state, const std::string& reason, uint32_t replans);
  void add_event(TimeNs stamp, const std::string& kind, const std::string& description,
                 const Eigen::Vector3d& position);
  void set_wind_zones(std::vector<WindZone> zones);
  // Free text shown in the page header (scenario name, mode).
  void set_title(const std::string& title);

  // The updates due at `now` (bus time), at most one per channel, newest state.
  std::vector<SceneUpdate> take_due(TimeNs now);
  // Every channel that has ever had data, encoded now, ignoring the rate limits (tests,
  // and a fresh page that must see the whole scene at once).
  std::vector<SceneUpdate> encode_all();

  SceneCounts counts() const;
  const std::deque<TrailPoint>& trail() const { return trail_; }
  const SceneOptions& options() const { return options_; }

 private:
  enum Channel { kMap, kPose, kTrail, kPath, kCorridor, kPrediction, kForce, kStatus, kZones, kEvents, kChannels };
  static const char* channel_name(int c);
  double channel_hz(int c) const;
  void touch(int c);
  void append_trail(TimeNs stamp, const Eigen::Vector3d& p, double a_cmd_norm);
  std::string encode(int c);

  SceneOptions options_;
  std::string title_;

  // map
  TimeNs map_stamp_ = 0;
  uint64_t map_revision_ = 0;
  double map_resolution_ = 0.1;
  std::vector<Eigen::Vector3d> voxels_;
  Eigen::Vector3d map_min_{0, 0, 0}, map_max_{0, 0, 0};
  size_t voxels_dropped_ = 0;
  // pose
  bool have_truth_ = false, have_odom_ = false;
  TimeNs pose_stamp_ = 0;
  Eigen::Vector3d odom_p_{0, 0, 0}, odom_v_{0, 0, 0};
  Eigen::Quaterniond odom_q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d true_p_{0, 0, 0}, true_v_{0, 0, 0}, force_true_{0, 0, 0}, a_cmd_{0, 0, 0};
  Eigen::Quaterniond true_q_ = Eigen::Quaterniond::Identity();
  double clearance_m_ = std::numeric_limits<double>::quiet_NaN();
  std::deque<TrailPoint> trail_;
  // planning
  TimeNs path_stamp_ = 0;
  uint32_t path_id_ = 0;
  std::vector<Eigen::Vector3d> path_;
  TimeNs corridor_stamp_ = 0;
  uint32_t corridor_path_id_ = 0, corridor_revision_ = 0;
  std::vector<std::vector<Halfspace>> polytopes_;
  TimeNs prediction_stamp_ = 0;
  uint32_t prediction_path_id_ = 0;
  double prediction_dt_ = 0.0;
  std::vector<PredictionStage> stages_;
  // force
  TimeNs force_stamp_ = 0;
  bool have_force_est_ = false, force_valid_ = false;
  Eigen::Vector3d force_est_{0, 0, 0}, force_sigma_{0, 0, 0};
  // status
  TimeNs status_stamp_ = 0;
  std::string state_ = "UNKNOWN", reason_;
  uint32_t replans_ = 0;
  std::deque<SceneEvent> events_;
  std::vector<WindZone> zones_;

  std::array<bool, kChannels> dirty_{};
  std::array<bool, kChannels> ever_{};
  std::array<std::optional<TimeNs>, kChannels> next_due_{};
  uint64_t inputs_ = 0;
  uint64_t updates_ = 0;
};

}  // namespace gust::viz
