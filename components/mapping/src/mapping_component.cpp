#include "gust/mapping/mapping_component.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace gust::mapping {

MappingComponentConfig MappingComponentConfig::load(const ConfigNode& root) {
  MappingComponentConfig c;
  c.map = MapBuilderConfig::load(root.child("map"));
  c.max_publish_rate_hz = root.get<double>("max_publish_rate_hz", c.max_publish_rate_hz, in_range(0.5, 50.0));
  c.heartbeat_s = root.get<double>("heartbeat_s", c.heartbeat_s, in_range(0.1, 60.0));
  c.state_file = root.get<std::string>("state_file", c.state_file);
  c.state_period_s = root.get<double>("state_period_s", c.state_period_s, in_range(0.1, 60.0));
  c.state_max_age_s = root.get<double>("state_max_age_s", c.state_max_age_s, in_range(0.1, 3600.0));
  if (c.state_max_age_s < c.state_period_s)
    root.fail("state_max_age_s", "value " + std::to_string(c.state_max_age_s) + " is less than state_period_s (" +
                                     std::to_string(c.state_period_s) +
                                     "): a restart just before a write would never restore the state");
  return c;
}

MappingComponent::MappingComponent(Bus& bus, const MappingComponentConfig& config)
    : bus_(bus), config_(config), builder_(config.map) {
  map_pub_ = bus_.advertise<msg::OccupancyMap>("occupancy_map");
  bus_.subscribe<msg::PointCloud>("depth_points", [this](const msg::PointCloud& c) { on_cloud(c); });
  bus_.timer(from_hz(config_.max_publish_rate_hz), [this] { on_tick(); });
  if (!config_.state_file.empty()) {
    restore_state();
    bus_.timer(from_sec(config_.state_period_s), [this] { write_state(); });
  }
}

void MappingComponent::restore_state() {
  const std::string& path = config_.state_file;
  auto refuse = [&](const std::string& why) {
    not_restored_ = why;
    spdlog::info("mapping: starting with an empty map, not restoring {}: {}", path, why);
  };
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return refuse("no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return refuse(std::string("cannot open it: ") + std::strerror(errno));
  MapBuilder candidate(config_.map);
  if (const std::string error = candidate.restore_state(in); !error.empty()) return refuse(error);
  const TimeNs now = bus_.now();
  const TimeNs age = now - candidate.latest_stamp();
  char buf[160];
  if (age < 0) {
    std::snprintf(buf, sizeof(buf), "its last scan is stamped %.3f s in the future", to_sec(-age));
    return refuse(buf);
  }
  if (age > from_sec(config_.state_max_age_s)) {
    std::snprintf(buf, sizeof(buf), "too old: its last scan is %.3f s old (state_max_age_s %g)", to_sec(age),
                  config_.state_max_age_s);
    return refuse(buf);
  }
  const uint64_t saved_revision = candidate.revision();
  candidate.skip_revisions(1 + static_cast<uint64_t>(age / 1'000'000));
  builder_ = std::move(candidate);
  restored_ = true;
  written_stamp_ = builder_.latest_stamp();
  spdlog::info("mapping: restored {}: revision {} of a scan {:.3f} s old, continuing at revision {}", path,
               saved_revision, to_sec(age), builder_.revision());
  publish(now);
}

void MappingComponent::write_state() {
  // Nothing new since the last write (the stamp of the last scan is what ages the file).
  if (builder_.latest_stamp() == 0 || builder_.latest_stamp() == written_stamp_) return;
  const std::string& path = config_.state_file;
  std::string error;
  try {
    const std::string tmp = path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) error = std::string("cannot open ") + tmp + ": " + std::strerror(errno);
      else error = builder_.save_state(out);
    }
    if (error.empty()) {
      std::error_code ec;
      std::filesystem::rename(tmp, path, ec);
      if (ec) error = "cannot rename " + tmp + " to " + path + ": " + ec.message();
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (error.empty()) {
    ++state_writes_;
    written_stamp_ = builder_.latest_stamp();
    return;
  }
  ++state_write_failures_;
  if (state_warn_limiter_.allow(bus_.now()))
    spdlog::warn("mapping: state not written to {}: {} ({} failures so far)", path, error, state_write_failures_);
}

void MappingComponent::on_cloud(const msg::PointCloud& cloud) {
  const auto& raw = cloud.points();
  const size_t n = raw.size() / 3;
  const bool organised = cloud.width() > 0 || cloud.height() > 0;
  const char* problem = nullptr;
  if (raw.size() % 3 != 0) problem = "point array size is not a multiple of 3";
  else if (organised && static_cast<size_t>(cloud.width()) * cloud.height() != n)
    problem = "point count differs from width x height";
  if (problem) {
    ++malformed_;
    builder_.count_drop(DropReason::kMalformed);
    if (warn_limiter_.allow(bus_.now()))
      spdlog::warn("mapping: dropped malformed cloud (stamp {}): {} ({} dropped so far)", cloud.header().stamp_ns(),
                   problem, malformed_);
    return;
  }
  points_.resize(n);
  for (size_t i = 0; i < n; ++i) points_[i] = Eigen::Vector3f(raw[3 * i], raw[3 * i + 1], raw[3 * i + 2]);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const auto& q = cloud.sensor_orientation();
  // No normalisation: a non-unit quaternion is a corrupt message, which the builder
  // rejects as an invalid pose.
  pose.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  pose.translation() = msgs::to_eigen(cloud.sensor_position());
  const InsertSummary s = builder_.insert(points_, pose, cloud.header().stamp_ns());
  if (!s.accepted) {
    if (warn_limiter_.allow(bus_.now()))
      spdlog::warn("mapping: dropped cloud (stamp {}): {}", cloud.header().stamp_ns(), to_string(s.drop_reason));
    return;
  }
  const TimeNs now = bus_.now();
  if (builder_.revision() != published_revision_ && now - last_publish_ >= from_hz(config_.max_publish_rate_hz))
    publish(now);
}

void MappingComponent::on_tick() {
  if (builder_.latest_stamp() == 0 && !published_any_) return;  // nothing mapped yet
  const TimeNs now = bus_.now();
  if (builder_.revision() != published_revision_ || now - last_publish_ >= from_sec(config_.heartbeat_s))
    publish(now);
}

void MappingComponent::publish(TimeNs now) {
  const MapSnapshot snap = builder_.serialize_window(builder_.vehicle_position());
  msg::OccupancyMap m;
  m.header(msgs::make_header(snap.stamp, seq_++, "world"));
  m.revision(snap.revision);
  m.resolution(snap.resolution);
  m.min_bound(msgs::to_msg(snap.min_bound));
  m.max_bound(msgs::to_msg(snap.max_bound));
  m.center(msgs::to_msg(snap.center));
  m.octomap_binary(snap.octomap_binary);
  map_pub_.publish(m);
  published_revision_ = snap.revision;
  published_any_ = true;
  last_publish_ = now;
  ++published_;
}

}  // namespace gust::mapping
