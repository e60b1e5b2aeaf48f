#include "gust/core/wire_naming.hpp"

#include "gust/core/config.hpp"

namespace gust {

namespace {

constexpr const char* kGustTypePrefix = "gust::msg::";
constexpr const char* kRos2GustTypePrefix = "gust_msgs::msg::dds_::";
constexpr const char* kRos2TopicPrefix = "rt/";

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

const char* to_string(WireNaming naming) {
  switch (naming) {
    case WireNaming::kGust:
      return "gust";
    case WireNaming::kRos2:
      return "ros2";
  }
  return "?";
}

WireNaming parse_wire_naming(const std::string& text, const std::string& what) {
  if (text == "gust") return WireNaming::kGust;
  if (text == "ros2") return WireNaming::kRos2;
  throw ConfigError(what + " '" + text + "' is not a wire naming: allowed gust (\"<vehicle>/<topic>\", " +
                    "gust::msg::<Type>) or ros2 (\"rt/<vehicle>/<topic>\", gust_msgs::msg::dds_::<Type>_)");
}

bool is_ros2_type_name(const std::string& type_name) {
  const auto marker = type_name.find("::msg::dds_::");
  return marker != std::string::npos && marker > 0 && type_name.size() > marker + 14 && type_name.back() == '_' &&
         type_name.find("::", marker + 13) == std::string::npos;
}

std::string wire_type_name(const std::string& type_name, WireNaming naming) {
  if (naming != WireNaming::kRos2 || !starts_with(type_name, kGustTypePrefix)) return type_name;
  return kRos2GustTypePrefix + type_name.substr(std::string(kGustTypePrefix).size()) + "_";
}

std::string wire_topic_name(const std::string& topic, const std::string& type_name, WireNaming naming) {
  // A topic already in ROS 2 form (gust_px4's "/rt/fmu/out/...": the Micro XRCE-DDS
  // Agent's names) is taken as it is.
  if (starts_with(topic, kRos2TopicPrefix)) return topic;
  if (naming == WireNaming::kRos2 || is_ros2_type_name(type_name)) return kRos2TopicPrefix + topic;
  return topic;
}

std::optional<GustName> gust_name_from_wire(const std::string& wire_topic, const std::string& wire_type) {
  const bool ros_topic = starts_with(wire_topic, kRos2TopicPrefix);
  const std::string topic = ros_topic ? wire_topic.substr(3) : wire_topic;
  if (topic.empty()) return std::nullopt;
  if (starts_with(wire_type, kRos2GustTypePrefix)) {
    const std::string base = wire_type.substr(std::string(kRos2GustTypePrefix).size());
    if (!ros_topic || base.size() < 2 || base.back() != '_') return std::nullopt;
    return GustName{topic, kGustTypePrefix + base.substr(0, base.size() - 1), WireNaming::kRos2};
  }
  if (starts_with(wire_type, kGustTypePrefix)) {
    if (ros_topic) return std::nullopt;
    return GustName{topic, wire_type, WireNaming::kGust};
  }
  if (is_ros2_type_name(wire_type) && ros_topic) return GustName{topic, wire_type, WireNaming::kRos2};
  return std::nullopt;
}

}  // namespace gust
