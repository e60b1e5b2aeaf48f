#include "gust/viz/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "gust/viz/json.hpp"

namespace gust::viz {

Scene::Scene(const SceneOptions& options) : options_(options) {
  if (options.validate()) std::abort();  // invariant: callers validate (load() does)
}

const char* Scene::channel_name(int c) {
  switch (c) {
    case kMap: return "map";
    case kPose: return "pose";
    case kTrail: return "trail";
    case kPath: return "path";
    case kCorridor: return "corridor";
    case kPrediction: return "prediction";
    case kForce: return "force";
    case kStatus: return "status";
    case kZones: return "zones";
    case kEvents: return "events";
  }
  return "?";
}

double Scene::channel_hz(int c) const {
  switch (c) {
    case kMap: return options_.map_hz;
    case kPose: return options_.pose_hz;
    case kTrail: return options_.trail_hz;
    case kPath: return options_.path_hz;
    case kCorridor: return options_.corridor_hz;
    case kPrediction: return options_.prediction_hz;
    case kForce: return options_.force_hz;
    case kStatus:
    case kEvents:
    case kZones: return options_.status_hz;
  }
  return 1.0;
}

void Scene::touch(int c) {
  dirty_[static_cast<size_t>(c)] = true;
  ever_[static_cast<size_t>(c)] = true;
  ++inputs_;
}

void Scene::set_map(TimeNs stamp, uint64_t revision, double resolution, std::vector<Eigen::Vector3d> occupied_centers,
                    const Eigen::Vector3d& window_min, const Eigen::Vector3d& window_max) {
  map_stamp_ = stamp;
  map_revision_ = revision;
  map_resolution_ = resolution;
  map_min_ = window_min;
  map_max_ = window_max;
  voxels_ = std::move(occupied_centers);
  voxels_dropped_ = 0;
  const size_t cap = static_cast<size_t>(options_.max_voxels);
  if (voxels_.size() > cap) {
    // Keep the voxels nearest the vehicle: those matter for what it does next.
    const Eigen::Vector3d c = have_truth_ ? true_p_ : have_odom_ ? odom_p_ : 0.5 * (window_min + window_max);
    std::nth_element(voxels_.begin(), voxels_.begin() + static_cast<std::ptrdiff_t>(cap), voxels_.end(),
                     [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                       return (a - c).squaredNorm() < (b - c).squaredNorm();
                     });
    voxels_dropped_ = voxels_.size() - cap;
    voxels_.resize(cap);
  }
  touch(kMap);
}

void Scene::append_trail(TimeNs stamp, const Eigen::Vector3d& p, double a_cmd_norm) {
  if (!p.allFinite()) return;
  if (!trail_.empty() && (trail_.back().position - p).norm() < options_.trail_min_spacing_m) return;
  trail_.push_back(TrailPoint{to_sec(stamp), p, a_cmd_norm});
  while (trail_.size() > static_cast<size_t>(options_.trail_max_points)) trail_.pop_front();
  touch(kTrail);
}

void Scene::set_odometry(TimeNs stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                         const Eigen::Quaterniond& orientation) {
  have_odom_ = true;
  odom_p_ = position;
  odom_v_ = velocity;
  odom_q_ = orientation;
  if (!have_truth_) {
    pose_stamp_ = stamp;
    append_trail(stamp, position, std::numeric_limits<double>::quiet_NaN());
  }
  touch(kPose);
}

void Scene::set_ground_truth(TimeNs stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                             const Eigen::Quaterniond& orientation, const Eigen::Vector3d& force_true,
                             const Eigen::Vector3d& a_cmd, double clearance_m) {
  if (!have_truth_) trail_.clear();  // the odometry trail (if any) gives way to the truth
  have_truth_ = true;
  pose_stamp_ = stamp;
  true_p_ = position;
  true_v_ = velocity;
  true_q_ = orientation;
  force_true_ = force_true;
  a_cmd_ = a_cmd;
  clearance_m_ = clearance_m;
  append_trail(stamp, position, a_cmd.norm());
  touch(kPose);
  dirty_[kForce] = ever_[kForce] = true;
}

void Scene::set_reference_path(TimeNs stamp, uint32_t path_id, std::vector<Eigen::Vector3d> positions) {
  path_stamp_ = stamp;
  path_id_ = path_id;
  const size_t cap = static_cast<size_t>(options_.path_max_points);
  if (positions.size() > cap) {
    // Uniform subsample that keeps both ends.
    std::vector<Eigen::Vector3d> sub;
    sub.reserve(cap);
    for (size_t i = 0; i < cap; ++i) sub.push_back(positions[i * (positions.size() - 1) / (cap - 1)]);
    positions = std::move(sub);
  }
  path_ = std::move(positions);
  touch(kPath);
}

void Scene::set_corridor(TimeNs stamp, uint32_t path_id, uint32_t revision,
                         std::vector<std::vector<Halfspace>> polytopes) {
  corridor_stamp_ = stamp;
  corridor_path_id_ = path_id;
  corridor_revision_ = revision;
  polytopes_ = std::move(polytopes);
  touch(kCorridor);
}

void Scene::set_prediction(TimeNs stamp, uint32_t path_id, double dt, std::vector<PredictionStage> stages) {
  prediction_stamp_ = stamp;
  prediction_path_id_ = path_id;
  prediction_dt_ = dt;
  stages_ = std::move(stages);
  touch(kPrediction);
}

void Scene::set_force_estimate(TimeNs stamp, const Eigen::Vector3d& force, const Eigen::Vector3d& sigma, bool valid) {
  force_stamp_ = stamp;
  have_force_est_ = true;
  force_est_ = force;
  force_sigma_ = sigma;
  force_valid_ = valid;
  touch(kForce);
}

void Scene::set_planner_state(TimeNs stamp, const std::string& state, const std::string& reason, uint32_t replans) {
  status_stamp_ = stamp;
  state_ = state;
  reason_ = reason;
  replans_ = replans;
  touch(kStatus);
}

void Scene::add_event(TimeNs stamp, const std::string& kind, const std::string& description,
                      const Eigen::Vector3d& position) {
  events_.push_back(SceneEvent{to_sec(stamp), kind, description, position});
  while (events_.size() > static_cast<size_t>(options_.events_kept)) events_.pop_front();
  touch(kEvents);
}

void Scene::set_wind_zones(std::vector<WindZone> zones) {
  zones_ = std::move(zones);
  touch(kZones);
}

void Scene::set_title(const std::string& title) {
  title_ = title;
  touch(kStatus);
}

std::string Scene::encode(int c) {
  JsonWriter w;
  w.begin_object().key("type").value(channel_name(c));
  switch (c) {
    case kMap: {
      w.key("t").value(to_sec(map_stamp_)).key("revision").value(map_revision_);
      w.key("resolution").value(map_resolution_).key("min").vec3(map_min_).key("max").vec3(map_max_);
      w.key("dropped").value(static_cast<uint64_t>(voxels_dropped_));
      // Voxel indices from the window corner: centre = min + (index + 0.5) * resolution.
      w.key("voxels").begin_array();
      for (const auto& v : voxels_) {
        const Eigen::Vector3d k = ((v - map_min_) / map_resolution_).array() - 0.5;
        for (int a = 0; a < 3; ++a) w.value(static_cast<int64_t>(std::llround(k[a])));
      }
      w.end_array();
      break;
    }
    case kPose: {
      w.key("t").value(to_sec(pose_stamp_)).key("source").value(have_truth_ ? "ground_truth" : "odometry");
      const auto& q = have_truth_ ? true_q_ : odom_q_;
      w.key("p").vec3(have_truth_ ? true_p_ : odom_p_).key("v").vec3(have_truth_ ? true_v_ : odom_v_);
      w.key("q").begin_array().value(q.w()).value(q.x()).value(q.y()).value(q.z()).end_array();
      if (have_odom_) w.key("odom_p").vec3(odom_p_);
      if (have_truth_) w.key("a_cmd").vec3(a_cmd_).key("clearance").value(clearance_m_);
      break;
    }
    case kTrail: {
      // x y z |a_cmd| per point (|a_cmd| null when unknown).
      w.key("points").begin_array();
      for (const auto& p : trail_) w.value(p.position.x()).value(p.position.y()).value(p.position.z()).value(p.a_cmd_norm);
      w.end_array();
      break;
    }
    case kPath: {
      w.key("t").value(to_sec(path_stamp_)).key("path_id").value(path_id_).key("points").begin_array();
      for (const auto& p : path_) w.value(p.x()).value(p.y()).value(p.z());
      w.end_array();
      break;
    }
    case kCorridor: {
      w.key("t").value(to_sec(corridor_stamp_)).key("path_id").value(corridor_path_id_);
      w.key("revision").value(corridor_revision_).key("polytopes").begin_array();
      for (const auto& hs : polytopes_) {
        // Corridor polytopes are bounded; the clip box only guards against a malformed one.
        Eigen::Vector3d centre = have_truth_ ? true_p_ : odom_p_;
        if (!path_.empty()) centre = path_.front();
        const Eigen::Vector3d half = Eigen::Vector3d::Constant(options_.polytope_clip_m);
        const auto mesh = polytope_mesh(hs, centre - half, centre + half);
        if (!mesh || mesh->empty()) continue;
        w.begin_object().key("vertices").begin_array();
        for (const auto& v : mesh->vertices) w.value(v.x()).value(v.y()).value(v.z());
        w.end_array().key("faces").begin_array();
        for (const auto& f : mesh->faces) {
          w.begin_array();
          for (const int i : f) w.value(i);
          w.end_array();
        }
        w.end_array().end_object();
      }
      w.end_array();
      break;
    }
    case kPrediction: {
      w.key("t").value(to_sec(prediction_stamp_)).key("path_id").value(prediction_path_id_);
      w.key("dt").value(prediction_dt_).key("points").begin_array();
      for (const auto& s : stages_) w.value(s.position.x()).value(s.position.y()).value(s.position.z());
      w.end_array().key("ellipsoids").begin_array();
      for (const auto& s : stages_) {
        const auto e = ellipsoid_shape(s.position, s.q);
        if (!e || !(e->radii.maxCoeff() > 0)) continue;
        w.begin_object().key("c").vec3(e->center).key("r").vec3(e->radii);
        w.key("q").begin_array().value(e->rotation.w()).value(e->rotation.x()).value(e->rotation.y());
        w.value(e->rotation.z()).end_array().end_object();
      }
      w.end_array();
      break;
    }
    case kForce: {
      w.key("t").value(to_sec(have_force_est_ ? force_stamp_ : pose_stamp_));
      w.key("p").vec3(have_truth_ ? true_p_ : odom_p_);
      if (have_force_est_) w.key("est").vec3(force_est_).key("sigma").vec3(force_sigma_).key("valid").value(force_valid_);
      else w.key("est").null();
      if (have_truth_) w.key("true").vec3(force_true_);
      else w.key("true").null();
      break;
    }
    case kStatus: {
      w.key("t").value(to_sec(status_stamp_)).key("state").value(state_).key("reason").value(reason_);
      w.key("replans").value(replans_).key("title").value(title_);
      break;
    }
    case kZones: {
      w.key("zones").begin_array();
      for (const auto& z : zones_)
        w.begin_object().key("name").value(z.name).key("min").vec3(z.min).key("max").vec3(z.max).key("force").vec3(z.force).end_object();
      w.end_array();
      break;
    }
    case kEvents: {
      w.key("events").begin_array();
      for (const auto& e : events_)
        w.begin_object().key("t").value(e.t_s).key("kind").value(e.kind).key("description").value(e.description)
            .key("p").vec3(e.position).end_object();
      w.end_array();
      break;
    }
  }
  w.end_object();
  ++updates_;
  return w.take();
}

std::vector<SceneUpdate> Scene::take_due(TimeNs now) {
  std::vector<SceneUpdate> out;
  for (int c = 0; c < kChannels; ++c) {
    const auto i = static_cast<size_t>(c);
    if (!dirty_[i]) continue;
    const TimeNs period = from_hz(channel_hz(c));
    // Deadline schedule: the mean rate is the configured one even when take_due runs on a
    // coarse grid; after an idle spell (or time going backwards) it restarts from now.
    if (next_due_[i] && now < *next_due_[i] && *next_due_[i] - now <= period) continue;
    dirty_[i] = false;
    next_due_[i] = next_due_[i] && *next_due_[i] + period > now && *next_due_[i] <= now ? *next_due_[i] + period
                                                                                         : now + period;
    out.push_back(SceneUpdate{channel_name(c), encode(c)});
  }
  return out;
}

std::vector<SceneUpdate> Scene::encode_all() {
  std::vector<SceneUpdate> out;
  for (int c = 0; c < kChannels; ++c)
    if (ever_[static_cast<size_t>(c)]) out.push_back(SceneUpdate{channel_name(c), encode(c)});
  return out;
}

SceneCounts Scene::counts() const {
  SceneCounts n;
  n.voxels = voxels_.size();
  n.trail_points = trail_.size();
  n.path_points = path_.size();
  n.polytopes = polytopes_.size();
  n.ellipsoids = stages_.size();
  n.zones = zones_.size();
  n.events = events_.size();
  n.inputs = inputs_;
  n.updates = updates_;
  return n;
}

}  // namespace gust::viz
