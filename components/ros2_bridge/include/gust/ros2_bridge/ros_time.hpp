// builtin_interfaces/msg/Time <-> Gust's integer nanoseconds: the one place stamps cross
// between ROS 2 and Gust (gust_ros2_bridge). Both count from the same epoch (the wall clock
// over DDS: ROS 2's system time is ns since the Unix epoch, as DdsBus::now()), so the
// conversion is exact both ways for every stamp ROS 2 can carry.
#pragma once

#include <cstdint>
#include <optional>

#include "gust/core/time.hpp"

namespace gust::ros2_bridge {

struct RosTime {
  int32_t sec = 0;       // s, any int32
  uint32_t nanosec = 0;  // ns, [0, 1e9)
};

// sec = floor(ns / 1e9), nanosec = the rest (so -1 ns is {-1, 999999999}); nullopt when sec
// does not fit an int32 (before 1901-12-13 or after 2038-01-19 UTC).
std::optional<RosTime> to_ros_time(TimeNs ns);
// nullopt when nanosec >= 1e9 (not a valid builtin_interfaces/Time).
std::optional<TimeNs> from_ros_time(RosTime t);

}  // namespace gust::ros2_bridge
