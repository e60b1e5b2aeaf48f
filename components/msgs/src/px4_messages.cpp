#include "gust/msgs/px4_messages.hpp"

#include "gust/msgs/message_type.hpp"
#include "px4PubSubTypes.h"

namespace gust {

#define GUST_DEFINE_PX4_MESSAGE_TYPE(T)                                                             \
  template <>                                                                                       \
  const MessageType& message_type<px4_msgs::msg::dds_::T>() {                                       \
    static const MessageType type =                                                                 \
        msgs::make_message_type<px4_msgs::msg::dds_::T, px4_msgs::msg::dds_::T##PubSubType>(        \
            QosClass::kSensor, Ownership::kShared, 0);                                              \
    return type;                                                                                    \
  }
GUST_PX4_MESSAGE_TYPES(GUST_DEFINE_PX4_MESSAGE_TYPE)
#undef GUST_DEFINE_PX4_MESSAGE_TYPE

namespace msgs {

const MessageType* find_px4_message_type(const std::string& name) {
#define GUST_MATCH_PX4_TYPE(T) \
  if (name == message_type<px4_msgs::msg::dds_::T>().name) return &message_type<px4_msgs::msg::dds_::T>();
  GUST_PX4_MESSAGE_TYPES(GUST_MATCH_PX4_TYPE)
#undef GUST_MATCH_PX4_TYPE
  return nullptr;
}

}  // namespace msgs
}  // namespace gust
