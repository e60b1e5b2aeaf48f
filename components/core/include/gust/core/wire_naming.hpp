// How Gust's topics and types are named on the DDS wire (issue 17).
//
//   WireNaming::kGust (default)  topic "<vehicle>/<topic>",    type "gust::msg::<Type>"
//   WireNaming::kRos2            topic "rt/<vehicle>/<topic>", type "gust_msgs::msg::dds_::<Type>_"
//
// kRos2 is what ROS 2's rmw layers (rmw_fastrtps, rmw_cyclonedds) put on the wire for the
// ROS topic "/<vehicle>/<topic>" of the message gust_msgs/msg/<Type> (ros2/gust_msgs,
// generated from idl/ by scripts/gen-ros2-msgs, with the same CDR layout), so ros2 topic
// echo / ros2 bag / rviz2 see a live Gust system. Every app chooses it with `--wire ros2`
// or GUST_WIRE=ros2 (gust/core/app.hpp); DdsBus applies it to every topic it creates.
//
// Standard ROS 2 types (a name of the form "<package>::msg::dds_::<Type>_", as
// gust_ros2_bridge uses: sensor_msgs, nav_msgs, ...) are ROS topics in either naming: their
// topic is always "rt/<resolved name>" and their type name is kept.
// No DDS here: plain string rules, unit tested in tests/core.
#pragma once

#include <optional>
#include <string>

namespace gust {

enum class WireNaming { kGust, kRos2 };

// "gust" or "ros2".
const char* to_string(WireNaming naming);
// "gust" -> kGust, "ros2" -> kRos2; anything else throws ConfigError naming the value and
// what is allowed (`what` names where it came from, e.g. "--wire").
WireNaming parse_wire_naming(const std::string& text, const std::string& what = "wire naming");

// True for a ROS 2 wire type name "<package>::msg::dds_::<Type>_".
bool is_ros2_type_name(const std::string& type_name);

// The DDS type name of Gust type `type_name` ("gust::msg::Imu") under `naming`.
std::string wire_type_name(const std::string& type_name, WireNaming naming);
// The DDS topic name of resolved topic `topic` ("uav1/imu", Bus::resolve) carrying type
// `type_name` under `naming`. A topic that already starts with "rt/" is left as it is.
std::string wire_topic_name(const std::string& topic, const std::string& type_name, WireNaming naming);

// What a name seen on the wire is in Gust's terms, for tools (gust_topic list / echo).
struct GustName {
  std::string topic;  // resolved Gust topic ("uav1/imu")
  std::string type;   // Gust type name ("gust::msg::Imu"), or a ROS type name kept as it is
  WireNaming naming;  // the naming it was seen in
};
// ("rt/uav1/imu", "gust_msgs::msg::dds_::Imu_") -> {"uav1/imu", "gust::msg::Imu", kRos2};
// ("uav1/imu", "gust::msg::Imu") -> {"uav1/imu", "gust::msg::Imu", kGust};
// nullopt for a name neither naming produces (a mix, as "rt/x" with "gust::msg::Imu", or
// other vendors' topics).
std::optional<GustName> gust_name_from_wire(const std::string& wire_topic, const std::string& wire_type);

}  // namespace gust
