#include "gust/ros2_bridge/ros2_messages.hpp"

#include "gust/msgs/message_type.hpp"
#include "ros2_standard_msgsPubSubTypes.h"

namespace gust {

namespace {
template <class T>
constexpr QosClass ros2_qos() {
  if constexpr (std::is_same_v<T, nav_msgs::msg::dds_::Path_>) {
    return QosClass::kLatched;
  } else if constexpr (std::is_same_v<T, geometry_msgs::msg::dds_::PoseStamped_> ||
                       std::is_same_v<T, visualization_msgs::msg::dds_::MarkerArray_>) {
    return QosClass::kCommand;
  } else {
    return QosClass::kSensor;
  }
}
}  // namespace

#define GUST_DEFINE_ROS2_TYPE(T)                                                                         \
  template <>                                                                                            \
  const MessageType& message_type<T>() {                                                                 \
    static const MessageType type = msgs::make_message_type<T, T##PubSubType>(ros2_qos<T>(), Ownership::kShared, 0); \
    return type;                                                                                         \
  }
GUST_ROS2_BUS_TYPES(GUST_DEFINE_ROS2_TYPE)
#undef GUST_DEFINE_ROS2_TYPE

}  // namespace gust
