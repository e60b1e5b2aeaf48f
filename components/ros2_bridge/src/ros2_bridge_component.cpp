#include "gust/ros2_bridge/ros2_bridge_component.hpp"

#include <cmath>
#include <span>

#include "gust/ros2_bridge/markers.hpp"
#include "gust/ros2_bridge/point_cloud2.hpp"
#include "gust/ros2_bridge/ros_time.hpp"
#include "gust/viz/geometry.hpp"

namespace gust::ros2_bridge {

namespace {

using geometry_msgs::msg::dds_::Point_;
using visualization_msgs::msg::dds_::Marker_;

Eigen::Vector3d to_eigen(const geometry_msgs::msg::dds_::Point_& p) { return {p.x(), p.y(), p.z()}; }
Eigen::Vector3d to_eigen(const geometry_msgs::msg::dds_::Vector3_& v) { return {v.x(), v.y(), v.z()}; }
// ROS 2 stores x y z w; Eigen's constructor takes w first.
Eigen::Quaterniond to_eigen(const geometry_msgs::msg::dds_::Quaternion_& q) { return {q.w(), q.x(), q.y(), q.z()}; }

Point_ ros_point(const Eigen::Vector3d& p) {
  Point_ r;
  r.x(p.x());
  r.y(p.y());
  r.z(p.z());
  return r;
}
geometry_msgs::msg::dds_::Quaternion_ ros_quaternion(const Eigen::Quaterniond& q) {
  geometry_msgs::msg::dds_::Quaternion_ r;
  r.x(q.x());
  r.y(q.y());
  r.z(q.z());
  r.w(q.w());
  return r;
}

// A quaternion the bridge accepts: finite, norm within 10 % of 1 (then normalised).
std::optional<Eigen::Quaterniond> unit_quaternion(const geometry_msgs::msg::dds_::Quaternion_& m) {
  const Eigen::Quaterniond q = to_eigen(m);
  if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 0.1) return std::nullopt;
  return q.normalized();
}

bool all_finite(const std::array<double, 36>& c) {
  for (double v : c)
    if (!std::isfinite(v)) return false;
  return true;
}

Marker_ marker(const char* ns, int32_t id, int32_t type, const std_msgs::msg::dds_::Header_& header) {
  Marker_ m;
  m.header(header);
  m.ns(ns);
  m.id(id);
  m.type(type);
  m.action(kMarkerAdd);
  m.pose().orientation().w(1.0);
  return m;
}

void set_color(Marker_* m, float r, float g, float b, float a) {
  m->color().r(r);
  m->color().g(g);
  m->color().b(b);
  m->color().a(a);
}

}  // namespace

Ros2BridgeComponent::Ros2BridgeComponent(Bus& bus, const Ros2BridgeConfig& config)
    : bus_(bus), config_(config), next_goal_id_(config.first_goal_id) {
  body_from_sensor_ = RigidTransform{config.camera_position_in_body, config.camera_orientation_in_body};
  cloud_to_sensor_ = config.camera_optical ? Eigen::Matrix3f(optical_to_sensor().cast<float>()) : Eigen::Matrix3f::Identity();
  if (!config_.point_cloud_topic.empty()) {
    cloud_pub_ = bus_.advertise<msg::PointCloud>("depth_points");
    bus_.subscribe<sensor_msgs::msg::dds_::PointCloud2_>(
        config_.point_cloud_topic, [this](const sensor_msgs::msg::dds_::PointCloud2_& m) { on_cloud(m); });
    if (config_.cloud_pose_source == CloudPoseSource::kGustOdometry)
      bus_.subscribe<msg::Odometry>("odometry", [this](const msg::Odometry& m) { on_gust_odometry(m); });
  }
  if (!config_.imu_topic.empty()) {
    imu_pub_ = bus_.advertise<msg::Imu>("imu");
    bus_.subscribe<sensor_msgs::msg::dds_::Imu_>(config_.imu_topic,
                                                 [this](const sensor_msgs::msg::dds_::Imu_& m) { on_imu(m); });
  }
  if (!config_.odometry_topic.empty()) {
    pose_pub_ = bus_.advertise<msg::PoseMeasurement>("pose_measurement");
    bus_.subscribe<nav_msgs::msg::dds_::Odometry_>(
        config_.odometry_topic, [this](const nav_msgs::msg::dds_::Odometry_& m) { on_odometry(m); });
  }
  if (!config_.goal_topic.empty()) {
    goal_pub_ = bus_.advertise<msg::Goal>("goal");
    bus_.subscribe<geometry_msgs::msg::dds_::PoseStamped_>(
        config_.goal_topic, [this](const geometry_msgs::msg::dds_::PoseStamped_& m) { on_goal(m); });
  }
  if (!config_.path_topic.empty()) {
    path_pub_ = bus_.advertise<nav_msgs::msg::dds_::Path_>(config_.path_topic);
    bus_.subscribe<msg::ReferencePath>("reference_path", [this](const msg::ReferencePath& m) { on_path(m); });
  }
  if (!config_.markers_topic.empty()) {
    markers_pub_ = bus_.advertise<visualization_msgs::msg::dds_::MarkerArray_>(config_.markers_topic);
    bus_.subscribe<msg::Corridor>("corridor", [this](const msg::Corridor& m) { on_corridor(m); });
    bus_.subscribe<msg::NmpcPrediction>("nmpc_prediction", [this](const msg::NmpcPrediction& m) { on_prediction(m); });
  }
}

