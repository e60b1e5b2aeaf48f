// The bus descriptor of one fastddsgen type (gust/core/bus.hpp: MessageType), shared by
// the Gust types (messages.cpp) and PX4's (px4_messages.cpp). Private to gust_msgs.
#pragma once

#include "gust/core/bus.hpp"
#include "gust/msgs/cdr_walk.hpp"
#include "gust/msgs/yaml.hpp"

namespace gust::msgs::detail {

// fastddsgen's type support with the bounds check of cdr_walk.hpp before fastcdr decodes:
// every reader (DdsBus subscribers, decode_problem for bags and tools) refuses a sample
// whose sequences claim more elements than its bytes hold, without building them.
template <class T, class PubSub>
class CheckedPubSubType final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (!msgs::cdr_layout_problem<T>({payload->data, payload->length}).empty()) return false;
    return PubSub::deserialize(payload, data);
  }
};

template <class T, class PubSub>
MessageType make_type(QosClass qos, Ownership ownership, TimeNs ownership_deadline) {
  static const PubSub probe;  // the DDS type name exactly as fastddsgen spells it
  return MessageType{
      probe.getName(),
      qos,
      ownership,
      ownership_deadline,
      []() -> void* { return new T(); },
      [](void* p) { delete static_cast<T*>(p); },
      [](const void* from, void* to) { *static_cast<T*>(to) = *static_cast<const T*>(from); },
      []() -> eprosima::fastdds::dds::TopicDataType* { return new CheckedPubSubType<T, PubSub>(); },
      [](const void* m, int max_items) { return msgs::to_yaml(*static_cast<const T*>(m), max_items); },
      [](const std::string& y, void* m, std::string* e) { return msgs::from_yaml(y, static_cast<T*>(m), e); },
  };
}

}  // namespace gust::msgs::detail
