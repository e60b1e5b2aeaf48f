// The standard ROS 2 messages gust_ros2_bridge maps (idl/ros2_standard_msgs.idl, generated
// with fastddsgen): their field lists (for echo, YAML, the CDR bounds check) and their bus
// descriptors, so they travel on any Bus like Gust's own types. Their DDS type names are
// ROS 2's ("sensor_msgs::msg::dds_::PointCloud2_"), so under either wire naming their
// topics are ROS 2 topics ("rt/<name>", gust/core/wire_naming.hpp).
//   type                                    QoS class (bus.hpp)
//   sensor_msgs::msg::dds_::PointCloud2_    sensor: best effort (matches reliable and best-effort drivers)
//   sensor_msgs::msg::dds_::Imu_            sensor
//   nav_msgs::msg::dds_::Odometry_          sensor
//   geometry_msgs::msg::dds_::PoseStamped_  command: reliable volatile (rviz2's "2D Goal Pose")
//   nav_msgs::msg::dds_::Path_              latched: reliable transient local (late rviz2 sees the path)
//   visualization_msgs::msg::dds_::MarkerArray_  command
#pragma once

#include "gust/core/bus.hpp"
#include "gust/msgs/reflect.hpp"
#include "ros2_standard_msgs.h"

namespace gust {

#define GUST_ROS2_BUS_TYPES(X)                                                                          \
  X(sensor_msgs::msg::dds_::PointCloud2_) X(sensor_msgs::msg::dds_::Imu_) X(nav_msgs::msg::dds_::Odometry_) \
  X(geometry_msgs::msg::dds_::PoseStamped_) X(nav_msgs::msg::dds_::Path_)                                \
  X(visualization_msgs::msg::dds_::MarkerArray_)

#define GUST_DECLARE_ROS2_TYPE(T) \
  template <>                     \
  const MessageType& message_type<T>();
GUST_ROS2_BUS_TYPES(GUST_DECLARE_ROS2_TYPE)
#undef GUST_DECLARE_ROS2_TYPE

namespace ros2_bridge {
// visualization_msgs/msg/Marker constants (Humble, Jazzy).
inline constexpr int32_t kMarkerSphere = 2;
inline constexpr int32_t kMarkerLineStrip = 4;
inline constexpr int32_t kMarkerLineList = 5;
inline constexpr int32_t kMarkerAdd = 0;
inline constexpr int32_t kMarkerDeleteAll = 3;
}  // namespace ros2_bridge

namespace msgs {

GUST_REFLECT(builtin_interfaces::msg::dds_::Time_, GUST_FIELD(sec), GUST_FIELD(nanosec));
GUST_REFLECT(builtin_interfaces::msg::dds_::Duration_, GUST_FIELD(sec), GUST_FIELD(nanosec));
GUST_REFLECT(std_msgs::msg::dds_::Header_, GUST_FIELD(stamp), GUST_FIELD(frame_id));
GUST_REFLECT(std_msgs::msg::dds_::ColorRGBA_, GUST_FIELD(r), GUST_FIELD(g), GUST_FIELD(b), GUST_FIELD(a));
GUST_REFLECT(geometry_msgs::msg::dds_::Point_, GUST_FIELD(x), GUST_FIELD(y), GUST_FIELD(z));
GUST_REFLECT(geometry_msgs::msg::dds_::Vector3_, GUST_FIELD(x), GUST_FIELD(y), GUST_FIELD(z));
GUST_REFLECT(geometry_msgs::msg::dds_::Quaternion_, GUST_FIELD(x), GUST_FIELD(y), GUST_FIELD(z), GUST_FIELD(w));
GUST_REFLECT(geometry_msgs::msg::dds_::Pose_, GUST_FIELD(position), GUST_FIELD(orientation));
GUST_REFLECT(geometry_msgs::msg::dds_::PoseStamped_, GUST_FIELD(header), GUST_FIELD(pose));
GUST_REFLECT(geometry_msgs::msg::dds_::PoseWithCovariance_, GUST_FIELD(pose), GUST_FIELD(covariance));
GUST_REFLECT(geometry_msgs::msg::dds_::Twist_, GUST_FIELD(linear), GUST_FIELD(angular));
GUST_REFLECT(geometry_msgs::msg::dds_::TwistWithCovariance_, GUST_FIELD(twist), GUST_FIELD(covariance));
GUST_REFLECT(sensor_msgs::msg::dds_::PointField_, GUST_FIELD(name), GUST_FIELD(offset), GUST_FIELD(datatype),
             GUST_FIELD(count));
GUST_REFLECT(sensor_msgs::msg::dds_::PointCloud2_, GUST_FIELD(header), GUST_FIELD(height), GUST_FIELD(width),
             GUST_FIELD(fields), GUST_FIELD(is_bigendian), GUST_FIELD(point_step), GUST_FIELD(row_step),
             GUST_FIELD(data), GUST_FIELD(is_dense));
GUST_REFLECT(sensor_msgs::msg::dds_::CompressedImage_, GUST_FIELD(header), GUST_FIELD(format), GUST_FIELD(data));
GUST_REFLECT(sensor_msgs::msg::dds_::Imu_, GUST_FIELD(header), GUST_FIELD(orientation),
             GUST_FIELD(orientation_covariance), GUST_FIELD(angular_velocity), GUST_FIELD(angular_velocity_covariance),
             GUST_FIELD(linear_acceleration), GUST_FIELD(linear_acceleration_covariance));
GUST_REFLECT(nav_msgs::msg::dds_::Odometry_, GUST_FIELD(header), GUST_FIELD(child_frame_id), GUST_FIELD(pose),
             GUST_FIELD(twist));
GUST_REFLECT(nav_msgs::msg::dds_::Path_, GUST_FIELD(header), GUST_FIELD(poses));
GUST_REFLECT(visualization_msgs::msg::dds_::UVCoordinate_, GUST_FIELD(u), GUST_FIELD(v));
GUST_REFLECT(visualization_msgs::msg::dds_::MeshFile_, GUST_FIELD(filename), GUST_FIELD(data));
GUST_REFLECT(visualization_msgs::msg::dds_::Marker_, GUST_FIELD(header), GUST_FIELD(ns), GUST_FIELD(id),
             GUST_FIELD(type), GUST_FIELD(action), GUST_FIELD(pose), GUST_FIELD(scale), GUST_FIELD(color),
             GUST_FIELD(lifetime), GUST_FIELD(frame_locked), GUST_FIELD(points), GUST_FIELD(colors),
             GUST_FIELD(texture_resource), GUST_FIELD(texture), GUST_FIELD(uv_coordinates), GUST_FIELD(text),
             GUST_FIELD(mesh_resource), GUST_FIELD(mesh_file), GUST_FIELD(mesh_use_embedded_materials));
GUST_REFLECT(visualization_msgs::msg::dds_::MarkerArray_, GUST_FIELD(markers));

}  // namespace msgs
}  // namespace gust