bool Ros2BridgeComponent::drop(StreamCounters* s, const char* stream, const std::string& why) {
  ++s->dropped;
  s->last_problem = why;
  if (warn_limiter_.allow(bus_.now()))
    spdlog::warn("ros2_bridge: dropped a {} sample: {} ({} {} dropped so far; {} other warnings suppressed)", stream,
                 why, s->dropped, stream, warn_limiter_.suppressed());
  return false;
}

std::optional<TimeNs> Ros2BridgeComponent::checked_stamp(const std_msgs::msg::dds_::Header_& h,
                                                         const std::string& frame, std::string* problem) const {
  if (h.frame_id() != frame) {
    *problem = "frame_id '" + h.frame_id() + "', expected '" + frame + "'";
    return std::nullopt;
  }
  const auto stamp = from_ros_time({h.stamp().sec(), h.stamp().nanosec()});
  if (!stamp) *problem = "stamp nanosec " + std::to_string(h.stamp().nanosec()) + " is not below 1e9";
  return stamp;
}

bool Ros2BridgeComponent::ros_header(TimeNs stamp, std_msgs::msg::dds_::Header_* h) const {
  const auto t = to_ros_time(stamp);
  if (!t) return false;
  h->stamp().sec(t->sec);
  h->stamp().nanosec(t->nanosec);
  h->frame_id(config_.world_frame_id);
  return true;
}

void Ros2BridgeComponent::on_odometry(const nav_msgs::msg::dds_::Odometry_& m) {
  StreamCounters& s = counters_.odometry;
  ++s.received;
  std::string problem;
  const auto stamp = checked_stamp(m.header(), config_.world_frame_id, &problem);
  if (!stamp) return (void)drop(&s, "odometry", problem);
  if (m.child_frame_id() != config_.body_frame_id)
    return (void)drop(&s, "odometry", "child_frame_id '" + m.child_frame_id() + "', expected '" +
                                          config_.body_frame_id + "'");
  const Eigen::Vector3d p = to_eigen(m.pose().pose().position());
  const auto q = unit_quaternion(m.pose().pose().orientation());
  if (!p.allFinite()) return (void)drop(&s, "odometry", "non-finite position");
  if (!q) return (void)drop(&s, "odometry", "orientation is not a unit quaternion");
  if (!all_finite(m.pose().covariance())) return (void)drop(&s, "odometry", "non-finite pose covariance");
  msg::PoseMeasurement out;
  out.header(msgs::make_header(*stamp, pose_seq_++, "world"));
  out.position(msgs::to_msg(p));
  out.orientation(msgs::to_msg(*q));
  out.position_sigma(sigma_of_block(m.pose().covariance(), 0).value_or(config_.default_position_sigma));
  out.attitude_sigma(sigma_of_block(m.pose().covariance(), 3).value_or(config_.default_attitude_sigma));
  pose_pub_.publish(out);
  ++s.forwarded;
  if (config_.cloud_pose_source == CloudPoseSource::kRosOdometry) poses_.add(*stamp, RigidTransform{p, *q});
}

void Ros2BridgeComponent::on_gust_odometry(const msg::Odometry& m) {
  StreamCounters& s = counters_.gust_odometry;
  ++s.received;
  const Eigen::Vector3d p = msgs::to_eigen(m.position());
  const Eigen::Quaterniond q = msgs::to_eigen(m.orientation());
  if (m.status() != msg::ESTIMATE_OK && m.status() != msg::ESTIMATE_DEGRADED)
    return (void)drop(&s, "gust odometry", "estimate status not OK or DEGRADED");
  if (!p.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 0.1)
    return (void)drop(&s, "gust odometry", "non-finite position or not a unit orientation");
  if (poses_.add(m.header().stamp_ns(), RigidTransform{p, q.normalized()})) ++s.forwarded;
}

