// ros2/gust_msgs has Gust's wire layout: every Gust type, filled at random, serialized by
// Gust (fastddsgen from idl/) decodes as the type built from the shipped .msg files (as ROS 2
// puts them on the wire: scripts/gen-ros2-msgs --dds-idl, then fastddsgen) and re-encodes to
// the same bytes; and the type name DdsBus registers under --wire ros2 is that type's name.
#include <gtest/gtest.h>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <memory>
#include <random>

#include "../common/random_fill.hpp"
#include "gust/core/wire_naming.hpp"
#include "gust/msgs/messages.hpp"
#include "gust_msgs_wirePubSubTypes.h"

namespace gust {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

std::vector<uint8_t> bytes_of(const SerializedPayload_t& p) { return {p.data, p.data + p.length}; }

template <class GustType, class WireType, class WirePubSub>
void expect_same_layout() {
  const MessageType& type = message_type<GustType>();
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> gust_dds(type.make_dds_type());
  WirePubSub wire_dds;
  EXPECT_EQ(wire_type_name(type.name, WireNaming::kRos2), wire_dds.getName());
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    GustType in;
    testing::fill(&in, rng);
    SerializedPayload_t a(gust_dds->getSerializedSizeProvider(&in)());
    ASSERT_TRUE(gust_dds->serialize(&in, &a));
    WireType ros;
    ASSERT_TRUE(wire_dds.deserialize(&a, &ros)) << type.name << " trial " << trial;
    SerializedPayload_t b(wire_dds.getSerializedSizeProvider(&ros)());
    ASSERT_TRUE(wire_dds.serialize(&ros, &b));
    const auto bytes_a = bytes_of(a), bytes_b = bytes_of(b);
    size_t first_difference = 0;
    while (first_difference < std::min(bytes_a.size(), bytes_b.size()) &&
           bytes_a[first_difference] == bytes_b[first_difference])
      ++first_difference;
    ASSERT_EQ(bytes_a, bytes_b) << type.name << " trial " << trial << ": " << bytes_a.size() << " bytes from Gust, "
                                << bytes_b.size() << " re-encoded, first difference at byte " << first_difference;
    // And back: Gust decodes what the ROS type wrote.
    GustType back;
    ASSERT_TRUE(gust_dds->deserialize(&b, &back));
    EXPECT_TRUE(back == in) << type.name;
  }
}

#define GUST_LAYOUT_TEST(T)                                                                                       \
  TEST(Ros2GustMsgs, T##HasGustsWireLayout) {                                                                     \
    expect_same_layout<msg::T, gust_msgs::msg::dds_::T##_, gust_msgs::msg::dds_::T##_PubSubType>();                \
  }
GUST_MESSAGE_TYPES(GUST_LAYOUT_TEST)
#undef GUST_LAYOUT_TEST

}  // namespace
}  // namespace gust
