// The type selector of the cdr and topic_yaml harnesses.
#include "fuzz/entries.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::fuzz {

const std::vector<const MessageType*>& all_message_types() {
  static const std::vector<const MessageType*> types = [] {
    std::vector<const MessageType*> v;
#define GUST_FUZZ_TYPE(T) v.push_back(&message_type<msg::T>());
    GUST_MESSAGE_TYPES(GUST_FUZZ_TYPE)
#undef GUST_FUZZ_TYPE
    return v;
  }();
  return types;
}

}  // namespace gust::fuzz