void Ros2BridgeComponent::on_imu(const sensor_msgs::msg::dds_::Imu_& m) {
  StreamCounters& s = counters_.imu;
  ++s.received;
  std::string problem;
  const auto stamp = checked_stamp(m.header(), config_.imu_frame_id, &problem);
  if (!stamp) return (void)drop(&s, "imu", problem);
  const Eigen::Vector3d w = to_eigen(m.angular_velocity());
  const Eigen::Vector3d a = to_eigen(m.linear_acceleration());
  if (!w.allFinite() || !a.allFinite()) return (void)drop(&s, "imu", "non-finite angular velocity or acceleration");
  msg::Imu out;
  out.header(msgs::make_header(*stamp, imu_seq_++, "body"));
  out.angular_velocity(msgs::to_msg(config_.imu_orientation_in_body * w));
  out.linear_acceleration(msgs::to_msg(config_.imu_orientation_in_body * a));
  imu_pub_.publish(out);
  ++s.forwarded;
}

void Ros2BridgeComponent::on_goal(const geometry_msgs::msg::dds_::PoseStamped_& m) {
  StreamCounters& s = counters_.goals;
  ++s.received;
  std::string problem;
  const auto stamp = checked_stamp(m.header(), config_.world_frame_id, &problem);
  if (!stamp) return (void)drop(&s, "goal", problem);
  const Eigen::Vector3d p = to_eigen(m.pose().position());
  if (!p.allFinite()) return (void)drop(&s, "goal", "non-finite position");
  const auto q = unit_quaternion(m.pose().orientation());
  if (config_.goal_use_yaw && !q) return (void)drop(&s, "goal", "orientation is not a unit quaternion (use_yaw)");
  msg::Goal out;
  out.header(msgs::make_header(*stamp == 0 ? bus_.now() : *stamp, goal_seq_++, "world"));
  out.id(next_goal_id_++);
  out.x(p.x());
  out.y(p.y());
  out.z(p.z());
  out.yaw(q ? yaw_of(*q) : 0.0);
  out.use_yaw(config_.goal_use_yaw);
  out.tolerance(config_.goal_tolerance);
  goal_pub_.publish(out);
  ++s.forwarded;
}

void Ros2BridgeComponent::on_cloud(const sensor_msgs::msg::dds_::PointCloud2_& m) {
  StreamCounters& s = counters_.clouds;
  ++s.received;
  std::string problem;
  const auto stamp = checked_stamp(m.header(), config_.camera_frame_id, &problem);
  if (!stamp) return (void)drop(&s, "point cloud", problem);
  CloudLayoutSpec spec;
  spec.width = m.width();
  spec.height = m.height();
  spec.is_bigendian = m.is_bigendian();
  spec.point_step = m.point_step();
  spec.row_step = m.row_step();
  spec.data_size = m.data().size();
  for (const auto& f : m.fields()) spec.fields.push_back({f.name(), f.offset(), f.datatype(), f.count()});
  const auto layout = xyz_layout(spec, &problem);
  if (!layout) return (void)drop(&s, "point cloud", problem);
  const auto body = poses_.at(*stamp, config_.max_pose_gap);
  if (!body)
    return (void)drop(&s, "point cloud",
                      poses_.empty() ? "no vehicle pose yet"
                                     : "no vehicle pose within camera.max_pose_gap_s of the cloud stamp");
  const RigidTransform sensor = *body * body_from_sensor_;
  DecodedCloud cloud = decode_xyz(*layout, std::span<const uint8_t>(m.data().data(), m.data().size()), cloud_to_sensor_);
  msg::PointCloud out;
  out.header(msgs::make_header(*stamp, cloud_seq_++, "sensor"));
  out.sensor_position(msgs::to_msg(sensor.translation));
  out.sensor_orientation(msgs::to_msg(sensor.rotation));
  out.width(cloud.invalid == 0 ? m.width() : 0);
  out.height(cloud.invalid == 0 ? m.height() : 0);
  out.points(std::move(cloud.xyz));
  cloud_pub_.publish(out);
  counters_.cloud_points_skipped += cloud.invalid;
  ++s.forwarded;
}

