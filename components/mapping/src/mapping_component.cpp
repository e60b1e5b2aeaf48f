#include "gust/mapping/mapping_component.hpp"

namespace gust::mapping {

MappingComponentConfig MappingComponentConfig::load(const ConfigNode& root) {
  MappingComponentConfig c;
  c.map = MapBuilderConfig::load(root.child("map"));
  c.max_publish_rate_hz = root.get<double>("max_publish_rate_hz", c.max_publish_rate_hz, in_range(0.5, 50.0));
  c.heartbeat_s = root.get<double>("heartbeat_s", c.heartbeat_s, in_range(0.1, 60.0));
  return c;
}

MappingComponent::MappingComponent(Bus& bus, const MappingComponentConfig& config)
    : bus_(bus), config_(config), builder_(config.map) {
  map_pub_ = bus_.advertise<msg::OccupancyMap>("occupancy_map");
  bus_.subscribe<msg::PointCloud>("depth_points", [this](const msg::PointCloud& c) { on_cloud(c); });
  bus_.timer(from_hz(config_.max_publish_rate_hz), [this] { on_tick(); });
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