void Ros2BridgeComponent::on_path(const msg::ReferencePath& m) {
  StreamCounters& s = counters_.paths;
  ++s.received;
  nav_msgs::msg::dds_::Path_ out;
  if (!ros_header(m.header().stamp_ns(), &out.header()))
    return (void)drop(&s, "reference path", "stamp outside what builtin_interfaces/Time holds");
  out.poses().reserve(m.samples().size());
  for (const auto& sample : m.samples()) {
    const Eigen::Vector3d p = msgs::to_eigen(sample.position());
    if (!p.allFinite() || !std::isfinite(sample.yaw()))
      return (void)drop(&s, "reference path", "non-finite sample position or yaw");
    geometry_msgs::msg::dds_::PoseStamped_ pose;
    if (!ros_header(sample.t_ns(), &pose.header()))
      return (void)drop(&s, "reference path", "sample time outside what builtin_interfaces/Time holds");
    pose.pose().position(ros_point(p));
    pose.pose().orientation(ros_quaternion(from_yaw(sample.yaw())));
    out.poses().push_back(std::move(pose));
  }
  path_pub_.publish(out);
  ++s.forwarded;
}

void Ros2BridgeComponent::on_corridor(const msg::Corridor& m) {
  ++counters_.markers.received;
  corridor_ = m;
  publish_markers(m.header().stamp_ns());
}

void Ros2BridgeComponent::on_prediction(const msg::NmpcPrediction& m) {
  ++counters_.markers.received;
  prediction_ = m;
  publish_markers(m.header().stamp_ns());
}

void Ros2BridgeComponent::publish_markers(TimeNs stamp) {
  StreamCounters& s = counters_.markers;
  visualization_msgs::msg::dds_::MarkerArray_ out;
  std_msgs::msg::dds_::Header_ header;
  if (!ros_header(stamp, &header)) return (void)drop(&s, "marker", "stamp outside what builtin_interfaces/Time holds");
  Marker_ clear = marker("", 0, 0, header);
  clear.action(kMarkerDeleteAll);
  out.markers().push_back(clear);
  const auto width = static_cast<double>(config_.line_width);
  if (corridor_) {
    const auto& polytopes = corridor_->polytopes();
    for (size_t i = 0; i < polytopes.size(); ++i) {
      std::vector<viz::Halfspace> halfspaces;
      for (const auto& h : polytopes[i].halfspaces()) halfspaces.push_back({msgs::to_eigen(h.normal()), h.offset()});
      const Eigen::Vector3d a = msgs::to_eigen(polytopes[i].seed_start()), b = msgs::to_eigen(polytopes[i].seed_end());
      const Eigen::Vector3d margin = Eigen::Vector3d::Constant(config_.polytope_clip_half_extent);
      std::string why;
      const auto mesh = a.allFinite() && b.allFinite()
                            ? viz::polytope_mesh(halfspaces, a.cwiseMin(b) - margin, a.cwiseMax(b) + margin, &why)
                            : std::nullopt;
      if (!mesh) {
        drop(&s, "marker", "polytope " + std::to_string(i) + " cannot be drawn" + (why.empty() ? "" : ": " + why));
        continue;
      }
      Marker_ edges = marker("gust/corridor", static_cast<int32_t>(i), kMarkerLineList, header);
      edges.scale().x(width);
      set_color(&edges, 0.2f, 0.6f, 1.0f, 0.8f);
      for (const auto& p : polytope_edge_points(*mesh)) edges.points().push_back(ros_point(p));
      out.markers().push_back(std::move(edges));
    }
  }
  if (prediction_) {
    Marker_ line = marker("gust/prediction", 0, kMarkerLineStrip, header);
    line.scale().x(width);
    set_color(&line, 0.1f, 0.9f, 0.2f, 1.0f);
    const auto& stages = prediction_->stages();
    for (size_t k = 0; k < stages.size(); ++k) {
      const Eigen::Vector3d c = msgs::to_eigen(stages[k].position());
      const std::array<double, 6>& q = stages[k].safe_ellipsoid();
      const auto shape = c.allFinite() ? viz::ellipsoid_shape(c, q) : std::nullopt;
      if (!shape) {
        drop(&s, "marker", "safe ellipsoid of stage " + std::to_string(k) + " cannot be drawn");
        continue;
      }
      line.points().push_back(ros_point(c));
      Marker_ e = marker("gust/safe_ellipsoids", static_cast<int32_t>(k), kMarkerSphere, header);
      e.pose().position(ros_point(shape->center));
      e.pose().orientation(ros_quaternion(shape->rotation));
      e.scale().x(2 * shape->radii.x());
      e.scale().y(2 * shape->radii.y());
      e.scale().z(2 * shape->radii.z());
      set_color(&e, 1.0f, 0.55f, 0.0f, 0.25f);
      out.markers().push_back(std::move(e));
    }
    out.markers().push_back(std::move(line));
  }
  markers_pub_.publish(out);
  ++s.forwarded;
}

}  // namespace gust::ros2_bridge
